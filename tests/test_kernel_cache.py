"""The prebuilt kernels (sweep_env.kernel_cache): current, used in a fresh cache, never silent when they miss,
and the same coverage as kernels compiled on this machine."""

import json
import logging
import os
import subprocess
import sys
import tempfile
import textwrap
import zlib

from numba.core import serialize

from sweep_env import kernel_cache

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

#: One short episode in a child process: what it covered (exactly), and what the kernels did.
EPISODE = textwrap.dedent("""
    import json
    import numpy as np
    import sweep_env
    from sweep_env import kernel_cache
    env = sweep_env.parallel_env(area="kurabayashi1996", n_robots=5, max_cycles=60)
    env.reset(seed=3)
    rng = np.random.default_rng(3)
    for t in range(60):
        if not env.agents:
            break
        env.step({a: rng.uniform(-1, 1, 2).astype(np.float32) for a in env.agents})
    u = env.unwrapped
    # json writes floats by repr, which round-trips: equal text is equal bits
    print(json.dumps({"metrics": u.metrics(), "per_robot": [float(x) for x in u._cov.robot_swept_areas()],
                      "stats": kernel_cache.stats()}, default=str))
""")


def _episode(cache_dir, _code=EPISODE, **env):
    out = subprocess.run([sys.executable, "-c", _code], cwd=ROOT, capture_output=True, text=True, check=True,
                         env={**os.environ, "PYTHONPATH": ROOT, "NUMBA_CACHE_DIR": str(cache_dir),
                              "SWEEP_ENV_BACKGROUND_COMPILE": "0", **env})
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_the_shipped_file_matches_the_kernel_sources():
    # Fails after an edit of a kernel_cache.SOURCES file (rings.py, clipper.py, kernels.py, coverage_map.py)
    # until `python -m sweep_env.build_cache` is run.
    entries, status = kernel_cache._read_prebuilt()
    assert status == "ok"
    assert len(entries) >= 20


def test_a_fresh_numba_cache_compiles_nothing_for_an_episode(tmp_path):
    out = _episode(tmp_path)
    assert out["stats"]["compiled"] == 0
    assert out["stats"]["loaded_prebuilt"] > 0
    assert out["stats"]["prebuilt_status"] == "ok"
    assert not any(tmp_path.rglob("*.nbi"))  # nothing compiled, so nothing saved


def test_prebuilt_kernels_give_the_same_coverage_bit_for_bit_as_kernels_compiled_here():
    # The host-compiled side compiles once per checkout (about 30 CPU s), into a cache kept beside the tests
    # (git ignores __pycache__).
    host = _episode(os.path.join(ROOT, "tests", "__pycache__", "numba-host"), SWEEP_ENV_PREBUILT="0")
    assert host["stats"]["loaded_prebuilt"] == 0
    with tempfile.TemporaryDirectory() as fresh:
        prebuilt = _episode(fresh)
    assert prebuilt["stats"]["compiled"] == 0 and prebuilt["stats"]["loaded_prebuilt"] > 0
    assert prebuilt["metrics"]["covered_area"] > 0
    assert prebuilt["metrics"] == host["metrics"]
    assert prebuilt["per_robot"] == host["per_robot"]


def test_a_stale_or_missing_file_says_why(tmp_path, monkeypatch):
    monkeypatch.setattr(kernel_cache, "PREBUILT", str(tmp_path / "missing.bin"))
    assert "missing" in kernel_cache._read_prebuilt()[1]
    stale = tmp_path / "stale.bin"
    head = {"format": kernel_cache._FORMAT, "stamp": "0" * 64, "numba": "0.1", "python": "3.11",
            "magic": ("x86_64-unknown-linux-gnu", "generic", ""), "entries": {}}
    stale.write_bytes(zlib.compress(serialize.dumps(head)))
    monkeypatch.setattr(kernel_cache, "PREBUILT", str(stale))
    entries, status = kernel_cache._read_prebuilt()
    assert entries == {} and "rebuild it" in status
    stale.write_bytes(b"not a cache")
    assert "cannot be read" in kernel_cache._read_prebuilt()[1]
    monkeypatch.setenv(kernel_cache.SWITCH_ENV, "0")
    assert "switched off" in kernel_cache._read_prebuilt()[1]


def test_a_compile_the_file_does_not_serve_is_counted_and_logged(tmp_path, monkeypatch, caplog):
    # A kernel module of its own, compiled on first call: not in the prebuilt file.
    (tmp_path / "tiny_kernel_mod.py").write_text(textwrap.dedent("""
        from numba import njit
        from sweep_env import kernel_cache

        @njit(cache=True)
        def twice(x):
            return 2.0 * x

        kernel_cache.adopt(globals())
    """))
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(kernel_cache, "_WARNED", False)
    import importlib

    mod = importlib.import_module("tiny_kernel_mod")
    assert isinstance(mod.twice._cache, kernel_cache.PrebuiltCache)
    before = kernel_cache.stats()["compiled"]
    with caplog.at_level(logging.WARNING, logger="sweep_env"):
        assert mod.twice(1.5) == 3.0
    assert kernel_cache.stats()["compiled"] == before + 1
    assert any("compiling numba kernels" in r.getMessage() and "not among the prebuilt" in r.getMessage()
               for r in caplog.records)


#: The same short episode with every optional observation block: each kernel it needs must ship prebuilt.
EVERY_BLOCK = EPISODE.replace('n_robots=5, max_cycles=60)',
                              'n_robots=5, max_cycles=60, obs_blocks=(*sweep_env.observations.BLOCK_NAMES,))')


def test_a_fresh_numba_cache_compiles_nothing_with_every_observation_block(tmp_path):
    assert "BLOCK_NAMES" in EVERY_BLOCK
    out = _episode(tmp_path, _code=EVERY_BLOCK)
    assert out["stats"]["compiled"] == 0 and out["stats"]["prebuilt_status"] == "ok"
    # what numba compiled and saved itself, counted or not (a kernel module that kernel_cache does not adopt)
    assert sorted(p.name for p in tmp_path.rglob("*.nbi")) == []
