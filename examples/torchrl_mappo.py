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
``--collector lean`` collects the same batches as ``Collector`` without the wrapper
(:class:`LeanCollector`, about half the CPU a step); with it ``--map-size LO HI`` and
``--map-repeats K`` choose the procedural training maps. ``--coverage-goal 0.9`` ends an
episode at the harness's 90 % event, ``--clip separate`` clips the actor's and the critic's
gradients each on its own, and ``--val-maps N`` / ``--validate FILE...`` measure the time
to 90 % on held-out procedural maps (:func:`validate`), to choose among checkpoints.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from functools import partial
from pathlib import Path

import numpy as np
import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictModule
from torch import nn
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer, SamplerWithoutReplacement
from torchrl.envs import CatFrames, ParallelEnv, TransformedEnv
from torchrl.envs.utils import ExplorationType, set_exploration_type
from torchrl.objectives import ClipPPOLoss, ValueEstimators

from baselines.torchrl_policy import load_actor, make_actor, save_actor
from sweep_env import torchrl_env
from sweep_env.observations import OBS_BLOCKS
from sweep_env.sweep import SweepEnv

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


class LeanCollector:
    """TorchRL ``Collector``'s batches, stepping ``n_envs`` plain :class:`SweepEnv` copies in this process.

    It writes the keys the ``PettingZooWrapper`` (:func:`sweep_env.torchrl_env`) and the
    ``Collector`` write, with the same values for the same seed and actions up to the
    ``Collector``'s extra first reset: the wrapper's first seeded reset is followed by
    the ``Collector``'s own unseeded one, so the two first episodes differ unless the
    lean copy is reset once more by hand (tests/test_torchrl.py does that, and compares
    with the deterministic actor only; sampled actions are not compared). The keys:
    ``("robot", "observation")``, ``"state"``, the actor's outputs, and under ``"next"``
    the observation and state after the step (the last one of an episode, before the
    reset), ``("robot", "reward" | "done" | "terminated" | "truncated")``, the root
    ``"done"`` and ``("robot", "info", "metric_coverage")`` (NaN but at an episode's last
    step). The batch is ``[n_envs, frames_per_batch // n_envs]``, time last, as a
    ``ParallelEnv`` gives. It skips the wrapper's per-step spec and TensorDict work
    (about 4/5 of a step's CPU at dt 0.25 with 5 robots), so training sees more steps
    in the same CPU time. Every copy's robots end their episodes together; failures
    are not supported (use the wrapper with ``use_mask=True``).
    """

    def __init__(self, n_envs: int, env_kwargs: dict, seed: int, actor, frames_per_batch: int, total_frames: int,
                 exploration_type=ExplorationType.RANDOM, map_size=None, map_repeats: int = 1):
        if env_kwargs.get("failures"):
            raise SystemExit("--collector lean does not take failures: use --collector torchrl")
        if frames_per_batch % n_envs:
            raise SystemExit("--frames-per-batch must be a multiple of --envs with --collector lean")
        if map_size is not None and env_kwargs.get("area") != "random":
            raise SystemExit("--map-size draws procedural maps: it needs --area random")
        self.envs = [SweepEnv(info_metrics="flat", **env_kwargs) for _ in range(n_envs)]
        self.agents = list(self.envs[0].possible_agents)
        # map_size (lo, hi): each side of a procedural map drawn in [lo, hi], from a generator of each copy's own
        self.map_size, self.radius = map_size, float(env_kwargs.get("sweep_radius", 15.0))
        self.map_rngs = [np.random.default_rng([seed, i, 7]) for i in range(n_envs)]
        # map_repeats: a drawn map serves that many episodes (new starts each; a new map costs a world build)
        self.map_repeats, self.episodes = int(map_repeats), [0] * n_envs
        self.obs = np.stack([self._reset(e, seed=seed + 1000 * e) for e in range(n_envs)])
        self.actor, self.steps, self.total = actor, frames_per_batch // n_envs, total_frames
        self.exploration_type = exploration_type  # as Collector's: RANDOM samples the actions

    def _reset(self, e: int, seed=None) -> np.ndarray:
        options = None
        fresh = self.episodes[e] % self.map_repeats == 0
        self.episodes[e] += 1
        if self.map_size is not None and fresh:
            from areas.procgen import random_area

            rng = self.map_rngs[e]
            size = tuple(float(x) for x in rng.uniform(*self.map_size, size=2))
            options = {"area": random_area(rng, sweep_radius=self.radius, size=size)}
        return self._rows(self.envs[e].reset(seed=seed, options=options)[0])

    def _rows(self, per_agent: dict) -> np.ndarray:
        return np.stack([per_agent[a] for a in self.agents]).astype(np.float32)

    def __iter__(self):
        n_envs, k = len(self.envs), len(self.agents)
        done_frames = 0
        while done_frames < self.total:
            shape = (n_envs, self.steps, k)
            next_obs = np.empty(shape + self.obs.shape[-1:], np.float32)
            reward = np.empty(shape, np.float32)
            term, trunc = np.zeros(shape, bool), np.zeros(shape, bool)
            coverage = np.full(shape, np.nan, np.float32)
            steps = []
            for t in range(self.steps):
                td = TensorDict({(ROBOT, "observation"): torch.from_numpy(self.obs.copy())}, batch_size=[n_envs])
                with torch.no_grad(), set_exploration_type(self.exploration_type):
                    td = self.actor(td)
                steps.append(td)
                action = td[ROBOT, "action"].numpy()
                for e, env in enumerate(self.envs):
                    obs, rew, te, tr, infos = env.step({a: action[e, j] for j, a in enumerate(self.agents)})
                    next_obs[e, t] = self._rows(obs)
                    reward[e, t] = [rew[a] for a in self.agents]
                    term[e, t] = [te[a] for a in self.agents]
                    trunc[e, t] = [tr[a] for a in self.agents]
                    if (term[e, t] | trunc[e, t]).all():
                        coverage[e, t] = [infos[a]["metric_coverage"] for a in self.agents]
                        self.obs[e] = self._reset(e)
                    else:
                        self.obs[e] = next_obs[e, t]
            data = torch.stack(steps, dim=1)
            data["state"] = data[ROBOT, "observation"].flatten(-2)
            nobs = torch.from_numpy(next_obs)
            done = torch.from_numpy(term | trunc)
            data["next"] = TensorDict({
                (ROBOT, "observation"): nobs, "state": nobs.flatten(-2),
                (ROBOT, "reward"): torch.from_numpy(reward).unsqueeze(-1),
                (ROBOT, "done"): done.unsqueeze(-1), (ROBOT, "terminated"): torch.from_numpy(term).unsqueeze(-1),
                (ROBOT, "truncated"): torch.from_numpy(trunc).unsqueeze(-1),
                (ROBOT, "info", "metric_coverage"): torch.from_numpy(coverage),
                "done": done.all(-1, keepdim=True), "terminated": torch.from_numpy(term).all(-1, keepdim=True),
                "truncated": torch.from_numpy(trunc).all(-1, keepdim=True),
            }, batch_size=[n_envs, self.steps])
            done_frames += data.numel()
            yield data

    def update_policy_weights_(self) -> None:
        """Nothing to do: the copies act with the training actor itself."""

    def shutdown(self) -> None:
        for env in self.envs:
            env.close()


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
            "milestone_bonus": args.milestone_bonus, "time_penalty": args.time_penalty,
            "coverage_goal": args.coverage_goal}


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
    lean = args.collector == "lean"
    if (args.map_size is not None or args.map_repeats != 1) and not lean:
        raise SystemExit("--map-size and --map-repeats need --collector lean")
    if args.map_repeats != 1 and args.map_size is None:
        raise SystemExit("--map-repeats needs --map-size (the maps LeanCollector draws itself)")
    if lean and args.frame_stack != 1:
        raise SystemExit("--collector lean reads one frame: use --collector torchrl with --frame-stack")
    if args.envs > 1 and not lean:  # one process per copy, each drawing its own maps
        env = ParallelEnv(args.envs, [partial(torchrl_env, seed=args.seed + 1000 * i, **env_kwargs(args))
                                      for i in range(args.envs)])
    else:  # the lean collector only reads the specs off it
        env = torchrl_env(seed=args.seed, **env_kwargs(args))
    env = stacked(env, args.frame_stack)
    obs_dim = env.observation_spec[ROBOT, "observation"].shape[-1]
    state_dim = env.observation_spec["state"].shape[-1]
    actor = make_actor(obs_dim, args.hidden, args.depth)
    if args.init:
        widen_from(actor, args.init, obs_dim, args.frame_stack)
    critic = TensorDictModule(StateCritic(state_dim, args.robots, args.hidden, args.depth),
                              in_keys=["state"], out_keys=[(ROBOT, "state_value")])
    if lean:
        env.close()
        collector = LeanCollector(args.envs, env_kwargs(args), args.seed, actor, args.frames_per_batch, args.frames,
                                  map_size=args.map_size, map_repeats=args.map_repeats)
    else:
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
    cpu0 = float(curve[-1].get("cpu_minutes", 0.0)) if curve else 0.0

    def checkpoint():
        if args.save:
            save_actor(args.save, actor, **sizes, env_kwargs=env_kwargs(args), frames=frames, map_size=args.map_size,
                       map_repeats=args.map_repeats,
                       minutes=(time.perf_counter() - start) / 60.0, curve=curve)
            if args.keep_checkpoints:  # each one kept, to choose by the validation maps afterwards
                kept = args.save.with_name(f"{args.save.stem}.{frames}{args.save.suffix}")
                kept.write_bytes(args.save.read_bytes())
        if args.curve:
            Path(args.curve).write_text(json.dumps({"env_kwargs": env_kwargs(args), "map_size": args.map_size,
                                                    "map_repeats": args.map_repeats, "curve": curve}, indent=1))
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
                if args.clip == "separate":  # the critic's large value-loss gradients do not shrink the actor's
                    nn.utils.clip_grad_norm_(list(loss.actor_network_params.values(True, True)), 1.0)
                    nn.utils.clip_grad_norm_(list(loss.critic_network_params.values(True, True)), 1.0)
                else:
                    nn.utils.clip_grad_norm_(loss.parameters(), 1.0)
                optim.step()
        collector.update_policy_weights_()
        point = {"iteration": it, "frames": frames, "minutes": (time.perf_counter() - start) / 60.0,
                 "cpu_minutes": cpu0 + time.process_time() / 60.0,  # this process's (lean: all of it)
                 "episodes": int(ended.sum()), "coverage": float(cov.mean()) if len(cov) else None,
                 "reward": float(nxt[ROBOT, "reward"].sum(-2).mean())}
        curve.append(point)
        if not args.quiet:
            c = "—" if point["coverage"] is None else f"{point['coverage']:.3f}"
            print(f"it {it:4d}  frames {frames:8d}  {point['minutes']:6.1f} min  episodes {point['episodes']:3d}  "
                  f"final coverage {c}", flush=True)
        if (it + 1) % args.checkpoint_every == 0:
            if args.val_maps:
                point.update(validate(actor, env_kwargs(args), args.val_maps, map_size=args.val_map_size))
                if not args.quiet:
                    print(f"   validation: {point['val_t90']:.1f} s to 90 % ({point['val_missed']} missed)", flush=True)
            checkpoint()
        if args.minutes and point["minutes"] - minutes0 >= args.minutes:
            break
    collector.shutdown()
    checkpoint()
    return {"frames": frames, "minutes": (time.perf_counter() - start) / 60.0, "curve": curve, "actor": actor}


