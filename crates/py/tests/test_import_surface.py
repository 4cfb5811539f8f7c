"""The import surface of dastar_rs matches its hand-written stubs, `_dastar_rs.pyi`."""

import ast
import inspect
import math
from pathlib import Path

import numpy as np
import pytest

import dastar_rs
from dastar_rs import _dastar_rs

PACKAGE_DIR = Path(dastar_rs.__file__).resolve().parent
STUB = ast.parse((PACKAGE_DIR / "_dastar_rs.pyi").read_text())

# Stands for "no default" in compared signatures (None is a default value).
REQUIRED = "<required>"

# Special methods the stubs declare and the runtime must provide.
DUNDERS = {"__new__", "__len__", "__eq__", "__ne__", "__bool__"}


def stub_names() -> set[str]:
    """Top-level public names declared in the stub (private aliases start with `_`)."""
    names = set()
    for node in STUB.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
        elif isinstance(node, ast.Assign):
            names.update(t.id for t in node.targets if isinstance(t, ast.Name))
    return {n for n in names if not n.startswith("_") or n == "__version__"}


STUB_CLASSES = {node.name: node for node in STUB.body if isinstance(node, ast.ClassDef)}
# Public functions only: the private test helpers of the native module are not re-exported.
STUB_FUNCTIONS = {node.name: node for node in STUB.body if isinstance(node, ast.FunctionDef) and not node.name.startswith("_")}


def stub_members(cls: ast.ClassDef) -> dict[str, ast.FunctionDef]:
    """Methods and properties a stub class declares, public or listed in DUNDERS."""
    return {
        node.name: node
        for node in cls.body
        if isinstance(node, ast.FunctionDef) and (not node.name.startswith("_") or node.name in DUNDERS)
    }


def test_all_matches_stub() -> None:
    assert set(dastar_rs.__all__) == stub_names()
    assert sorted(dastar_rs.__all__) == list(dastar_rs.__all__), "keep __all__ sorted"


@pytest.mark.parametrize("name", sorted(stub_names()))
def test_every_stub_name_is_reexported(name: str) -> None:
    assert getattr(dastar_rs, name) is getattr(_dastar_rs, name)


def test_version_is_a_string() -> None:
    assert isinstance(dastar_rs.__version__, str)
    assert dastar_rs.__version__.count(".") == 2


def test_package_is_typed() -> None:
    assert (PACKAGE_DIR / "py.typed").is_file()


@pytest.mark.parametrize("name", sorted(STUB_CLASSES))
def test_class_members_match_stub(name: str) -> None:
    runtime = getattr(dastar_rs, name)
    assert runtime.__module__ == "dastar_rs"
    declared = stub_members(STUB_CLASSES[name])
    for member in declared:
        assert hasattr(runtime, member), f"{name}.{member} is in the stub but not at runtime"
    public = {m for m in dir(runtime) if not m.startswith("_")}
    if issubclass(runtime, BaseException):
        public -= {m for m in dir(BaseException) if not m.startswith("_")}
    assert public <= set(declared), f"{name} has members missing from the stub: {public - set(declared)}"


@pytest.mark.parametrize("name", sorted(STUB_CLASSES))
def test_class_bases_match_stub(name: str) -> None:
    runtime = getattr(dastar_rs, name)
    declared = [ast.unparse(b) for b in STUB_CLASSES[name].bases]
    assert [b.__name__ for b in runtime.__bases__] == (declared or ["object"])


def test_classes_have_docstrings() -> None:
    for name in STUB_CLASSES:
        runtime = getattr(dastar_rs, name)
        assert runtime.__doc__, f"{name} has no docstring"
        assert ast.get_docstring(STUB_CLASSES[name]), f"stub of {name} has no docstring"


def callables_with_signatures() -> list[tuple[str, str]]:
    """`(class, method)` for every stub method with parameters besides `self`."""
    out = []
    for cls_name, cls in STUB_CLASSES.items():
        for member, node in stub_members(cls).items():
            decorators = {ast.unparse(d) for d in node.decorator_list}
            if "property" in decorators or member in DUNDERS - {"__new__"}:
                continue
            if issubclass(getattr(dastar_rs, cls_name), BaseException):
                continue
            out.append((cls_name, member))
    return out


def expected_parameters(node: ast.FunctionDef, is_method: bool) -> list[tuple[str, str, object]]:
    """`(name, kind, default)` of a stub function's parameters, without `self`."""
    args = node.args
    positional = args.posonlyargs + args.args
    defaults = [None] * (len(positional) - len(args.defaults)) + list(args.defaults)
    if is_method:
        positional, defaults = positional[1:], defaults[1:]
    expected = []
    for a, d in zip(positional, defaults):
        expected.append((a.arg, "POSITIONAL_OR_KEYWORD", REQUIRED if d is None else ast.literal_eval(d)))
    for a, d in zip(args.kwonlyargs, args.kw_defaults):
        expected.append((a.arg, "KEYWORD_ONLY", REQUIRED if d is None else ast.literal_eval(d)))
    if args.kwarg is not None:
        expected.append((args.kwarg.arg, "VAR_KEYWORD", REQUIRED))
    return expected


def actual_parameters(runtime: inspect.Signature) -> list[tuple[str, str, object]]:
    """`(name, kind, default)` of a runtime signature's parameters, without `self`."""
    actual = []
    for p in runtime.parameters.values():
        if p.name == "self":
            continue
        if p.kind is p.KEYWORD_ONLY:
            kind = "KEYWORD_ONLY"
        elif p.kind is p.VAR_KEYWORD:
            kind = "VAR_KEYWORD"
        else:
            kind = "POSITIONAL_OR_KEYWORD"
        default = REQUIRED if p.default is p.empty else p.default
        actual.append((p.name, kind, default))
    return actual


