//! Conversions shared by the binding files: fixed-length number sequences and float arrays in,
//! numpy arrays out.

use dastar::grid::GridIndex;
use dastar::nalgebra::{Point3, Vector3};
use numpy::ndarray::{Array, IxDyn, ShapeBuilder};
use numpy::{
    Element, PyArray, PyArray2, PyArray3, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods,
    PyUntypedArray, PyUntypedArrayMethods, dtype,
};
use pyo3::exceptions::{PyOverflowError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyComplex, PyFloat, PyInt};

use crate::errors::{DastarError, invalid_input};

/// Exactly `N` values of `T` from any iterable (tuple, list, numpy array), or an error naming
/// `what`: `TypeError` for something that is not iterable or holds values of the wrong type,
/// `InvalidInputError` for the wrong count or a number too large for `T` (Python's bare
/// `OverflowError` would not say which argument).
fn fixed<'py, T, const N: usize>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<[T; N]>
where
    T: for<'a> FromPyObject<'a, 'py, Error = PyErr>,
{
    let py = obj.py();
    let iter = obj.try_iter().map_err(|_| {
        let type_name = obj
            .get_type()
            .name()
            .map_or_else(|_| "?".to_owned(), |n| n.to_string());
        PyTypeError::new_err(format!(
            "{what} must be a sequence of {N} numbers, got {type_name}"
        ))
    })?;
    let mut out = Vec::with_capacity(N);
    let mut count = 0usize;
    for item in iter {
        let item = item?;
        if is_complex(&item) {
            return Err(PyTypeError::new_err(format!(
                "{what} value {count} must be a real number, got a complex {}",
                item.repr()
                    .map_or_else(|_| "?".to_owned(), |r| r.to_string())
            )));
        }
        if count < N {
            out.push(item.extract::<T>().map_err(|e| {
                if e.is_instance_of::<PyOverflowError>(py) {
                    invalid_input(
                        py,
                        format!(
                            "{what} value {count} is out of range, got {}",
                            int_text(&item)
                        ),
                    )
                } else {
                    e
                }
            })?);
        }
        count += 1;
    }
    // `out` holds at most `N` values, so the conversion fails exactly when there were fewer.
    match <[T; N]>::try_from(out) {
        Ok(values) if count == N => Ok(values),
        _ => Err(invalid_input(
            py,
            format!("{what} must have {N} values, got {count}"),
        )),
    }
}

/// Whether `obj` is a complex number: Python's `complex` (and numpy's `complex128`, a subclass)
/// or another numpy complex scalar. Their `__float__` drops the imaginary part with only a
/// warning, so a complex value would silently pass for a real one.
fn is_complex(obj: &Bound<'_, PyAny>) -> bool {
    if obj.is_instance_of::<PyFloat>() || obj.is_instance_of::<PyInt>() {
        return false;
    }
    obj.is_instance_of::<PyComplex>()
        || obj
            .getattr("dtype")
            .and_then(|d| d.getattr("kind"))
            .is_ok_and(|k| k.eq("c").unwrap_or(false))
}

/// The decimal text of a Python integer for an error message, or its size in bits when Python
/// refuses to print it (past `sys.get_int_max_str_digits()`, 4300 digits by default).
pub(crate) fn int_text(obj: &Bound<'_, PyAny>) -> String {
    if let Ok(text) = obj.str() {
        return text.to_string();
    }
    // Past Python's 4300-digit printing limit: say how big, keeping the sign.
    let sign = if obj.lt(0).unwrap_or(false) {
        "a negative"
    } else {
        "an"
    };
    obj.call_method0("bit_length")
        .and_then(|bits| bits.extract::<u64>())
        .map_or_else(
            |_| format!("{sign} huge integer"),
            |bits| format!("{sign} integer of {bits} bits"),
        )
}

/// A Python `int` (or anything with `__index__`, such as a numpy integer) of any size, as an
/// argument type. Values past `i128` keep their text, so [`whole`] can refuse them with an
/// `InvalidInputError` that names the argument instead of Python's bare `OverflowError`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Int {
    /// A value that fits `i128`.
    Fits(i128),
    /// A value past `i128`, as its decimal text (or its size in bits when very long).
    Huge(String),
}

