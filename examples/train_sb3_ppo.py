"""Parameter-shared PPO (Stable-Baselines3 + SuperSuit) for a small sweeping team.

Run ``python examples/train_sb3_ppo.py --timesteps 100000 --json ppo.json --png ppo.png``
(needs ``pip install coopsweep[rl]``). Every robot is one slot of a SuperSuit
vector environment (``pettingzoo_env_to_vec_env_v1``), several copies of the team
are stacked (``concat_vec_envs_v1``), and one PPO network acts for all of them.
At the end the trained policy and uniform random actions each play the same
evaluation seeds over the same horizon through the comparison harness; both
coverages are printed (``--json`` writes ``trained_coverage`` and
``random_coverage``, ``--png`` the learning curve, ``--save`` the model for
``sweep-compare --policies sb3 --sb3-model FILE``).

Two SuperSuit details are handled here: it needs identical spaces for all
agents (checked before training), and it reports the time limit as a plain
``done``, which would teach the value function that the episode's end is a
terminal state; :class:`MarkTruncation` tags those steps ``TimeLimit.truncated``
so that PPO bootstraps from the last observation instead.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

import sweep_env
from baselines.harness import RunSpec, run_episode
from baselines.learned import RandomActions, SB3Policy

#: The small task: 3 robots on the cross map, 20 simulated seconds per episode.
MAP, N_ROBOTS, RADIUS = "cross", 3, 15.0
ENV_KWARGS = {
    "max_cycles": 200,
    # half local, half team reward: each robot sweeps new ground but gains from its mates' too
    "team_ratio": 0.5,
    "collision_weight": 0.002,
    # the default observation blocks, so that sweep-compare's default environment fits the saved model
}
#: Per-step rewards are fractions of the map (~1e-3); scaled so that value targets are of order 1.
REWARD_SCALE = 100.0
PPO_KWARGS = {
    "n_steps": 256,
    "batch_size": 512,
    "n_epochs": 10,
    "learning_rate": 3e-4,
    "gamma": 0.98,
    "gae_lambda": 0.95,
    "clip_range": 0.2,
    "ent_coef": 0.0,
    "policy_kwargs": {"net_arch": [128, 128]},
}
EVAL_SEEDS = tuple(range(1000, 1008))


def _wrappers():
    from pettingzoo.utils.wrappers import BaseParallelWrapper

    class MarkTruncation(BaseParallelWrapper):
        """Tag time-limit ends ``TimeLimit.truncated`` (SB3 then bootstraps) and scale the rewards."""

        def __init__(self, env, reward_scale: float = 1.0):
            super().__init__(env)
            self.reward_scale = float(reward_scale)

        def reset(self, seed=None, options=None):
            return self.env.reset(seed=seed, options=options)

        def step(self, actions):
            obs, rew, terms, truncs, infos = self.env.step(actions)
            for a in truncs:
                if truncs[a] and not terms[a]:
                    infos[a] = {**infos[a], "TimeLimit.truncated": True}
            rew = {a: r * self.reward_scale for a, r in rew.items()}
            return obs, rew, terms, truncs, infos

    return MarkTruncation


def _seeded(vec):
    """SuperSuit's SB3 wrapper cannot ``seed()``; keep the seed and pass it to the next reset instead."""
    from stable_baselines3.common.vec_env import VecEnvWrapper

    class SeedOnReset(VecEnvWrapper):
        def __init__(self, venv):
            super().__init__(venv)
            self._seed = None

        def seed(self, seed=None):
            self._seed = seed
            return [seed] * self.num_envs

        def reset(self):
            obs, self.venv.reset_infos = self.venv.venv.reset(seed=self._seed)
            self._seed = None
            return obs

        def step_wait(self):
            return self.venv.step_wait()

    return SeedOnReset(vec)


def check_shared_spaces(env) -> None:
    """SuperSuit stacks the agents into one vector env: every robot needs the same spaces."""
    a0 = env.possible_agents[0]
    for a in env.possible_agents[1:]:
        if env.observation_space(a) != env.observation_space(a0) or env.action_space(a) != env.action_space(a0):
            raise ValueError(f"{a} and {a0} have different spaces; parameter sharing needs identical spaces")


def make_vec_env(num_envs: int, num_cpus: int, seed: int):
    """``num_envs`` copies of the team, each robot one slot: ``num_envs * N_ROBOTS`` slots for SB3."""
    import supersuit as ss

    env = sweep_env.parallel_env(area=MAP, n_robots=N_ROBOTS, sweep_radius=RADIUS, **ENV_KWARGS)
    check_shared_spaces(env)
    env = _wrappers()(env, REWARD_SCALE)
    vec = ss.pettingzoo_env_to_vec_env_v1(env)
    vec = ss.concat_vec_envs_v1(vec, num_envs, num_cpus=num_cpus, base_class="stable_baselines3")
    vec = _seeded(vec)
    vec.seed(seed)
    return vec


def _coverage_callback():
    from stable_baselines3.common.callbacks import BaseCallback

    class EpisodeCoverage(BaseCallback):
        """Collect (timestep, team coverage) at the end of every training episode."""

        def __init__(self):
            super().__init__()
            self.curve: list[tuple[int, float]] = []

        def _on_step(self) -> bool:
            for i, info in enumerate(self.locals["infos"]):
                # every robot of a team reports the same metrics: take the first slot of each team
                if i % N_ROBOTS == 0 and "metrics" in info:
                    self.curve.append((int(self.num_timesteps), float(info["metrics"]["coverage"])))
            return True

    return EpisodeCoverage()