@pytest.mark.parametrize(("cls_name", "member"), callables_with_signatures())
def test_signatures_match_stub(cls_name: str, member: str) -> None:
    """Parameter names, kinds and defaults at runtime are those of the stub."""
    node = stub_members(STUB_CLASSES[cls_name])[member]
    runtime_cls = getattr(dastar_rs, cls_name)
    runtime = inspect.signature(runtime_cls if member == "__new__" else getattr(runtime_cls, member))
    is_static = "staticmethod" in {ast.unparse(d) for d in node.decorator_list}
    assert actual_parameters(runtime) == expected_parameters(node, is_method=not is_static)


@pytest.mark.parametrize("name", sorted(STUB_FUNCTIONS))
def test_function_signatures_match_stub(name: str) -> None:
    """Module-level functions: the same names, kinds and defaults at runtime as in the stub."""
    runtime = inspect.signature(getattr(dastar_rs, name))
    assert actual_parameters(runtime) == expected_parameters(STUB_FUNCTIONS[name], is_method=False)


def test_functions_have_docstrings() -> None:
    for name, node in STUB_FUNCTIONS.items():
        assert getattr(dastar_rs, name).__doc__, f"{name} has no docstring"
        assert ast.get_docstring(node), f"stub of {name} has no docstring"


def advertised_defaults(func: object) -> dict[str, object]:
    """The keyword defaults a callable advertises (from its text signature)."""
    return {p.name: p.default for p in inspect.signature(func).parameters.values() if p.default is not p.empty}


def test_advertised_defaults_are_the_rust_defaults() -> None:
    """Signatures show literal defaults while the code takes them from the Rust `Default`s: a call
    without the optional arguments must give what a call spelling out the advertised values
    gives, so a changed Rust default cannot hide behind a stale signature."""
    scene = dastar_rs.Scene.random_urban(obstacles=10, seed=7)
    start, goal = (2.5, 2.5, 1.5), (57.5, 47.5, 1.5)
    planner = dastar_rs.Planner(scene.voxelize(1.0).inflate(0.5), heuristic="density")
    path = planner.plan(start, goal)

    simplify = advertised_defaults(dastar_rs.PlannedPath.simplify)
    np.testing.assert_array_equal(path.simplify().source_index, path.simplify(**simplify).source_index)

    waypoints = path.simplify()
    fit = advertised_defaults(dastar_rs.NurbsCurve.from_waypoints)
    curve = dastar_rs.NurbsCurve.from_waypoints(waypoints.points, waypoints.d_obs)
    assert curve == dastar_rs.NurbsCurve.from_waypoints(waypoints.points, waypoints.d_obs, **fit)

    for profile in (dastar_rs.time_optimal, dastar_rs.trapezoidal):
        implicit, explicit = profile(curve), profile(curve, **advertised_defaults(profile))
        defaults = advertised_defaults(profile)
        spaced = math.ceil(curve.length() / defaults["max_spacing_m"]) + 1
        assert len(implicit) == len(explicit) == max(defaults["samples"], spaced)
        np.testing.assert_array_equal(implicit.t, explicit.t)

    pipeline = advertised_defaults(dastar_rs.Pipeline)
    implicit = dastar_rs.Pipeline(scene).run(start, goal)
    explicit = dastar_rs.Pipeline(scene, **pipeline).run(start, goal)
    assert implicit.curve == explicit.curve
    spaced = math.ceil(implicit.curve.length() / pipeline["max_spacing_m"]) + 1
    assert len(implicit.trajectory) == len(explicit.trajectory) == max(pipeline["samples"], spaced)
    np.testing.assert_array_equal(implicit.trajectory.t, explicit.trajectory.t)
    assert implicit.alpha_used == explicit.alpha_used
    np.testing.assert_array_equal(implicit.samples, explicit.samples)
    shortcut = advertised_defaults(dastar_rs.plan_path)
    assert {k: pipeline[k] for k in shortcut} == shortcut
    assert dastar_rs.plan_path(scene, start, goal).curve == implicit.curve

    planner_defaults = advertised_defaults(dastar_rs.Planner)
    # `algorithm` is the Planner's own (the pipeline picks A* or jump point search by itself).
    shared = [k for k in planner_defaults if k not in ("heuristic", "algorithm")]
    assert {k: pipeline[k] for k in shared} == {k: planner_defaults[k] for k in shared}
    implicit_path = dastar_rs.Planner(planner.grid).plan(start, goal)
    explicit_path = dastar_rs.Planner(planner.grid, **planner_defaults).plan(start, goal)
    np.testing.assert_array_equal(implicit_path.cells, explicit_path.cells)


def test_private_functions_of_the_native_module_are_the_stubs() -> None:
    """The native module's private functions (test helpers) are exactly those the stub declares:
    the mesh and footprint readers went once ``VoxelGrid.load`` read their files."""
    runtime = {n for n in dir(_dastar_rs) if n.startswith("_") and not n.startswith("__") and callable(getattr(_dastar_rs, n))}
    declared = {node.name for node in STUB.body if isinstance(node, ast.FunctionDef) and node.name.startswith("_")}
    assert runtime == declared
    assert "_read_mesh" not in runtime and "_read_footprints" not in runtime