impl From<i128> for Int {
    fn from(value: i128) -> Self {
        Self::Fits(value)
    }
}

impl std::fmt::Display for Int {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Fits(value) => write!(f, "{value}"),
            Self::Huge(text) => f.write_str(text),
        }
    }
}

impl<'a, 'py> FromPyObject<'a, 'py> for Int {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        match obj.extract::<i128>() {
            Ok(value) => Ok(Self::Fits(value)),
            // A TypeError (not an integer) propagates, and pyo3 prefixes the argument name.
            Err(e) if e.is_instance_of::<PyOverflowError>(obj.py()) => {
                Ok(Self::Huge(int_text(&obj)))
            }
            Err(e) => Err(e),
        }
    }
}

impl Int {
    /// The value as `T`, or `None` when it does not fit.
    pub fn to<T: TryFrom<i128>>(&self) -> Option<T> {
        match self {
            Self::Fits(value) => T::try_from(*value).ok(),
            Self::Huge(_) => None,
        }
    }
}

/// A world point `(x, y, z)` in metres from any sequence of 3 numbers.
///
/// Not checked for finiteness here: the grid and planner do that and name the point.
pub fn point3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Point3<f64>> {
    fixed::<f64, 3>(obj, what).map(Point3::from)
}

/// A world point or size `(x, y, z)` as an argument type, so signatures can give it a default.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Xyz(pub Point3<f64>);

impl Xyz {
    /// `(x, y, z)` from an array.
    pub const fn new([x, y, z]: [f64; 3]) -> Self {
        Self(Point3::new(x, y, z))
    }
}

impl<'a, 'py> FromPyObject<'a, 'py> for Xyz {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        point3(&obj, "an (x, y, z) triple").map(Self)
    }
}

/// The 6 numbers of a box `(min_x, min_y, min_z, max_x, max_y, max_z)`.
pub fn box6(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; 6]> {
    fixed::<f64, 6>(obj, what)
}

/// A cell `(i, j, k)` of a grid of `dims` cells from any sequence of 3 integers.
///
/// # Errors
/// `InvalidInputError` for a component that is negative or too large to be a cell index, however
/// large (smaller ones outside the grid are checked by the grid or planner, which names the
/// grid).
pub fn cell3(obj: &Bound<'_, PyAny>, what: &str, dims: [u32; 3]) -> PyResult<GridIndex> {
    let raw = fixed::<Int, 3>(obj, what)?;
    let mut cell = [0u32; 3];
    for (c, r) in cell.iter_mut().zip(&raw) {
        *c = r.to::<u32>().ok_or_else(|| {
            invalid_input(
                obj.py(),
                format!(
                    "{what} ({}, {}, {}) lies outside the {}×{}×{} grid",
                    raw[0], raw[1], raw[2], dims[0], dims[1], dims[2]
                ),
            )
        })?;
    }
    Ok(GridIndex::from(cell))
}

/// A point as a Python-friendly tuple.
pub fn tuple3(p: Point3<f64>) -> (f64, f64, f64) {
    (p.x, p.y, p.z)
}

/// A non-negative integer argument `name` as `T`, or `InvalidInputError` saying its range and
/// value. Takes an `i128` or an [`Int`] (which also holds integers past `i128`).
pub fn whole<T: TryFrom<i128>>(py: Python<'_>, name: &str, value: impl Into<Int>) -> PyResult<T> {
    let value = value.into();
    value.to::<T>().ok_or_else(|| {
        invalid_input(
            py,
            format!("{name} must be a whole number ≥ 0 in range, got {value}"),
        )
    })
}

/// An integer argument `name` as `T` (negative values allowed), or `InvalidInputError` saying
/// its range and value.
pub fn integer<T: TryFrom<i128>>(py: Python<'_>, name: &str, value: impl Into<Int>) -> PyResult<T> {
    let value = value.into();
    value.to::<T>().ok_or_else(|| {
        invalid_input(
            py,
            format!(
                "{name} must be a whole number in the range of {}, got {value}",
                std::any::type_name::<T>()
            ),
        )
    })
}

