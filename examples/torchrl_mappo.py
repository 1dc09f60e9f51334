"""Shared-parameter MAPPO with TorchRL: trained on procedural maps, scored on built-in maps it never saw.

- Environment: :func:`sweep_env.torchrl_env` with ``area="random"`` (a new procedural
  floor plan at every reset), ``robot_sets=False`` (no per-robot polygons: faster), the
  robots in one group ``"robot"`` and the global ``state()``.
- Actor: one MLP shared by every robot (:func:`baselines.torchrl_policy.make_actor`,
  TanhNormal actions in [-1, 1]) on the robot's own observation.
- Critic: centralised, an MLP on ``state()`` (all robots' observations) giving one
  value per robot.
- Loop: TorchRL's ``Collector`` -> GAE -> ``ClipPPOLoss`` over minibatches, with a
  wall-clock budget (``--minutes``) as well as a frame budget; the actor is saved
  every ``--checkpoint-every`` iterations (a partial run still yields a model), with
  the learning curve (``--curve``: JSON, ``--png``: the plot).
- Evaluation (``--eval-maps``): the harness scores the learned team beside the
  planned and reactive teams on the same seeds and starts, as
  ``sweep-compare --policies ... torchrl --torchrl-model FILE`` does.

Run ``python examples/torchrl_mappo.py --minutes 50 --save mappo.pt --curve curve.json --png curve.png
--eval-maps cross l_room office kurabayashi1996``; ``--frames 400 --frames-per-batch 200`` is a smoke test.
``--init FILE`` continues from a saved actor (its observation a prefix of this one's: the
``coverage_map`` block's inputs start with zero weights), ``--critic-warmup N`` trains the
fresh critic alone for the first N iterations. ``--frame-stack K`` feeds the actor each
robot's last K observations (TorchRL's ``CatFrames``; with ``--init`` the saved actor's
weights read the newest frame, the older ones start at zero). ``--scarcity-cap``,
``--milestone-bonus`` and ``--time-penalty`` switch on the environment's finishing reward
terms (:mod:`sweep_env.rewards`), which pay for the last of the ground.
"""

from __future__ import annotations

import argparse
import json
import time
from functools import partial
from pathlib import Path

import numpy as np
import torch
from tensordict.nn import TensorDictModule
from torch import nn
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer, SamplerWithoutReplacement
from torchrl.envs import CatFrames, ParallelEnv, TransformedEnv
from torchrl.objectives import ClipPPOLoss, ValueEstimators

from baselines.torchrl_policy import load_actor, make_actor, save_actor
from sweep_env import torchrl_env
from sweep_env.observations import OBS_BLOCKS

ROBOT = "robot"


class StateCritic(nn.Module):
    """A centralised critic: ``state()`` (all robots' observations) -> one value per robot."""

    def __init__(self, state_dim: int, n_robots: int, hidden: int, depth: int):
        super().__init__()
        layers, width = [], state_dim
        for _ in range(depth):
            layers += [nn.Linear(width, hidden), nn.Tanh()]
            width = hidden
        layers.append(nn.Linear(width, n_robots))
        self.net = nn.Sequential(*layers)

    def forward(self, state):
        return self.net(state).unsqueeze(-1)  # (..., n_robots, 1), as ("robot", "state_value")


def widen_from(actor, path, obs_dim: int, frame_stack: int = 1) -> None:
    """Start ``actor`` as the saved one at ``path``, whose observation is a prefix of this one's.

    The weights of the first layer for the new inputs (blocks appended after the saved
    model's, such as ``coverage_map``, and with ``frame_stack`` > 1 the older frames: the
    saved weights read the newest frame, the last of the stack) are zero, so the widened
    actor acts exactly as the saved one until training changes them.
    """
    old, info = load_actor(path)
    if info["frame_stack"] != 1:
        raise SystemExit(f"--init {path}: a frame-stacked actor ({info['frame_stack']} frames) cannot be widened")
    n = info["obs_dim"]
    frame = obs_dim // frame_stack
    at = obs_dim - frame  # the newest frame's first input
    if info["depth"] != len([m for m in actor.modules() if isinstance(m, nn.Linear)]) - 1 or n > frame:
        raise SystemExit(f"--init {path}: its actor (obs {n}, depth {info['depth']}) does not fit this one")
    new_sd, old_sd = actor.state_dict(), old.state_dict()
    with torch.no_grad():
        for key, w in old_sd.items():
            if new_sd[key].shape == w.shape:
                new_sd[key].copy_(w)
            elif w.ndim == 2 and new_sd[key].shape == (w.shape[0], obs_dim) and w.shape[1] == n:
                new_sd[key].zero_()
                new_sd[key][:, at:at + n].copy_(w)
            else:
                raise SystemExit(f"--init {path}: {key} has shape {tuple(w.shape)}, this actor's "
                                 f"{tuple(new_sd[key].shape)}: give the same --hidden and --depth")
    actor.load_state_dict(new_sd)


