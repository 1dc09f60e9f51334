"""Plans out: Nav2 nav_msgs/Path YAML per robot, and GeoJSON, read back."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import yaml
from shapely.geometry import LineString, box, shape

from areas import load_area
from planners import plan_sweep
from planners.export import headings, nav2_path, to_geojson
from planners.plan import Plan


@pytest.fixture(scope="module")
def room_plan():
    area = box(0, 0, 6, 4).difference(box(2.5, 1.5, 3.5, 2.5))
    return area, plan_sweep(area, 3, 0.3)


def yaw_of(q) -> float:
    return 2.0 * math.atan2(q["z"], q["w"])


def test_nav2_files_read_back(tmp_path, room_plan):
    _, plan = room_plan
    files = plan.to_nav2(tmp_path / "nav2", frame_id="odom_map")
    assert [f.name for f in files] == [f"robot_{i}.yaml" for i in range(plan.n_robots)]
    for line, f in zip(plan.paths, files, strict=True):
        msg = yaml.safe_load(f.read_text())
        assert msg["header"]["frame_id"] == "odom_map"
        poses = msg["poses"]
        coords = np.asarray(line.coords)
        assert len(poses) == len(coords)
        got = np.array([[p["pose"]["position"]["x"], p["pose"]["position"]["y"]] for p in poses])
        assert (got == coords).all()  # exact: YAML keeps every digit
        assert all(p["pose"]["position"]["z"] == 0.0 and p["header"]["frame_id"] == "odom_map" for p in poses)
        for k, p in enumerate(poses):
            q = p["pose"]["orientation"]
            assert q["x"] == 0.0 and q["y"] == 0.0
            assert math.hypot(q["z"], q["w"]) == pytest.approx(1.0, abs=1e-12)
            # the heading points along the path: to the next distinct vertex (from the last one at the end)
            ahead = next((c for c in coords[k + 1:] if np.hypot(*(c - coords[k])) > 0), None)
            d = (ahead - coords[k]) if ahead is not None else coords[k] - coords[k - 1]
            if ahead is None:
                behind = next(c for c in coords[k - 1::-1] if np.hypot(*(coords[k] - c)) > 0)
                d = coords[k] - behind
            u = np.array([math.cos(yaw_of(q)), math.sin(yaw_of(q))])
            assert u @ d / np.hypot(*d) == pytest.approx(1.0, abs=1e-9)


def test_headings_skip_repeated_vertices_and_handle_degenerate_paths():
    c = np.array([[0, 0], [0, 0], [1, 1], [1, 1], [1, 1], [0, 1], [0, 1]], float)
    assert headings(c).round(6).tolist() == [round(math.pi / 4, 6)] * 2 + [round(math.pi, 6)] * 5
    assert headings(np.array([[2.0, 3.0]])).tolist() == [0.0]
    assert headings(np.zeros((3, 2))).tolist() == [0.0, 0.0, 0.0]
    assert nav2_path(np.zeros((0, 2)))["poses"] == []


def test_idle_robot_gets_an_empty_path(tmp_path):
    plan = Plan.from_paths([LineString([(0, 0), (1, 0)]), LineString()], radius=0.5)
    files = plan.to_nav2(tmp_path)
    assert yaml.safe_load(files[1].read_text())["poses"] == []
    doc = json.loads(plan.to_geojson())
    assert doc["features"][1]["geometry"] is None and doc["features"][1]["properties"]["robot"] == 1


def test_nav2_bad_arguments(tmp_path, room_plan):
    _, plan = room_plan
    (tmp_path / "file").write_text("")
    with pytest.raises(ValueError, match="is a file"):
        plan.to_nav2(tmp_path / "file")
    with pytest.raises(ValueError, match="frame_id"):
        plan.to_nav2(tmp_path / "d", frame_id="")


def test_geojson_round_trip(tmp_path, room_plan):
    area, plan = room_plan
    path = tmp_path / "plan.geojson"
    text = plan.to_geojson(path, area=area)
    assert path.read_text() == text
    doc = json.loads(text)
    assert doc["type"] == "FeatureCollection"
    paths = [f for f in doc["features"] if f["properties"]["kind"] == "path"]
    assert [f["properties"]["robot"] for f in paths] == list(range(plan.n_robots))
    for f, line, c, a, b in zip(paths, plan.paths, plan.costs, plan.sweep_lengths, plan.deadhead_lengths,
                                strict=True):
        assert shape(f["geometry"]).equals_exact(line, 0.0)
        props = f["properties"]
        assert (props["cost"], props["sweep_length"], props["deadhead_length"]) == (c, a, b)
        assert props["length"] == pytest.approx(line.length)
    (work,) = [f for f in doc["features"] if f["properties"]["kind"] == "work_area"]
    back = shape(work["geometry"])
    assert back.equals(area) and back.exterior.is_ccw and not back.interiors[0].is_ccw
    assert doc["coopsweep"]["tour_length"] == plan.tour_length
    # areas.load_area reads the file back as the work area
    assert load_area(str(path)).equals(area)


def test_geojson_without_an_area_has_paths_only():
    plan = Plan.from_paths([LineString([(0, 0), (3, 0)])], radius=0.5)
    doc = json.loads(to_geojson(plan))
    assert {f["properties"]["kind"] for f in doc["features"]} == {"path"}
    with pytest.raises(TypeError, match="Polygon"):
        to_geojson(plan, area="office")


def test_geojson_takes_the_area_the_plan_knows(room_plan):
    area, plan = room_plan
    if getattr(plan, "area", None) is None:
        pytest.skip("this Plan does not carry its work area (Plan.area)")
    (work,) = [f for f in json.loads(plan.to_geojson())["features"] if f["properties"]["kind"] == "work_area"]
    assert shape(work["geometry"]).equals(area)