/// A `(nx, ny, nz)` numpy array over per-cell `values` in the grid's flat order (`i` fastest),
/// without copying: the array is Fortran-ordered and owns the `Vec`.
pub fn grid_array<T: Element>(
    py: Python<'_>,
    dims: [u32; 3],
    values: Vec<T>,
) -> PyResult<Bound<'_, PyArray3<T>>> {
    let shape = (dims[0] as usize, dims[1] as usize, dims[2] as usize).f();
    let array = Array::from_shape_vec(shape, values)
        .map_err(|e| DastarError::new_err(format!("internal error: grid array: {e}")))?;
    Ok(PyArray::from_owned_array(py, array))
}

/// A C-ordered `(rows, N)` numpy array from fixed-size rows, without per-element Python objects.
pub fn rows_array<'py, T: Element + Copy, const N: usize>(
    py: Python<'py>,
    rows: &[[T; N]],
) -> PyResult<Bound<'py, PyArray2<T>>> {
    let flat: Vec<T> = rows.iter().flatten().copied().collect();
    let array = Array::from_shape_vec((rows.len(), N), flat)
        .map_err(|e| DastarError::new_err(format!("internal error: row array: {e}")))?;
    Ok(PyArray::from_owned_array(py, array))
}

/// The shape and the values, in C (row-major) order, of any array-like of real numbers (a numpy
/// array of integer or float dtype of any memory layout, a list, a number), as `float64`. The
/// values are copied, so the caller may release the GIL while using them.
///
/// # Errors
/// `TypeError` naming `what` when the values are not real numbers (bool, complex, strings,
/// objects); `InvalidInputError` for ragged nested lists.
pub fn float_array(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<(Vec<usize>, Vec<f64>)> {
    let py = obj.py();
    let array = py
        .import("numpy")?
        .getattr("asarray")?
        .call1((obj,))
        .map_err(|e| {
            // numpy raises ValueError for ragged nesting (a shape problem), TypeError otherwise.
            if e.is_instance_of::<PyValueError>(py) {
                invalid_input(py, format!("{what} must be a rectangular array: {e}"))
            } else {
                PyTypeError::new_err(format!("{what} must be an array of real numbers: {e}"))
            }
        })?;
    let array = array.cast_into::<PyUntypedArray>()?;
    let kind = array.dtype().kind();
    if !matches!(kind, b'i' | b'u' | b'f') {
        return Err(PyTypeError::new_err(format!(
            "{what} must hold real numbers, got dtype {}",
            array.dtype()
        )));
    }
    let shape = array.shape().to_vec();
    let floats = array.call_method1("astype", (dtype::<f64>(py),))?;
    let floats = floats.cast_into::<PyArrayDyn<f64>>()?;
    let readonly = floats.try_readonly()?;
    let values = readonly.as_array().iter().copied().collect();
    Ok((shape, values))
}

/// The rows of an `(n, N)` array-like of real numbers; an empty sequence is no rows.
/// `shape_doc` describes the expected shape in the error message, for example
/// `"(n, 6) (min_x, min_y, min_z, max_x, max_y, max_z)"`.
///
/// # Errors
/// `TypeError` as [`float_array`]; `InvalidInputError` naming `what` for any other shape.
pub fn float_rows<const N: usize>(
    obj: &Bound<'_, PyAny>,
    what: &str,
    shape_doc: &str,
) -> PyResult<Vec<[f64; N]>> {
    let (shape, values) = float_array(obj, what)?;
    if values.is_empty() && shape.len() == 1 {
        return Ok(Vec::new());
    }
    if shape.len() != 2 || shape[1] != N {
        return Err(invalid_input(
            obj.py(),
            format!("{what} must have shape {shape_doc}, got shape {shape:?}"),
        ));
    }
    Ok(values
        .chunks_exact(N)
        .map(|row| {
            let mut out = [0.0; N];
            out.copy_from_slice(row);
            out
        })
        .collect())
}

/// The points of an `(M, 3)` array-like of real numbers (world frame, metres); an empty sequence
/// is no points. Finiteness is left to the Rust crates, which name the bad point.
///
/// # Errors
/// As [`float_rows`].
pub fn points_from(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Point3<f64>>> {
    Ok(float_rows::<3>(obj, what, "(M, 3) (x, y, z)")?
        .into_iter()
        .map(Point3::from)
        .collect())
}

/// The values of a 1-D array-like of real numbers.
///
/// # Errors
/// `TypeError` as [`float_array`]; `InvalidInputError` naming `what` unless it is 1-D.
pub fn float_vector(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    let (shape, values) = float_array(obj, what)?;
    if shape.len() == 1 {
        Ok(values)
    } else {
        Err(invalid_input(
            obj.py(),
            format!("{what} must be a 1-D array, got shape {shape:?}"),
        ))
    }
}

/// A C-ordered float64 array of `shape` over `values` (which must hold their product), without
/// copying.
pub fn shaped_array<'py>(
    py: Python<'py>,
    shape: &[usize],
    values: Vec<f64>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let array = Array::from_shape_vec(IxDyn(shape), values)
        .map_err(|e| DastarError::new_err(format!("internal error: shaped array: {e}")))?;
    Ok(PyArray::from_owned_array(py, array))
}

/// The flat `x, y, z, x, y, z, …` coordinates of points.
pub fn flat_points(points: &[Point3<f64>]) -> Vec<f64> {
    points.iter().flat_map(|p| [p.x, p.y, p.z]).collect()
}

/// The flat `x, y, z, x, y, z, …` components of vectors.
pub fn flat_vectors(vectors: &[Vector3<f64>]) -> Vec<f64> {
    vectors.iter().flat_map(|v| [v.x, v.y, v.z]).collect()
}

/// A C-ordered `(M, 3)` float64 array of points.
pub fn points_array<'py>(
    py: Python<'py>,
    points: &[Point3<f64>],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    shaped_array(py, &[points.len(), 3], flat_points(points))
}