def env_kwargs(args) -> dict:
    return {"area": args.area, "n_robots": args.robots, "sweep_radius": args.radius, "dt": args.dt,
            "max_cycles": args.max_cycles, "robot_sets": False, "team_ratio": args.team_ratio,
            "obs_blocks": list(args.obs_blocks), "coverage_grid": args.coverage_grid,
            "collision_weight": args.collision_weight, "scarcity_cap": args.scarcity_cap,
            "milestone_bonus": args.milestone_bonus, "time_penalty": args.time_penalty}


def stacked(env, k: int):
    """``env`` with each robot's last ``k`` observations in ``("robot", "observation")`` (k = 1: as it is)."""
    if k == 1:
        return env
    key = (ROBOT, "observation")
    # the root "_reset" (every robot ends together): CatFrames cannot pick among the nested ones
    return TransformedEnv(env, CatFrames(N=k, dim=-1, in_keys=[key], out_keys=[key], reset_key="_reset"))


def train(args) -> dict:
    torch.manual_seed(args.seed)
    torch.set_num_threads(args.threads)
    if args.envs > 1:  # one process per copy, each drawing its own maps
        env = ParallelEnv(args.envs, [partial(torchrl_env, seed=args.seed + 1000 * i, **env_kwargs(args))
                                      for i in range(args.envs)])
    else:
        env = torchrl_env(seed=args.seed, **env_kwargs(args))
    env = stacked(env, args.frame_stack)
    obs_dim = env.observation_spec[ROBOT, "observation"].shape[-1]
    state_dim = env.observation_spec["state"].shape[-1]
    actor = make_actor(obs_dim, args.hidden, args.depth)
    if args.init:
        widen_from(actor, args.init, obs_dim, args.frame_stack)
    critic = TensorDictModule(StateCritic(state_dim, args.robots, args.hidden, args.depth),
                              in_keys=["state"], out_keys=[(ROBOT, "state_value")])
    collector = Collector(env, actor, frames_per_batch=args.frames_per_batch, total_frames=args.frames)
    buffer = ReplayBuffer(storage=LazyTensorStorage(args.frames_per_batch),
                          sampler=SamplerWithoutReplacement(), batch_size=args.minibatch)
    loss = ClipPPOLoss(actor_network=actor, critic_network=critic, clip_epsilon=0.2,
                       entropy_coeff=args.entropy, normalize_advantage=True)
    loss.set_keys(reward=(ROBOT, "reward"), action=(ROBOT, "action"), value=(ROBOT, "state_value"),
                  sample_log_prob=(ROBOT, "action_log_prob"), done=(ROBOT, "done"),
                  terminated=(ROBOT, "terminated"))
    loss.make_value_estimator(ValueEstimators.GAE, gamma=args.gamma, lmbda=0.95)
    optim = torch.optim.Adam(loss.parameters(), lr=args.lr)

    sizes = {"obs_dim": obs_dim, "hidden": args.hidden, "depth": args.depth, "frame_stack": args.frame_stack}
    curve: list[dict] = []
    frames, minutes0 = 0, 0.0
    if args.init:  # the saved actor's own training comes first in the budget and the curve
        prior = load_actor(args.init)[1]["meta"]
        curve = [dict(p, stage="init") for p in prior.get("curve", [])]
        frames, minutes0 = int(prior.get("frames", 0)), float(prior.get("minutes", 0.0))
    start = time.perf_counter() - 60.0 * minutes0

    def checkpoint():
        if args.save:
            save_actor(args.save, actor, **sizes, env_kwargs=env_kwargs(args), frames=frames,
                       minutes=(time.perf_counter() - start) / 60.0, curve=curve)
        if args.curve:
            Path(args.curve).write_text(json.dumps({"env_kwargs": env_kwargs(args), "curve": curve}, indent=1))
        if args.png and curve:
            plot_curve(curve, args.png)

    for it, data in enumerate(collector):
        frames += data.numel()
        nxt = data["next"]
        # episode ends in this batch: the flat metrics of the last step (NaN before it)
        ended = nxt["done"].squeeze(-1)
        cov = nxt[ROBOT, "info", "metric_coverage"][..., 0][ended]
        data[("next", ROBOT, "reward")] = nxt[ROBOT, "reward"] * args.reward_scale
        with torch.no_grad():
            loss.value_estimator(data, params=loss.critic_network_params,
                                 target_params=loss.target_critic_network_params)
        buffer.extend(data.reshape(-1))
        for _ in range(args.epochs):
            for _ in range(args.frames_per_batch // args.minibatch):
                batch = buffer.sample()
                parts = loss(batch)
                total = parts["loss_critic"]
                if it >= args.critic_warmup:  # a fresh critic learns the values first
                    total = total + parts["loss_objective"] + parts["loss_entropy"]
                optim.zero_grad()
                total.backward()
                nn.utils.clip_grad_norm_(loss.parameters(), 1.0)
                optim.step()
        collector.update_policy_weights_()
        point = {"iteration": it, "frames": frames, "minutes": (time.perf_counter() - start) / 60.0,
                 "episodes": int(ended.sum()), "coverage": float(cov.mean()) if len(cov) else None,
                 "reward": float(nxt[ROBOT, "reward"].sum(-2).mean())}
        curve.append(point)
        if not args.quiet:
            c = "—" if point["coverage"] is None else f"{point['coverage']:.3f}"
            print(f"it {it:4d}  frames {frames:8d}  {point['minutes']:6.1f} min  episodes {point['episodes']:3d}  "
                  f"final coverage {c}", flush=True)
        if (it + 1) % args.checkpoint_every == 0:
            checkpoint()
        if args.minutes and point["minutes"] - minutes0 >= args.minutes:
            break
    collector.shutdown()
    checkpoint()
    return {"frames": frames, "minutes": (time.perf_counter() - start) / 60.0, "curve": curve, "actor": actor}


def plot_curve(curve: list[dict], png, title: str = "MAPPO on procedural maps (area='random')") -> None:
    """Final coverage of the episodes that ended in each iteration, against frames (and a running mean)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pts = [(p["frames"], p["coverage"]) for p in curve if p["coverage"] is not None]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    init = [p["frames"] for p in curve if p.get("stage") == "init"]
    if init and len(init) < len(curve):
        ax.axvline(max(init), color="grey", lw=1, ls="--", label="continued with --init from here")
    if pts:
        x, y = np.array(pts).T
        ax.plot(x, y, ".", alpha=0.4, label="episodes ending in an iteration")
        w = max(1, len(y) // 10)
        trailing = [y[max(0, i + 1 - w):i + 1].mean() for i in range(len(y))]
        ax.plot(x, trailing, "-", label=f"mean of the last {w} iterations")
    ax.set_xlabel("environment steps (frames)")
    ax.set_ylabel("final coverage of an episode")
    ax.set_title(title, fontsize=10)
    ax.set_ylim(0, 1)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


def evaluate(args, model_path) -> list[dict]:
    """The harness on unseen built-in maps: the learned team beside the planned and reactive ones."""
    from baselines.compare import format_table, summarise
    from baselines.harness import run_many
    from baselines.spec import RunSpec

    policies = list(args.eval_policies)
    specs = [RunSpec(p, m, n_robots=args.eval_robots, radius=args.radius, seed=s, max_time=args.eval_max_time,
                     policy_kwargs={"model": str(model_path)} if p == "torchrl" else {})
             for m in args.eval_maps for p in policies for s in range(args.eval_seeds)]
    records = run_many(specs, processes=args.processes, progress=False)
    print(format_table(summarise(records), 0.99))
    return records


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--area", default="random", help="training maps (default: a procedural one every episode)")
    p.add_argument("--dt", type=float, default=0.1,
                   help="training step (s); the harness scores at dt=0.1, the default")
    p.add_argument("--robots", type=int, default=5)
    p.add_argument("--radius", type=float, default=15.0)
    p.add_argument("--max-cycles", type=int, default=500, help="steps per training episode")
    p.add_argument("--team-ratio", type=float, default=0.5)
    p.add_argument("--obs-blocks", nargs="+", default=[*OBS_BLOCKS, "coverage_map"],
                   help="observation blocks (default: the default ones and the map-scale coverage_map)")
    p.add_argument("--coverage-grid", type=int, default=8, help="cells per side of the coverage_map block")
    p.add_argument("--collision-weight", type=float, default=0.002,
                   help="reward lost per step in contact (the environment's default is 0.001; 0.005 made a "
                        "timid team, see the README)")
    p.add_argument("--scarcity-cap", type=float, default=1.0,
                   help="the area reward times min(cap, 1/(1-coverage)) (1: off; sweep_env.rewards)")
    p.add_argument("--milestone-bonus", type=float, default=0.0,
                   help="reward to every robot when the team reaches 90, 95, 99 %% coverage (0: off)")
    p.add_argument("--time-penalty", type=float, default=0.0, help="reward lost by every robot every step (0: off)")
    p.add_argument("--frame-stack", type=int, default=1,
                   help="the actor reads each robot's last K observations (1: the current one only)")
    p.add_argument("--frames", type=int, default=2_000_000, help="frame budget (env steps)")
    p.add_argument("--minutes", type=float, default=0.0, help="wall-clock budget (0: none)")
    p.add_argument("--frames-per-batch", type=int, default=2000)
    p.add_argument("--minibatch", type=int, default=500)
    p.add_argument("--epochs", type=int, default=4)
    p.add_argument("--lr", type=float, default=3e-4)
    p.add_argument("--gamma", type=float, default=0.99)
    p.add_argument("--entropy", type=float, default=1e-3)
    p.add_argument("--reward-scale", type=float, default=100.0)
    p.add_argument("--hidden", type=int, default=256)
    p.add_argument("--depth", type=int, default=2)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--envs", type=int, default=1, help="copies of the environment, one process each (ParallelEnv)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--checkpoint-every", type=int, default=5)
    p.add_argument("--save", type=Path, default=None, help="the actor file (baselines.torchrl_policy.save_actor)")
    p.add_argument("--curve", type=Path, default=None, help="the learning curve as JSON")
    p.add_argument("--png", type=Path, default=None, help="the learning curve as a PNG")
    p.add_argument("--load", type=Path, default=None, help="skip training: evaluate this saved actor")
    p.add_argument("--init", type=Path, default=None,
                   help="start from this saved actor (its observation a prefix of this one: zero weights for the "
                        "new blocks)")
    p.add_argument("--critic-warmup", type=int, default=0,
                   help="iterations that train the critic alone (with --init: the actor waits for values)")
    p.add_argument("--eval-maps", nargs="*", default=[])
    p.add_argument("--eval-policies", nargs="+",
                   default=["planned", "random_walk", "bounce", "spiral", "wall_follow", "potential_field", "torchrl"])
    p.add_argument("--eval-robots", type=int, default=5)
    p.add_argument("--eval-seeds", type=int, default=3)
    p.add_argument("--eval-max-time", type=float, default=300.0)
    p.add_argument("--eval-json", type=Path, default=None)
    p.add_argument("--processes", type=int, default=1)
    p.add_argument("--quiet", action="store_true")
    args = p.parse_args(argv)
    if args.frames_per_batch % args.minibatch:
        p.error("--frames-per-batch must be a multiple of --minibatch")
    out: dict = {}
    model = args.load
    if model is None:
        out = train(args)
        model = args.save
    if args.eval_maps:
        if model is None:
            p.error("--eval-maps needs a model: --save (to train one) or --load")
        records = evaluate(args, model)
        out["records"] = records
        if args.eval_json:
            args.eval_json.write_text(json.dumps(records, indent=1, default=lambda o: None if o != o else str(o)))
    return out


if __name__ == "__main__":
    main()
