"""Every example runs, with a tiny budget, as a user would run it."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted(p.name for p in (ROOT / "examples").glob("*.py"))

# tiny budgets: each example in a few seconds
ARGS = {
    "random_rollout.py": ["--steps", "20", "--robots", "2"],
    "plan_and_plot.py": ["--map", "cross", "--robots", "2"],
    "compare_baselines.py": ["--map", "cross", "--robots", "2", "--seeds", "1", "--max-time", "5",
                             "--policies", "planned", "bounce"],
    "train_sb3_ppo.py": ["--timesteps", "1000", "--eval-seeds", "1", "--cpus", "0"],
    "rllib_ppo.py": ["--iterations", "1", "--batch", "200", "--max-cycles", "50", "--robots", "2"],
    "torchrl_mappo.py": ["--frames", "100", "--frames-per-batch", "100", "--minibatch", "50", "--epochs", "1",
                         "--max-cycles", "50", "--robots", "2", "--hidden", "16", "--save", "mappo.pt",
                         "--eval-maps", "cross", "--eval-robots", "2", "--eval-seeds", "1", "--eval-max-time", "2",
                         "--eval-policies", "bounce", "torchrl"],
}


def test_every_example_has_a_budget():
    assert set(EXAMPLES) <= set(ARGS), set(EXAMPLES) - set(ARGS)


@pytest.mark.parametrize("name", [e for e in EXAMPLES if e in ARGS])
def test_example_runs(name, tmp_path):
    args = list(ARGS[name])
    if name == "plan_and_plot.py":
        args += ["--png", str(tmp_path / "plan.png")]
    res = subprocess.run([sys.executable, str(ROOT / "examples" / name), *args], cwd=tmp_path,
                         capture_output=True, text=True, timeout=300,
                         env={"MPLBACKEND": "Agg", "SDL_VIDEODRIVER": "dummy", **_env()})
    assert res.returncode == 0, res.stderr[-2000:]
    assert res.stdout.strip()
    if name == "plan_and_plot.py":
        assert (tmp_path / "plan.png").stat().st_size > 0


def _env():
    import os

    env = {k: v for k, v in os.environ.items() if k not in ("MPLBACKEND", "SDL_VIDEODRIVER")}
    # the examples import this checkout's packages, not whichever one the editable install points at
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH", "")) if p)
    return env