/// A C-ordered `(M, 3)` float64 array of vectors.
pub fn vectors_array<'py>(
    py: Python<'py>,
    vectors: &[Vector3<f64>],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    shaped_array(py, &[vectors.len(), 3], flat_vectors(vectors))
}

/// A JSON value as the Python object `json.loads` would give: `None`, `bool`, `int` for
/// integers, `float`, `str`, `list` and `dict`.
fn json_to_py<'py>(py: Python<'py>, value: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use pyo3::IntoPyObjectExt as _;
    use serde_json::Value;
    match value {
        Value::Null => Ok(py.None().into_bound(py)),
        Value::Bool(b) => b.into_bound_py_any(py),
        Value::Number(n) => match (n.as_i64(), n.as_u64(), n.as_f64()) {
            (Some(i), _, _) => i.into_bound_py_any(py),
            (None, Some(u), _) => u.into_bound_py_any(py),
            (None, None, f) => f.unwrap_or(f64::NAN).into_bound_py_any(py),
        },
        Value::String(s) => s.into_bound_py_any(py),
        Value::Array(items) => {
            let list = pyo3::types::PyList::empty(py);
            for item in items {
                list.append(json_to_py(py, item)?)?;
            }
            Ok(list.into_any())
        }
        Value::Object(_) => json_object_to_dict(py, value).map(Bound::into_any),
    }
}

/// A JSON object as a Python `dict` (see [`json_to_py`] for the values); anything but an object
/// is a `TypeError`.
pub(crate) fn json_object_to_dict<'py>(
    py: Python<'py>,
    value: &serde_json::Value,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    let serde_json::Value::Object(map) = value else {
        return Err(PyTypeError::new_err("expected a JSON object"));
    };
    let dict = pyo3::types::PyDict::new(py);
    for (key, item) in map {
        dict.set_item(key, json_to_py(py, item)?)?;
    }
    Ok(dict)
}
