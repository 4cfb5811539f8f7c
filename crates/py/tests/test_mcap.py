"""write_mcap: the MCAP log of a fly result or a Flight, read back with the PyPI `mcap` reader."""

import json
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

import dastar_rs

START, GOAL = (2.5, 2.5, 1.5), (57.5, 47.5, 1.5)

ALL_TOPICS = {
    "/obstacles",
    "/path/raw",
    "/path/waypoints",
    "/path/smoothed",
    "/uav/pose",
    "/uav/trajectory",
    "/metrics",
}


@pytest.fixture(scope="module")
def run() -> dastar_rs.FlyResult:
    scene = dastar_rs.Scene.random_urban(obstacles=10, seed=7)
    return dastar_rs.fly(scene, START, GOAL)


def read(path: Path) -> tuple[dict[str, str], dict[str, int], dict]:
    """`(schema name by topic, message count by topic, the /metrics object)`."""
    with path.open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None
        schemas = {c.topic: (summary.schemas[c.schema_id].name if c.schema_id else "") for c in summary.channels.values()}
        counts = {summary.channels[k].topic: n for k, n in summary.statistics.channel_message_counts.items()}
    with path.open("rb") as f:
        metrics = [json.loads(m.data) for _, _, m in make_reader(f).iter_messages(topics=["/metrics"])]
    assert len(metrics) == 1
    return schemas, counts, metrics[0]


def test_fly_result_log_has_every_topic_and_schema(run, tmp_path: Path) -> None:
    out = dastar_rs.write_mcap(tmp_path / "run.mcap", run)
    assert Path(out) == tmp_path / "run.mcap"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.mcap"]  # no temporary left
    schemas, counts, metrics = read(Path(out))
    assert ALL_TOPICS <= set(schemas)
    for topic in ("/obstacles", "/path/raw", "/path/waypoints", "/path/smoothed"):
        assert schemas[topic] == "foxglove.SceneUpdate"
        assert counts.get(topic) == 1, topic
    assert schemas["/uav/pose"] == "foxglove.FrameTransform"
    assert schemas["/uav/trajectory"] == "foxglove.PosesInFrame"
    assert {"foxglove.SceneUpdate", "foxglove.FrameTransform", "foxglove.PosesInFrame"} <= set(schemas.values())
    assert counts["/uav/pose"] > 10
    assert metrics["outcome"] == "reached"
    # The log holds the one JSON form of the metrics that Flight.metrics is read from, exactly.
    assert metrics == run.flight.metrics


def test_a_flight_alone_logs_pose_and_metrics(tmp_path: Path) -> None:
    flight = dastar_rs.simulate(np.array([[0.0, 0.0, 2.0], [10.0, 0.0, 2.0]]))
    out = Path(dastar_rs.write_mcap(str(tmp_path / "flight.mcap"), flight))
    schemas, counts, metrics = read(out)
    assert counts.get("/uav/pose", 0) > 0 and counts.get("/uav/trajectory") == 1
    assert counts.get("/obstacles", 0) == 0 and counts.get("/path/raw", 0) == 0
    assert metrics["min_clearance_m"] is None
    assert metrics["distance_m"] == pytest.approx(flight.metrics["distance_m"])


def test_original_astar_log_has_the_raw_path(tmp_path: Path) -> None:
    scene = dastar_rs.Scene.random_urban(obstacles=10, seed=7)
    raw = dastar_rs.fly(scene, START, GOAL, heuristic="euclidean", smooth=False)
    _, counts, metrics = read(Path(dastar_rs.write_mcap(tmp_path / "raw.mcap", raw)))
    assert counts["/path/raw"] == 1 and counts["/obstacles"] == 1
    assert counts.get("/path/smoothed", 0) == 0
    assert metrics["outcome"] == raw.flight.outcome


def test_bad_arguments(run, tmp_path: Path) -> None:
    with pytest.raises(TypeError):
        dastar_rs.write_mcap(tmp_path / "x.mcap", "not a result")
    with pytest.raises(OSError):
        dastar_rs.write_mcap(tmp_path / "missing" / "dir" / "x.mcap", run)
