"""Names kept for one release after a rename: they still work and warn."""

import pathlib

import pytest

import dastar_rs


def test_path_is_the_deprecated_name_of_planned_path() -> None:
    with pytest.warns(DeprecationWarning, match="PlannedPath"):
        assert dastar_rs.Path is dastar_rs.PlannedPath
    with pytest.warns(DeprecationWarning, match="pathlib"):
        from dastar_rs import Path
    assert Path is not pathlib.Path and "Path" not in dastar_rs.__all__
    grid = dastar_rs.Scene.random_urban(seed=0).voxelize(1.0).inflate(0.5)
    path = dastar_rs.Planner(grid).plan((2.5, 2.5, 1.5), (57.5, 47.5, 1.5))
    assert isinstance(path, Path) and type(path).__name__ == "PlannedPath" and repr(path).startswith("PlannedPath(")
    with pytest.raises(AttributeError, match="no attribute 'Paths'"):
        dastar_rs.Paths  # noqa: B018
