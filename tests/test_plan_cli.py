"""sweep-plan: the planner from the command line."""

from __future__ import annotations

import json

from planners import Plan
from planners.cli import main


def test_sweep_plan_writes_json_and_png(tmp_path, capsys):
    out, png = tmp_path / "p" / "plan.json", tmp_path / "p" / "plan.png"
    assert main(["kurabayashi1996", "--robots", "3", "--radius", "15", "--out", str(out), "--png", str(png)]) == 0
    text = capsys.readouterr().out
    assert "T / bound" in text and "max C_i" in text
    plan = Plan.from_json(out)
    assert plan.n_robots == 3 and plan.makespan <= plan.tour_length / 3 + 1e-6
    assert json.loads(out.read_text())["format"] == "coopsweep.plan/1"
    assert png.stat().st_size > 10_000


def test_sweep_plan_file_and_boustrophedon(tmp_path, capsys):
    f = tmp_path / "room.wkt"
    f.write_text("POLYGON ((0 0, 120 0, 120 80, 0 80, 0 0), (50 30, 70 30, 70 50, 50 50, 50 30))")
    assert main([str(f), "--robots", "2", "--radius", "8", "--planner", "boustrophedon", "--speed", "2",
                 "--turn-rate", "0.5"]) == 0
    assert "planner boustrophedon" in capsys.readouterr().out


def test_sweep_plan_errors(capsys, tmp_path):
    assert main(["nowhere"]) == 2
    assert "unknown map" in capsys.readouterr().err
    assert main(["cross", "--radius", "-1"]) == 2
    assert "radius must be" in capsys.readouterr().err
    bad = tmp_path / "bad.wkt"
    bad.write_text("POLYGON ((0 0, 10 10, 10 0, 0 10, 0 0))")
    assert main([str(bad)]) == 2
    assert "not a valid polygon" in capsys.readouterr().err
    assert main(["--list"]) == 0
    assert "warehouse" in capsys.readouterr().out


def _numbers(text: str, label: str) -> float:
    """The number after ``label`` in the CLI's output."""
    import re

    m = re.search(re.escape(label) + r"\s*([-+0-9.e]+)", text)
    assert m, f"{label!r} not in the output:\n{text}"
    return float(m.group(1))


def test_sweep_plan_prints_work_and_coverable_area(capsys):
    # a passage exactly 2r wide is closed: only 9246 of 18000 units are coverable at r = 30, and the
    # output says so beside the coverage (which is of the coverable area)
    from areas import builtin_map, coverable_region
    from planners import plan_sweep

    assert main(["cross", "-k", "2", "-r", "30"]) == 0
    text = capsys.readouterr().out
    plan = plan_sweep(builtin_map("cross"), 2, 30.0)
    d = plan.diagnostics
    assert _numbers(text, "work area") == round(d["work_area"], 1) == 18000.0
    assert _numbers(text, "coverable area") == round(d["coverable_area"], 1)
    assert abs(d["coverable_area"] - coverable_region(builtin_map("cross"), 30.0).area) < 1e-9
    assert 9240 < d["coverable_area"] < 9250
    assert "out of reach" in text and "at most 2r = 60 wide" in text
    assert _numbers(text, "covered") == round(100 * d["coverage"], 3)
    assert "% of the coverable area" in text
    assert _numbers(text, "tour length T =") == round(plan.tour_length, 1)
    assert _numbers(text, "makespan max C_i =") == round(plan.makespan, 1)
    assert _numbers(text, "T / bound =") == round(plan.tour_length / d["area_bound_tour"], 3)


def test_sweep_plan_speed_zero_is_an_error(capsys):
    assert main(["cross", "--speed", "0"]) == 2
    assert "speed must be" in capsys.readouterr().err
    assert main(["cross", "--speed", "-1"]) == 2
    assert "speed must be" in capsys.readouterr().err


def test_sweep_plan_tiny_radius_is_refused_not_a_hang(capsys):
    assert main(["cross", "-k", "2", "-r", "1e-3"]) == 2
    err = capsys.readouterr().err
    assert "max_area_ratio" in err and "--max-area-ratio" in err and "radius of at least" in err