def evaluate(policy_factory, seeds, label: str) -> list[float]:
    """Coverage of each evaluation seed through the harness (same horizon as training)."""
    env_kwargs = dict(ENV_KWARGS)
    max_time = env_kwargs["max_cycles"] * 0.1
    out = []
    for s in seeds:
        spec = RunSpec(label, MAP, N_ROBOTS, RADIUS, seed=s, max_time=max_time, env_kwargs=env_kwargs)
        out.append(run_episode(spec, policy=policy_factory())["coverage"])
    return out


def _plot(path: Path, curve, trained: float, random_: float, timesteps: int):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    if curve:
        c = np.asarray(curve, float)
        ax.plot(c[:, 0], 100 * c[:, 1], ".", ms=2, color="0.7", label="training episodes")
        w = max(1, min(50, len(c) // 10))
        smooth = np.convolve(c[:, 1], np.ones(w) / w, mode="valid")
        ax.plot(c[w - 1:, 0], 100 * smooth, color="C0", lw=2, label=f"moving mean ({w} episodes)")
    ax.axhline(100 * trained, color="C2", ls="--", label=f"trained, deterministic: {100 * trained:.1f} %")
    ax.axhline(100 * random_, color="C3", ls=":", label=f"random actions: {100 * random_:.1f} %")
    ax.set_xlim(0, timesteps)
    ax.set_xlabel("timesteps (robot steps)")
    ax.set_ylabel("team coverage at episode end (%)")
    ax.set_title(f"PPO, shared policy: {MAP}, {N_ROBOTS} robots, {ENV_KWARGS['max_cycles']} steps per episode")
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps", type=int, default=100_000, help="PPO timesteps, robot steps (default 100000)")
    parser.add_argument("--seed", type=int, default=0, help="training seed (default 0)")
    parser.add_argument("--envs", type=int, default=4, help="team copies stacked for PPO (default 4)")
    parser.add_argument("--cpus", type=int, default=min(2, os.cpu_count() or 1),
                        help="worker processes stepping the copies (0: in this process; default 2)")
    parser.add_argument("--eval-seeds", type=int, default=len(EVAL_SEEDS), help="evaluation episodes (default 8)")
    parser.add_argument("--json", type=Path, help="write the figures here")
    parser.add_argument("--png", type=Path, help="write the learning curve here")
    parser.add_argument("--save", type=Path, help="save the trained model here (.zip)")
    args = parser.parse_args(argv)
    if args.timesteps < 1:
        parser.error("--timesteps must be >= 1")
    if args.envs < 1 or args.cpus < 0 or args.eval_seeds < 1:
        parser.error("--envs and --eval-seeds must be >= 1, --cpus >= 0")

    import torch
    from stable_baselines3 import PPO

    # the env workers use the other cores; one thread each for the network avoids oversubscription
    torch.set_num_threads(1)
    t0 = time.perf_counter()
    vec = make_vec_env(args.envs, args.cpus, args.seed)
    try:
        model = PPO("MlpPolicy", vec, seed=args.seed, device="cpu", verbose=0, **PPO_KWARGS)
        callback = _coverage_callback()
        model.learn(total_timesteps=args.timesteps, callback=callback)
    finally:
        vec.close()
    train_seconds = time.perf_counter() - t0
    if args.save:
        args.save.parent.mkdir(parents=True, exist_ok=True)
        model.save(args.save)

    seeds = EVAL_SEEDS[: args.eval_seeds] if args.eval_seeds <= len(EVAL_SEEDS) else tuple(
        range(1000, 1000 + args.eval_seeds))
    trained = evaluate(lambda: SB3Policy(model, deterministic=True), seeds, "sb3")
    random_ = evaluate(RandomActions, seeds, "random_actions")
    result = {
        "map": MAP,
        "n_robots": N_ROBOTS,
        "radius": RADIUS,
        "timesteps": int(model.num_timesteps),
        "seed": args.seed,
        "eval_seeds": list(seeds),
        "trained_coverage": float(np.mean(trained)),
        "random_coverage": float(np.mean(random_)),
        "trained_coverage_per_seed": trained,
        "random_coverage_per_seed": random_,
        "train_seconds": train_seconds,
        "wall_seconds": time.perf_counter() - t0,
        "env_kwargs": {k: list(v) if isinstance(v, tuple) else v for k, v in ENV_KWARGS.items()},
        "reward_scale": REWARD_SCALE,
        "ppo_kwargs": PPO_KWARGS,
        "n_envs": args.envs * N_ROBOTS,
        "learning_curve": callback.curve,
    }
    print(f"trained {result['timesteps']} timesteps in {train_seconds:.1f} s "
          f"({len(callback.curve)} training episodes)")
    print(f"coverage over {len(seeds)} episodes of {ENV_KWARGS['max_cycles']} steps: "
          f"trained {100 * result['trained_coverage']:.1f} % "
          f"(±{100 * np.std(trained):.1f}), random actions {100 * result['random_coverage']:.1f} % "
          f"(±{100 * np.std(random_):.1f})")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=1))
        print(f"wrote {args.json}")
    if args.png:
        args.png.parent.mkdir(parents=True, exist_ok=True)
        _plot(args.png, callback.curve, result["trained_coverage"], result["random_coverage"], result["timesteps"])
        print(f"wrote {args.png}")
    if args.save:
        print(f"wrote {args.save}")
    return result


if __name__ == "__main__":
    main()
