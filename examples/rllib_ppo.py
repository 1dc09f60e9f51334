"""Multi-agent PPO with one shared policy in RLlib, on a local Ray or a Ray cluster.

Run ``python examples/rllib_ppo.py --iterations 20`` (needs ``pip install coopsweep[ray]``)
for a local Ray, or add ``--address ray://HEAD:10001`` (or ``auto`` on a cluster
node) to run the same script on a cluster, whose nodes need coopsweep installed.
The environment goes through RLlib's PettingZoo wrapper
(``ParallelPettingZooEnv``) and every robot is mapped to one policy module
(parameter sharing). Each iteration prints the mean episode return and the mean
team coverage at episode end, a custom metric logged by an episode-end callback
from the environment's final ``metrics`` info.

This uses RLlib's new API stack (RLModule, Learner, EnvRunner; Ray >= 2.40).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

ENV_NAME = "coopsweep_sweep_v0"


def env_creator(config: dict):
    """An RLlib multi-agent env: the sweep env in RLlib's PettingZoo wrapper."""
    from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv

    import sweep_env

    return ParallelPettingZooEnv(sweep_env.parallel_env(**config))


def log_coverage(*, episode, metrics_logger=None, **kwargs) -> None:
    """Episode-end callback: log the team's final coverage as ``coverage`` (mean over episodes)."""
    infos = episode.get_infos(-1)
    for info in infos.values():
        if isinstance(info, dict) and "metrics" in info:
            metrics_logger.log_value("coverage", float(info["metrics"]["coverage"]), reduce="mean")
            return


def build_config(env_config: dict, *, env_runners: int, batch: int, seed: int):
    """PPO on the sweep env with one module, ``shared``, for every robot."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    return (
        PPOConfig()
        .environment(ENV_NAME, env_config=env_config)
        .env_runners(num_env_runners=env_runners, num_envs_per_env_runner=1)
        .multi_agent(policies={"shared"}, policy_mapping_fn=lambda agent_id, episode, **kw: "shared")
        .training(train_batch_size_per_learner=batch, minibatch_size=min(256, batch), num_epochs=5,
                  lr=3e-4, gamma=0.98, lambda_=0.95)
        .rl_module(model_config=DefaultModelConfig(fcnet_hiddens=[128, 128]))
        .callbacks(on_episode_end=log_coverage)
        .debugging(seed=seed)
    )


def _metric(result: dict, key: str) -> float:
    value = result.get("env_runners", {}).get(key, math.nan)
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=10, help="training iterations (default 10)")
    parser.add_argument("--address", default=None,
                        help="Ray cluster address (ray://HOST:10001 or auto); default: start a local Ray")
    parser.add_argument("--map", default="cross", help="map name or file (default cross)")
    parser.add_argument("--robots", type=int, default=3, help="number of robots (default 3)")
    parser.add_argument("--max-cycles", type=int, default=200, help="steps per episode (default 200)")
    parser.add_argument("--batch", type=int, default=2000, help="env steps sampled per iteration (default 2000)")
    parser.add_argument("--env-runners", type=int, default=1, help="remote env runners (default 1)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", type=Path, help="write the per-iteration figures here")
    args = parser.parse_args(argv)
    if args.iterations < 1 or args.robots < 1 or args.max_cycles < 1 or args.batch < 1 or args.env_runners < 0:
        parser.error("--iterations, --robots, --max-cycles and --batch must be >= 1, --env-runners >= 0")

    import ray
    from ray.tune.registry import register_env

    if args.address:
        ray.init(address=args.address)
    else:
        # "local": a new Ray of our own, never a cluster that RAY_ADDRESS or an earlier `ray start` names
        ray.init(address="local", num_cpus=max(2, args.env_runners + 1), include_dashboard=False,
                 log_to_driver=False)
    register_env(ENV_NAME, env_creator)
    env_config = {"area": args.map, "n_robots": args.robots, "max_cycles": args.max_cycles, "team_ratio": 0.5}
    algo = build_config(env_config, env_runners=args.env_runners, batch=args.batch, seed=args.seed).build_algo()
    rows = []
    try:
        for it in range(1, args.iterations + 1):
            t0 = time.perf_counter()
            result = algo.train()
            row = {
                "iteration": it,
                "episode_return_mean": _metric(result, "episode_return_mean"),
                "coverage_mean": _metric(result, "coverage"),
                "env_steps": int(result.get("num_env_steps_sampled_lifetime",
                                            result.get("env_runners", {}).get("num_env_steps_sampled_lifetime", 0))),
                "seconds": time.perf_counter() - t0,
            }
            rows.append(row)
            print(f"iteration {it:3d}: mean episode return {row['episode_return_mean']:.4f}, "
                  f"mean coverage {100 * row['coverage_mean']:.1f} %, {row['env_steps']} env steps, "
                  f"{row['seconds']:.1f} s", flush=True)
    finally:
        algo.stop()
        ray.shutdown()
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(rows, indent=1))
        print(f"wrote {args.json}")
    return rows


if __name__ == "__main__":
    main()