def test_plan_sweep_tiny_spacing_is_refused():
    import pytest
    from shapely.geometry import box

    from planners import plan_boustrophedon, plan_sweep
    from planners.inputs import MAX_AREA_RATIO

    with pytest.raises(ValueError, match=r"area / spacing\^2 = 1e\+10 is above the limit max_area_ratio"):
        plan_sweep(box(0, 0, 100, 100), 2, 10.0, spacing=1e-3)
    with pytest.raises(ValueError, match=r"area / spacing\^2"):
        plan_boustrophedon(box(0, 0, 100, 100), 2, 10.0, spacing=1e-3)
    with pytest.raises(ValueError, match=r"area / radius\^2"):
        plan_boustrophedon(box(0, 0, 100, 100), 2, 1e-3)
    # the limit is the documented one, on both sides of it
    from planners.inputs import check_work

    r_limit = (1e4 / MAX_AREA_RATIO) ** 0.5
    check_work(box(0, 0, 100, 100), r_limit * (1 + 1e-9), "radius")
    with pytest.raises(ValueError, match=f"max_area_ratio = {MAX_AREA_RATIO:g}"):
        check_work(box(0, 0, 100, 100), r_limit * (1 - 1e-9), "radius")
    # a lower limit refuses a plan that the default takes
    plan = plan_sweep(box(0, 0, 100, 100), 2, 10.0, spacing=5.0)
    assert plan.diagnostics["coverage"] >= 0.9995
    with pytest.raises(ValueError, match="max_area_ratio"):
        plan_sweep(box(0, 0, 100, 100), 2, 10.0, spacing=5.0, max_area_ratio=100)


def test_sweep_plan_unwritable_outputs_fail_before_planning(tmp_path, capsys, monkeypatch):
    import planners.cli as cli

    def no_planning(*a, **k):
        raise AssertionError("planning started before the outputs were checked")

    monkeypatch.setattr(cli, "plan_sweep", no_planning)
    blocker = tmp_path / "file"
    blocker.write_text("x")
    cases = [
        (["--out", str(tmp_path)], "is a directory"),
        (["--png", str(tmp_path)], "is a directory"),
        (["--out", "/dev/full"], "not writable"),
        (["--png", str(blocker / "sub" / "plan.png")], "cannot create its folder"),
    ]
    for extra, message in cases:
        assert main(["cross", *extra]) == 2, extra
        err = capsys.readouterr().err
        assert message in err and "Traceback" not in err, (extra, err)


def test_sweep_plan_ros_map_to_nav2_and_geojson(tmp_path, capsys):
    # a small ROS map (YAML + PGM) end to end: load, plan, write Nav2 paths and GeoJSON
    import yaml
    from shapely.geometry import shape

    from areas.rosmap import synthetic_floor_map

    yaml_path = synthetic_floor_map(tmp_path / "floor.yaml", width=8.0, height=6.0, resolution=0.05, specks=20)
    nav, gj = tmp_path / "nav2", tmp_path / "plan.geojson"
    args = [str(yaml_path), "-k", "2", "-r", "0.3", "--smooth", "--nav2", str(nav), "--geojson", str(gj)]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "wrote 2 Nav2 paths" in out and "coverable area" in out
    for i in range(2):
        doc = yaml.safe_load((nav / f"robot_{i}.yaml").read_text())
        assert doc["header"]["frame_id"] == "map" and len(doc["poses"]) >= 2
    feats = json.loads(gj.read_text())["features"]
    paths = [f for f in feats if f["geometry"]["type"] == "LineString"]
    assert sorted(f["properties"]["robot"] for f in paths) == [0, 1]
    area = next(shape(f["geometry"]) for f in feats if f["geometry"]["type"] == "Polygon")
    assert all(area.buffer(1e-9).covers(shape(f["geometry"])) for f in paths)


def test_sweep_plan_grid_options_only_for_grid_maps(capsys):
    assert main(["cross", "--inflate", "2"]) == 2
    assert "grid map files" in capsys.readouterr().err


def test_sweep_plan_method_hybrid(tmp_path, capsys):
    # l_room at r = 15: the hybrid's medial pass through the L's bend is shorter than the paper's rings
    paper, hybrid = tmp_path / "paper.json", tmp_path / "hybrid.json"
    assert main(["l_room", "--robots", "5", "--radius", "15", "--out", str(paper)]) == 0
    assert main(["l_room", "--robots", "5", "--radius", "15", "--method", "hybrid", "--out", str(hybrid)]) == 0
    capsys.readouterr()
    t_paper, t_hybrid = Plan.from_json(paper).tour_length, Plan.from_json(hybrid).tour_length
    assert t_hybrid < 0.95 * t_paper
    assert Plan.from_json(hybrid).diagnostics["method"] == "hybrid"


def test_sweep_plan_method_needs_the_contour_planner(capsys):
    import pytest

    with pytest.raises(SystemExit) as exc:
        main(["cross", "--planner", "boustrophedon", "--method", "hybrid"])
    assert exc.value.code == 2
    assert "--method is an option of --planner contour" in capsys.readouterr().err