def validate(actor, kwargs: dict, n_maps: int, seed: int = 10**6, max_steps: int = 800, map_size=None) -> dict:
    """The deterministic actor on ``n_maps`` procedural maps training never draws: mean time to 90 %.

    Each map is ``area="random"`` reset with seed ``seed + i`` (training seeds are small;
    with ``map_size`` (lo, hi) the map is ``random_area`` of that seed with sides drawn in
    [lo, hi]), the episode ending at 90 % coverage or after ``max_steps`` (or when every
    robot has failed, with ``failures`` in ``kwargs``); a map below 90 % at the end counts
    as ``max_steps`` (so the mean is a lower bound then) and in ``missed``.
    ``val_times`` lists each map's. It picks among checkpoints without looking at the
    built-in maps the harness scores.
    """
    from areas.procgen import random_area

    kw = dict(kwargs, area="random", coverage_goal=0.9, max_cycles=max_steps, info_metrics=False)
    env = SweepEnv(**kw)
    times, missed = [], 0
    for i in range(n_maps):
        options = None
        if map_size is not None:
            rng = np.random.default_rng(seed + i)
            size = tuple(float(x) for x in rng.uniform(*map_size, size=2))
            options = {"area": random_area(rng, sweep_radius=float(kw.get("sweep_radius", 15.0)), size=size)}
        obs, _ = env.reset(seed=seed + i, options=options)
        steps = 0
        # until the episode ends: env.agents empties then, also when some robots end terminated
        # and others truncated (with failures), which no all(term) / all(trunc) test catches
        while env.agents:
            live = list(env.agents)
            td = TensorDict({(ROBOT, "observation"): torch.from_numpy(np.stack([obs[a] for a in live]))}, [])
            with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
                action = actor(td)[ROBOT, "action"].numpy()
            obs, _, _, _, _ = env.step({a: action[j] for j, a in enumerate(live)})
            steps += 1
        miss = env.coverage < kw["coverage_goal"]
        missed += miss
        times.append((max_steps if miss else steps) * env.dt)
    env.close()
    return {"val_t90": float(np.mean(times)), "val_missed": missed, "val_times": times}


