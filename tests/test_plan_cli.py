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
