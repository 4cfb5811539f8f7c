//! Polynomials in Bernstein form on the stack, for the curvature bound's coefficient algebra.
//!
//! Each buffer's size is a const parameter: the bound sizes them for the piece's degree, so a
//! cubic neither zeroes nor copies the room the largest degree would need.

use std::sync::OnceLock;

use super::PQ_MAX;

/// A polynomial in Bernstein form with room for `L` coefficients: its first `len`.
pub(super) struct Poly<const L: usize> {
    c: [f64; L],
    len: usize,
}

impl<const L: usize> Poly<L> {
    /// The product of the polynomials with coefficients `a` and `b` (degrees add; the result
    /// must fit in `L`).
    pub(super) fn of_product(a: &[f64], b: &[f64]) -> Self {
        let len = a.len() + b.len() - 1;
        let mut out = [0.0; L];
        product::<L>(a, b, &mut out[..len]);
        Self { c: out, len }
    }

    pub(super) fn coefficients(&self) -> &[f64] {
        &self.c[..self.len]
    }

    /// The product (degrees add; the result must fit in `L`).
    pub(super) fn times(&self, other: &Self) -> Self {
        Self::of_product(self.coefficients(), other.coefficients())
    }
}

/// `Σ_c a_c²` of vector components in Bernstein form (all of one length).
pub(super) fn sum_of_squares<const L: usize>(components: [&[f64]; 3]) -> Poly<L> {
    let mut sum = Poly::<L>::of_product(components[0], components[0]);
    let mut square = [0.0; L];
    for c in &components[1..] {
        let square = &mut square[..sum.len];
        product::<L>(c, c, square);
        for (s, t) in sum.c.iter_mut().zip(square.iter()) {
            *s += t;
        }
    }
    sum
}

/// The product of two polynomials in Bernstein form into `out` (of length
/// `a.len() + b.len() − 1`, overwritten), `b` having at most `L` coefficients:
/// `c_k = Σ_{i+j=k} C(m,i) C(n,j) / C(m+n,k) a_i b_j`.
pub(super) fn product<const L: usize>(a: &[f64], b: &[f64], out: &mut [f64]) {
    // The lengths of a cubic's products at a fixed length, so the inner loop unrolls (the
    // same arithmetic in the same order as the loop below).
    match b.len() {
        2 => return fixed_product::<2>(a, b, out),
        3 => return fixed_product::<3>(a, b, out),
        4 => return fixed_product::<4>(a, b, out),
        5 => return fixed_product::<5>(a, b, out),
        6 => return fixed_product::<6>(a, b, out),
        7 => return fixed_product::<7>(a, b, out),
        10 => return fixed_product::<10>(a, b, out),
        11 => return fixed_product::<11>(a, b, out),
        13 => return fixed_product::<13>(a, b, out),
        _ => {}
    }
    let (m, n) = (a.len() - 1, b.len() - 1);
    out.fill(0.0);
    let (ca, cb, cc) = (binomials(m), binomials(n), binomials(m + n));
    // The binomials factor out of the inner loop: scale b once, divide each sum once.
    let mut scaled_b = [0.0; L];
    for (s, (&bj, &c)) in scaled_b.iter_mut().zip(b.iter().zip(cb)) {
        *s = bj * c;
    }
    for (i, &ai) in a.iter().enumerate() {
        let ai = ai * ca[i];
        for (o, &bj) in out[i..=i + n].iter_mut().zip(&scaled_b[..=n]) {
            *o += ai * bj;
        }
    }
    for (o, &c) in out.iter_mut().zip(cc) {
        *o /= c;
    }
}

/// [`product`] for `b` of `N` coefficients.
fn fixed_product<const N: usize>(a: &[f64], b: &[f64], out: &mut [f64]) {
    let m = a.len() - 1;
    out.fill(0.0);
    let (ca, cb, cc) = (binomials(m), binomials(N - 1), binomials(m + N - 1));
    let scaled_b: [f64; N] = std::array::from_fn(|j| b[j] * cb[j]);
    for (i, &ai) in a.iter().enumerate() {
        let ai = ai * ca[i];
        for (o, &bj) in out[i..i + N].iter_mut().zip(&scaled_b) {
            *o += ai * bj;
        }
    }
    for (o, &c) in out.iter_mut().zip(cc) {
        *o /= c;
    }
}

/// Row `n` of Pascal's triangle as floats (`n` up to `12 · MAX_DEGREE − 6`), built once.
fn binomials(n: usize) -> &'static [f64; PQ_MAX] {
    static TABLE: OnceLock<Vec<[f64; PQ_MAX]>> = OnceLock::new();
    &TABLE.get_or_init(|| {
        (0..PQ_MAX)
            .map(|n| {
                let mut row = [0.0; PQ_MAX];
                row[0] = 1.0;
                for k in 1..=n {
                    row[k] = row[k - 1] * (n + 1 - k) as f64 / k as f64;
                }
                row
            })
            .collect()
    })[n]
}

/// The polynomial with Bernstein coefficients `c` (at most `L`) at `t = ½`.
pub(super) fn at_half<const L: usize>(c: &[f64]) -> f64 {
    let mut work = [0.0; L];
    let len = c.len();
    work[..len].copy_from_slice(c);
    for r in 1..len {
        for j in 0..len - r {
            work[j] = 0.5 * (work[j] + work[j + 1]);
        }
    }
    work[0]
}