def plot_curve(curve: list[dict], png, title: str = "MAPPO on procedural maps (area='random')") -> None:
    """Final coverage of the episodes that ended in each iteration, against frames (and a running mean)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pts = [(p["frames"], p["coverage"]) for p in curve if p["coverage"] is not None]
    val = [(p["frames"], p["val_t90"]) for p in curve if p.get("val_t90") is not None]
    if val:  # the validation maps' time to 90 % below (coverage-goal episodes stop at 0.9)
        fig, (ax, bx) = plt.subplots(2, 1, figsize=(6, 5.5), sharex=True)
        bx.plot(*np.array(val).T, "o-", ms=3, color="C2", label="validation maps (held out, deterministic)")
        bx.set_ylabel("mean time to 90 % (s)")
        bx.set_xlabel("environment steps (frames)")
        bx.grid(alpha=0.3)
        bx.legend(loc="upper right", fontsize=8)
    else:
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
    if not val:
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
    p.add_argument("--coverage-goal", type=float, default=0.99,
                   help="a training episode ends when the team has covered this fraction (the environment's "
                        "default 0.99; 0.9: the return measures the time to the harness's 90 %% score)")
    p.add_argument("--map-size", type=float, nargs=2, default=None, metavar=("LO", "HI"),
                   help="with --collector lean: each side of a training map drawn in [LO, HI] (default: the "
                        "environment's procedural maps, 10-26.7 sweep radii a side)")
    p.add_argument("--map-repeats", type=int, default=1,
                   help="with --map-size: each drawn map serves this many episodes, from new starts")
    p.add_argument("--collector", choices=("torchrl", "lean"), default="torchrl",
                   help="torchrl: TorchRL's Collector on the PettingZooWrapper; lean: LeanCollector, the same "
                        "batches from plain environment copies in this process (about 4x fewer CPU ms a step)")
    p.add_argument("--clip", choices=("joint", "separate"), default="joint",
                   help="gradient-norm clipping (1.0) of actor and critic together or each on its own")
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
    p.add_argument("--val-maps", type=int, default=0,
                   help="at each checkpoint, the deterministic actor's mean time to 90 %% on this many procedural "
                        "maps training never draws (validate(); 0: off)")
    p.add_argument("--save", type=Path, default=None, help="the actor file (baselines.torchrl_policy.save_actor)")
    p.add_argument("--val-map-size", type=float, nargs=2, default=None, metavar=("LO", "HI"),
                   help="the validation maps' sides drawn in [LO, HI] (default: the environment's procedural maps)")
    p.add_argument("--validate", type=Path, nargs="+", default=None,
                   help="skip training: each saved actor's validation (--val-maps, --val-map-size) on its own "
                        "training environment's options")
    p.add_argument("--keep-checkpoints", action="store_true",
                   help="also keep every checkpoint as SAVE's name with its frames (e.g. mappo.48000.pt)")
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
    # checked before any work: unchecked, these failed deep inside (modulo by zero, numpy's
    # uniform, procgen) or silently (negative repeats, a NaN validation mean)
    if args.map_repeats < 1:
        p.error(f"--map-repeats must be at least 1 (episodes per drawn map), got {args.map_repeats}")
    for flag, size in (("--map-size", args.map_size), ("--val-map-size", args.val_map_size)):
        if size is not None and not (math.isfinite(size[0]) and math.isfinite(size[1]) and 0 < size[0] <= size[1]):
            p.error(f"{flag} LO HI needs finite sides with 0 < LO <= HI, got {size[0]:g} {size[1]:g}")
    if args.val_maps < 0:
        p.error(f"--val-maps must be >= 0 (0: no validation), got {args.val_maps}")
    if not (0.0 < args.coverage_goal <= 1.0):
        p.error(f"--coverage-goal must be a fraction in (0, 1], got {args.coverage_goal:g}")
    out: dict = {}
    if args.validate:
        out["validation"] = {}
        for path in args.validate:
            actor, info = load_actor(path)
            if info["frame_stack"] != 1:
                raise SystemExit(f"--validate {path}: a frame-stacked actor; validate() feeds one frame")
            res = validate(actor, info["meta"]["env_kwargs"], args.val_maps or 6, map_size=args.val_map_size)
            out["validation"][str(path)] = res
            print(f"{path}: {res['val_t90']:.1f} s to 90 % ({res['val_missed']} missed) "
                  f"{[round(t, 1) for t in res['val_times']]}", flush=True)
        return out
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
