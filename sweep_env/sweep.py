"""``SweepEnv``: k robots sweep a polygonal work area (PettingZoo ParallelEnv).

The step is orchestration only: actions -> :mod:`sweep_env.physics` ->
:mod:`sweep_env.coverage` -> :mod:`sweep_env.rewards` and
:mod:`sweep_env.observations`; episode bookkeeping ends in
:class:`sweep_env.metrics.EpisodeMetrics`.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from gymnasium import spaces
from gymnasium.utils import EzPickle, seeding
from pettingzoo import ParallelEnv
from shapely.geometry import Polygon

from areas import DEFAULT_MAP, disc_area, free_space, load_area
from areas.checks import check_bool, check_fraction, check_int, check_number
from areas.frame import LocalFrame
from sweep_env.coverage import TiledCoverage, per_robot, team_coverable_region
from sweep_env.coverage_map import CoverageMap
from sweep_env.errors import PlacementError
from sweep_env.metrics import EpisodeMetrics
from sweep_env.observations import (
    OBS_BLOCKS,
    VELOCITY_BOUND,
    ObservationSpec,
    RayCaster,
    ability_block,
    nearest_neighbors,
    patch_offsets,
)
from sweep_env.physics import MAX_SUBSTEPS, PhysicsWorld, boundary_segments, team_substeps
from sweep_env.rewards import finish_rewards, local_rewards, mix_team

__all__ = ["SweepEnv", "KINEMATICS", "FAILED_BODIES", "SPEED_PER_RADIUS", "INFO_METRICS", "FLAT_METRICS"]

KINEMATICS = ("omni", "unicycle")
#: The default ``max_speed`` in sweep radii per second (4/3: 20 units/s at the default r = 15),
#: kept as a ratio of integers so that r * 4 / 3 gives exactly 20.0 for r = 15.
SPEED_PER_RADIUS_NUM, SPEED_PER_RADIUS_DEN = 4.0, 3.0
SPEED_PER_RADIUS = SPEED_PER_RADIUS_NUM / SPEED_PER_RADIUS_DEN
#: What a failed robot leaves behind (``failed_body``).
FAILED_BODIES = ("obstacle", "removed")
#: Round-off allowance, in steps, when a failure or pause time is compared with the step ends ``n*dt``.
_STEP_TOL = 1e-9
_NEVER = np.iinfo(np.int64).max
#: The forms of the episode metrics in the infos (``info_metrics``).
INFO_METRICS = (True, "flat", False)
#: The scalar metrics that ``info_metrics="flat"`` puts in every step's infos as ``metric_<name>``.
FLAT_METRICS = ("coverage", "covered_area", "coverable_area", "overlap_area", "overlap_ratio", "resweep_area",
                "collisions", "wall_contacts", "contact_time", "blocked_distance", "time", "completion_time")


def _agent_dict(mapping, name: str, agents: list) -> dict:
    if not isinstance(mapping, dict):
        raise TypeError(f"{name} must be a dict {{agent: value}}, got {type(mapping).__name__}")
    bad = [a for a in mapping if a not in agents]
    if bad:
        raise ValueError(f"{name} names unknown agent(s) {bad}: agents are {agents}")
    return mapping


def _check_failures(failures, name: str, agents: list) -> dict:
    """``{agent: time_s}`` checked: a dict of known agents to finite times >= 0 (None: no failures)."""
    if failures is None:
        return {}
    _agent_dict(failures, name, agents)
    return {a: check_number(t, f"{name}[{a!r}] (the failure time in seconds)", minimum=0.0)
            for a, t in failures.items()}


def _check_pauses(pauses, name: str, agents: list) -> dict:
    """``{agent: (time_s, duration_s) or [(time_s, duration_s), ...]}`` checked, as tuples of pairs."""
    if pauses is None:
        return {}
    _agent_dict(pauses, name, agents)
    out = {}
    for agent, spec in pauses.items():
        label = f"{name}[{agent!r}]"
        if isinstance(spec, np.ndarray):
            spec = spec.tolist()
        if not isinstance(spec, (tuple, list)):
            raise TypeError(f"{label} must be a (time_s, duration_s) pair or a list of such pairs, got {spec!r}")
        pairs = [spec] if len(spec) == 2 and not any(isinstance(x, (tuple, list)) for x in spec) else spec
        checked = []
        for pair in pairs:
            if not isinstance(pair, (tuple, list)) or len(pair) != 2:
                raise TypeError(f"{label}: each pause must be a (time_s, duration_s) pair, got {pair!r}")
            checked.append((check_number(pair[0], f"{label} time_s", minimum=0.0),
                            check_number(pair[1], f"{label} duration_s (must be > 0)")))
        out[agent] = tuple(checked)
    return out


def _flat_metrics(m: dict | None, n_robots: int) -> dict:
    """The ``metric_*`` infos of ``info_metrics="flat"``: float numbers and one (n_robots,) array,
    all NaN while ``m`` is None (before the episode's last step); None metrics are NaN too."""
    nan = math.nan
    if m is None:
        out = dict.fromkeys((f"metric_{k}" for k in FLAT_METRICS), nan)
        out["metric_failures"] = out["metric_repairs"] = nan
        out["metric_path_lengths"] = np.full(n_robots, nan, dtype=np.float32)
        return out
    out = {f"metric_{k}": nan if m[k] is None else float(m[k]) for k in FLAT_METRICS}
    out["metric_failures"] = float(len(m["failures"]))
    out["metric_repairs"] = float(sum(m["repairs"].values()))
    out["metric_path_lengths"] = np.asarray(m["path_lengths"], dtype=np.float32)
    return out


def _moving_steps(t: float, dt: float) -> int:
    """Steps a robot failing at ``t`` drives: those that end by ``t`` (``n*dt <= t``)."""
    return math.floor(t / dt + _STEP_TOL)


def _failing_step(t: float, dt: float) -> int:
    """The step a failure at ``t`` takes effect in: the first whose end ``n*dt >= t`` (at least 1)."""
    return max(1, math.ceil(t / dt - _STEP_TOL))


def _rows_among(rows_of, idx, visible):
    """Rows of the observers ``idx`` (None: all) when each sees only the robots in
    ``visible`` (bool mask, None: all) and itself.

    ``rows_of(ix)`` computes the rows of robots ``ix`` (None: all) among themselves.
    An observer outside ``visible`` (a robot in its failing step) gets a call of its own.
    """
    if visible is None:
        rows = rows_of(None)
        return rows if idx is None else rows[idx]
    vis = np.flatnonzero(visible)
    rows = rows_of(vis)
    where = {int(j): r for r, j in enumerate(vis)}
    out = np.empty((len(idx), rows.shape[1]), dtype=rows.dtype)
    for r, i in enumerate(idx):
        if int(i) in where:
            out[r] = rows[where[int(i)]]
        else:
            ext = np.sort(np.append(vis, i))
            out[r] = rows_of(ext)[np.searchsorted(ext, i)]
    return out


class SweepEnv(ParallelEnv, EzPickle):
    """Cooperative sweeping: ``n_robots`` discs sweep a polygonal work area.

    Each robot carries a sweeping disc of radius ``sweep_radius`` (the paper's
    ``r``) and a smaller collision disc of radius ``robot_radius``. Everything a
    sweeping disc passes over is swept; the episode ends when the team has swept
    ``coverage_goal`` of the *coverable* area (``area.buffer(-r).buffer(r)``, all that
    a disc of radius ``r`` inside the area can touch; for a mixed team the union of
    those of its radii, see *Mixed teams*). Physics is pymunk (robots
    collide with walls, obstacles and each other); coverage is exact polygon
    geometry (shapely), tiled so that a step costs the same all episode.

    ## Agents
    ``robot_0 ... robot_{n_robots-1}``, all acting at every step (parallel API;
    ``sweep_env.env()`` gives the AEC form) until one fails (see *Failures*): a failed
    robot leaves ``env.agents`` after its failing step and is never revived.

    ## Action space
    ``Box(-1, 1, (2,), float32)`` per robot; values outside are clipped to the box
    and a non-finite value raises ``ValueError`` naming the robot.

    | kinematics | index 0                          | index 1                            |
    |------------|----------------------------------|------------------------------------|
    | "omni"     | x velocity / ``max_speed``       | y velocity / ``max_speed``         |
    | "unicycle" | forward speed / ``max_speed``    | turn rate / ``max_turn_rate`` (CCW)|

    ``max_speed`` is the robot's own (see *Mixed teams*): the same action drives a
    robot of half the speed half as far. Omni: after clipping to the box the
    command's norm is capped at 1 (the direction is kept), so no robot drives faster
    than its ``max_speed``. Unicycle:
    forward 0 turns in place; forward < 0 drives backwards.

    ``action_noise`` (std ``sigma``, default 0) adds ``sigma * N(0, 1)`` to each
    component of the clipped command, i.e. a Gaussian of std ``sigma * max_speed``
    on the commanded velocity (for unicycle robots ``sigma * max_turn_rate`` on the
    turn rate), *before* the speed cap (the omni norm cap; the unicycle box). It is
    drawn for every robot every step; a paused or failed robot stands still anyway.

    ## Observation space
    One float32 ``Box`` vector per robot, the blocks of ``obs_blocks`` in this
    order (``env.unwrapped.observation_layout`` maps each block name to its slice):

    | block     | size           | content                                                |
    |-----------|----------------|--------------------------------------------------------|
    | position  | 2              | centre, area bounds mapped to [-1, 1]                  |
    | velocity  | 2              | achieved velocity of the last step / ``max_speed``,    |
    |           |                | clipped to [-2, 2] (``observations.VELOCITY_BOUND``)   |
    | heading   | 2              | (cos, sin) of the heading                              |
    | neighbors | 3*n_neighbors  | nearest robots: (dx, dy) / map size, valid flag        |
    | rays      | n_rays         | distance to wall/obstacle/robot / ``ray_range``, <= 1  |
    | patch     | patch_size**2  | coverage samples within +-``patch_extent``: 0 to sweep,|
    |           |                | 1 swept or never coverable, -1 outside the area        |
    | ability   | 2              | optional (name it in ``obs_blocks``): own max speed /  |
    |           |                | the team's largest, own sweep radius / the team's      |
    |           |                | largest, each in (0, 1]                                |
    | coverage_ | coverage_grid  | optional: unswept fraction of each cell of a coarse    |
    | map       | **2 + 2        | grid over the bounds in [0, 1] (exact), then the       |
    |           |                | offset to the nearest cell with work / map size        |

    The velocity block is in units of the robot's own ``max_speed``; it is bounded
    because a robot pushed by a contact can move faster than ``max_speed`` (random
    rollouts reach about 1.25); beyond twice ``max_speed`` a component is clipped to +-2.
    Rays and patch are world-aligned for omni robots and turn with the robot for
    unicycle robots (the frame of their actions); see :mod:`sweep_env.observations`.
    ``state()`` is the concatenation of all robots' observations in agent order
    (``state_space`` is the matching Box); a failed robot's row keeps its last observation.

    ``position_noise`` (std in world units, default 0): each step (and at reset)
    every robot's *observed* position is its true centre plus independent Gaussian
    noise of that std per coordinate, kept inside the area's bounds. The position
    block, the neighbours block (observed positions of the others minus one's own)
    and the patch (sampled around the observed position) read it; the rays measure
    from the true centre (a range sensor), and the physics, the coverage and
    ``infos["position"]`` are true. ``infos["observed_position"]`` reports it.

    Failed robots (see *Failures*) are not listed as neighbours (the block lists the
    working team); with ``failed_body="obstacle"`` their discs still stop the others'
    rays like any obstacle, with ``"removed"`` they are gone from the rays too. A
    robot's own last observation, in its failing step, is built the same way (it sees
    the live others, not itself).

    ## Mixed teams
    ``max_speed``, ``sweep_radius`` and ``robot_radius`` each take a number (every
    robot alike) or a sequence of ``n_robots`` numbers, one per robot (robot ``i``
    gets entry ``i``); ``robot_radius=None`` is ``0.6 *`` each robot's sweep radius.
    A value that is not a finite number > 0, a sequence of another length, or a
    robot whose ``robot_radius`` exceeds its ``sweep_radius`` raises ``ValueError``
    (``TypeError`` for something not a number) before any work. Observation and
    action spaces are the same for every robot (parameter sharing works); a robot
    learns its own abilities from the optional ``ability`` block or
    ``env.unwrapped.max_speeds``, ``sweep_radii`` and ``robot_radii`` (arrays of shape
    (n_robots,)). Each robot drives at its own speed, sweeps capsules of its own
    radius (exact geometry, as for a uniform team) and has a body of its own radius
    in the physics, the rays and the rendering. The coverable region is the union
    over the team's radii of ``coverable_region(area, r_i)``: all that some robot's
    disc can touch, so a team that sweeps everything it can reaches coverage 1 (it is
    the opening by the smallest radius, up to polygonisation). The scalar properties
    keep working and mean, for a mixed team: ``sweep_radius`` the smallest (the one
    the coverable region, ``ray_range`` and ``patch_extent`` follow), ``robot_radius``
    the largest (``body_free_space`` is where the largest body fits: every robot
    fits there) and ``max_speed`` the largest. Start positions must lie in each
    robot's own free space, and two robots' centres ``robot_radius_i +
    robot_radius_j`` apart. A uniform team given as sequences is the same environment,
    bit for bit, as the one given numbers.

    ## Rewards
    Per robot and step: ``new_area / coverable - overlap_weight * new_overlap /
    coverable - collision_weight * collided``, then mixed with the team mean by
    ``team_ratio`` (0: local only, 1: everyone gets the team mean). ``new_area`` is
    the coverable area the robot added to the team's coverage (within a step robots
    are credited in index order), ``new_overlap`` the coverable area it swept this
    step outside its own previous capsule that was already covered (by a team mate or
    by itself earlier), ``collided`` whether
    it touched a robot or a wall during the step. The local rewards of a whole
    episode sum to at most 1 without penalties. The team mean of ``team_ratio`` is
    over the robots acting in the step (a robot in its failing step included; failed
    robots no longer count).

    Finishing terms, all off by default (:mod:`sweep_env.rewards`), are added to the
    local reward before the mix: ``scarcity_cap`` (1: off) multiplies the area term by
    ``min(scarcity_cap, 1 / (1 - coverage))`` (the team's coverage before the step: the
    last ground pays more), ``milestone_bonus`` (0) is paid to every acting robot in the
    step the team's coverage first reaches 0.9, 0.95 and 0.99 (each once), and
    ``time_penalty`` (0) is taken from every acting robot every step. With them the sum
    of an episode's rewards is no longer bounded by 1.

    ## Failures and pauses
    ``failures={agent: time_s}`` (constructor, or the reset option of the same name
    for one episode): the robot stops for good at ``time_s``. Times are mapped to
    steps (step ``n`` runs from ``(n-1)*dt`` to ``n*dt``; times are compared with the
    step ends allowing 1e-9 of a step for round-off): the robot drives in the steps
    that end by ``time_s``, stands still from then on, and the failure *takes effect*
    in the first step whose end is >= ``time_s`` (so ``time_s = 0`` means it never
    moves; a ``time_s`` between step ends stops it at the step end before and
    reports it at the step end after). In that step its ``terminations`` entry is
    True and ``infos[agent]["failed"]`` is True; it then leaves ``env.agents``
    (PettingZoo's convention; actions still given for it are ignored). Its body stays
    where it stopped: ``failed_body="obstacle"`` (default) leaves a static disc of
    ``robot_radius`` that blocks the others in the physics (touching it counts as a
    wall contact) and stops their rays; ``"removed"`` takes it out of the world.
    Rewards and observations of the others go on normally.

    ``pauses={agent: (time_s, duration_s)}`` or ``{agent: [(time_s, duration_s), ...]}``
    (constructor, or the reset option): the robot stands still (its command is zero;
    it stays an agent and is not terminated) in every step that overlaps
    ``(time_s, time_s + duration_s)``, ``round(duration_s / dt)`` steps when both are
    multiples of ``dt``, then goes on. ``infos[agent]["paused"]`` tells it.

    ## Episode end
    All robots terminate when coverage >= ``coverage_goal``; all are truncated after
    ``max_cycles`` steps, or in the step where the last working robots fail (then
    they are truncated, not terminated, unless the goal was reached in that step; their
    ``failed`` info is True). In a step that ends the episode, the end decides every
    agent's terminations/truncations entry, a failing one's too. The last step's
    infos carry ``"metrics"``.

    ## Infos
    Every step (and after reset) ``infos[agent]`` has the same keys and types:
    ``position`` (x, y) after the step (true), ``observed_position`` (x, y) (what the
    robot observes; equal to ``position`` without ``position_noise``), ``heading``
    (radians), ``new_area`` (float), ``collided`` (bool), ``failed`` (bool: True in
    the step its failure takes effect) and ``paused`` (bool: a pause held it in this
    step). The episode metrics come in the form ``info_metrics`` asks for:

    - ``True`` (default): only the episode's last step adds ``"metrics"``, the dict of
      :meth:`metrics` (nested: ``path_lengths`` is a list, ``failures`` and ``repairs`` dicts).
    - ``"flat"`` (tensor-friendly; what :func:`sweep_env.torchrl_env` and the BenchMARL
      task use): every step and the reset carry the same keys more, each a float or a
      fixed-shape float32 array: ``metric_<name>`` for the scalars of
      :data:`FLAT_METRICS` (``completion_time`` and the ``robot_sets`` metrics NaN where
      :meth:`metrics` has None), ``metric_failures`` (how many robots failed),
      ``metric_repairs`` (the repairs' total) and ``metric_path_lengths`` (shape
      ``(n_robots,)``). All are NaN until the episode's last step, which fills them.
    - ``False``: no metrics in the infos (read :meth:`metrics`).

    With ``"flat"`` or ``False`` every info value is a number, a bool or a fixed-shape
    array from ``reset()`` on, as TorchRL's ``PettingZooWrapper``, BenchMARL and
    SuperSuit's vector envs need (a dict that appears only at the episode's end makes
    them fail at the first episode end).

    ## Map coordinates
    Every position the environment takes or reports (``start_positions``, infos,
    ``positions``, ``area``, ``coverable``, ``body_free_space``, ``bounds``) is in the
    map's coordinates. A map far from the origin (UTM-like, e.g. x ~ 5e5, y ~ 4e6)
    runs in a local frame (``frame``, :mod:`areas.frame`: its origin is the map's
    lower-left corner), so that it simulates as precisely as at the origin; the
    physics, the ``coverage_tracker`` and the renderer work in that frame, and the
    observations (positions relative to the bounds, offsets, ranges) are the same in both.

    ## Metrics
    ``env.unwrapped.metrics()`` returns :meth:`EpisodeMetrics.to_dict`: coverage,
    covered_area, coverable_area, overlap_area, overlap_ratio, resweep_area,
    collisions, wall_contacts, contact_time, blocked_distance, path_lengths, time,
    completion_time, failures, repairs, and the team's abilities speeds, sweep_radii and
    robot_radii (see :class:`sweep_env.metrics.EpisodeMetrics`).
    ``failures`` is ``{agent: scheduled failure time}`` of the robots that failed so
    far; a failed robot's path length stops at its failure; ``completion_time`` stays
    ``None`` when the goal was not reached (all robots failed, or the step limit).
    ``repairs`` counts the fallbacks that changed a result this episode
    (``{name: count}``, only non-zero counters, ``{}`` when none happened): those
    of the coverage tracker (``TiledCoverage.repairs``); the environment itself
    has no result-changing fallback.

    ## Arguments
    - ``area``: a built-in map name (``areas.map_names()``), a shapely
      Polygon (holes are obstacles), WKT text or a WKT/GeoJSON path, or ``"random"``
      for a procedural area drawn at every reset from the reset seed (default
      ``"kurabayashi1996"``).
    - ``n_robots`` (5), ``sweep_radius`` (15), ``robot_radius`` (``0.6*sweep_radius``:
      a robot on a path planned for the sweep radius clears the walls).
    - ``max_speed`` (``SPEED_PER_RADIUS * sweep_radius`` = 4/3 r per second: 20 units/s at the
      default r = 15, 0.4 m/s for r = 0.3 m; a step of ``dt`` moves 2/15 r whatever the map's unit;
      a mixed team's default is that of its largest sweep radius, for every robot),
      ``max_turn_rate`` (pi rad/s, unicycle), ``dt`` (0.1 s); ``max_speed``, ``sweep_radius``
      and ``robot_radius`` also one per robot (*Mixed teams*),
      ``max_cycles`` (3000), ``coverage_goal`` (0.99), ``kinematics`` ("omni").
    - ``max_substeps`` (1000, ``sweep_env.physics.MAX_SUBSTEPS``): the physics moves a
      robot at most ``min(2.5, 0.5*robot_radius)`` per substep; a ``dt`` and
      ``max_speed`` that need more substeps per step than this raise ``ValueError``
      (pass a larger ``max_substeps`` to lift the limit).
    - ``overlap_weight`` (0: covered ground already earns nothing; a positive weight
      also penalises sweeping it again), ``collision_weight`` (0.001), ``team_ratio`` (0);
      the finishing terms ``scarcity_cap`` (1, >= 1), ``milestone_bonus`` (0) and
      ``time_penalty`` (0), see *Rewards*.
    - ``obs_blocks`` (all of ``position, velocity, heading, neighbors, rays, patch``;
      add ``"ability"`` for the optional block), ``n_neighbors`` (2), ``n_rays`` (16),
      ``ray_range`` (``4*sweep_radius``),
      ``patch_size`` (9), ``patch_extent`` (``3*sweep_radius``), ``coverage_grid`` (8: cells
      per side of the optional ``coverage_map`` block, :mod:`sweep_env.coverage_map`).
    - ``render_mode`` (None, "human" or "rgb_array"; "human" draws the window in every
      ``reset()`` and ``step()``, paced to ``metadata["render_fps"]`` = ``1/dt``, real
      time), ``quad_segs`` (8: segments per
      quarter circle in every buffer), ``robot_sets`` (True: keep each robot's own swept
      set for the overlap_area, overlap_ratio and resweep_area metrics; False skips
      that polygon work, for faster training, and those three metrics are ``None``).
    - ``failures`` (None: none) and ``pauses`` (None: none), see *Failures and
      pauses*; ``failed_body`` ("obstacle" or "removed"). A dict naming an unknown
      agent, a time that is negative, not finite or not a number, a duration <= 0 or
      something else than a dict raises ``ValueError``/``TypeError`` at once.
    - ``action_noise`` (0) and ``position_noise`` (0), >= 0. They draw from two
      random streams of their own, spawned from the reset seed's ``SeedSequence``:
      episodes replay with the seed, and switching a noise on or off changes no other
      draw (starts, headings, random areas, the other noise). With both 0 no number is
      drawn and the environment is bit-identical to one without them.
    - ``info_metrics`` (True, ``"flat"`` or False), see *Infos*.

    ``reset(seed=None, options=None)``; options: ``"start_positions"``
    ``{agent: (x, y)}`` (each inside the robot's free space, no two overlapping,
    else ``ValueError``), ``"start_headings"`` ``{agent: radians}``, ``"area"`` (a
    new area spec for this and later episodes), ``"failures"`` and ``"pauses"`` (for
    this episode only, in place of the constructor's; None: none). Default starts are
    drawn from the seed: inside the free space, not overlapping (else
    :class:`sweep_env.PlacementError`, a ``ValueError``).

    ## Version History
    - v0: initial version; later gained ``failures``, ``pauses``, ``failed_body``,
      ``action_noise`` and ``position_noise`` and the infos ``observed_position``,
      ``failed`` and ``paused``; mixed teams (per-robot ``max_speed``, ``sweep_radius``
      and ``robot_radius``), the optional ``ability`` block and the metrics ``speeds``,
      ``sweep_radii`` and ``robot_radii``; ``info_metrics``. All are off by default, and an episode
      without them is bit-identical to one before they existed (hence no new version).

    Examples
    --------
    >>> env = SweepEnv(n_robots=2, max_cycles=5)
    >>> obs, infos = env.reset(seed=0)
    >>> sorted(obs)
    ['robot_0', 'robot_1']
    >>> actions = {a: env.action_space(a).sample() for a in env.agents}
    >>> obs, rewards, terms, truncs, infos = env.step(actions)
    >>> 0.0 < env.metrics()["coverage"] < 1.0
    True

    A robot that fails at t = 0 never moves and leaves the agents after the first step:

    >>> env = SweepEnv(n_robots=2, failures={"robot_1": 0.0})
    >>> _ = env.reset(seed=0)
    >>> _, _, terms, truncs, infos = env.step({a: env.action_space(a).sample() for a in env.agents})
    >>> terms["robot_1"], infos["robot_1"]["failed"], env.agents, env.metrics()["failures"]
    (True, True, ['robot_0'], {'robot_1': 0.0})

    A mixed team: a slow, narrow robot beside a fast, wide one:

    >>> env = SweepEnv(n_robots=2, max_speed=[20.0, 10.0], sweep_radius=[15.0, 10.0],
    ...                obs_blocks=("position", "ability"))
    >>> obs, _ = env.reset(seed=0)
    >>> obs["robot_1"][env.observation_layout["ability"]].tolist(), env.sweep_radii.tolist()
    ([0.5, 0.6666666865348816], [15.0, 10.0])
    """

    #: Class defaults; each instance's ``metadata`` is a copy whose ``render_fps``
    #: is ``1/dt`` (10 for the default ``dt``), so frames play in real time.
    metadata = {
        "name": "sweep_v0",
        "render_modes": ["human", "rgb_array"],
        "render_fps": 10,
        "is_parallelizable": True,
    }

    def __init__(
        self,
        area=DEFAULT_MAP,
        n_robots: int = 5,
        sweep_radius=15.0,
        robot_radius=None,
        max_speed=None,
        dt: float = 0.1,
        max_cycles: int = 3000,
        coverage_goal: float = 0.99,
        kinematics: str = "omni",
        max_turn_rate: float = math.pi,
        overlap_weight: float = 0.0,
        collision_weight: float = 0.001,
        team_ratio: float = 0.0,
        scarcity_cap: float = 1.0,
        milestone_bonus: float = 0.0,
        time_penalty: float = 0.0,
        obs_blocks=OBS_BLOCKS,
        n_neighbors: int = 2,
        n_rays: int = 16,
        ray_range: float | None = None,
        patch_size: int = 9,
        patch_extent: float | None = None,
        coverage_grid: int = 8,
        render_mode: str | None = None,
        quad_segs: int = 8,
        robot_sets: bool = True,
        max_substeps: int = MAX_SUBSTEPS,
        failures: dict | None = None,
        pauses: dict | None = None,
        failed_body: str = "obstacle",
        action_noise: float = 0.0,
        position_noise: float = 0.0,
        info_metrics: bool | str = True,
    ):
        EzPickle.__init__(
            self, area=area, n_robots=n_robots, sweep_radius=sweep_radius,
            robot_radius=robot_radius, max_speed=max_speed, dt=dt, max_cycles=max_cycles,
            coverage_goal=coverage_goal, kinematics=kinematics, max_turn_rate=max_turn_rate,
            overlap_weight=overlap_weight, collision_weight=collision_weight,
            team_ratio=team_ratio, scarcity_cap=scarcity_cap, milestone_bonus=milestone_bonus,
            time_penalty=time_penalty, obs_blocks=obs_blocks, n_neighbors=n_neighbors,
            n_rays=n_rays, ray_range=ray_range, patch_size=patch_size,
            patch_extent=patch_extent, coverage_grid=coverage_grid, render_mode=render_mode, quad_segs=quad_segs,
            robot_sets=robot_sets, max_substeps=max_substeps, failures=failures, pauses=pauses,
            failed_body=failed_body, action_noise=action_noise, position_noise=position_noise,
            info_metrics=info_metrics,
        )
        # ---- check every argument before any work
        self.n_robots = k = check_int(n_robots, "n_robots", minimum=1)
        # Each robot's abilities (a number: the same for all); the scalars are the team's
        # smallest sweep radius, largest body and largest speed (see *Mixed teams*).
        self._radii = per_robot(sweep_radius, k, "sweep_radius")
        self._robot_radii = (0.6 * self._radii if robot_radius is None
                             else per_robot(robot_radius, k, "robot_radius"))
        over = np.flatnonzero(self._robot_radii > self._radii)
        if over.size:
            i = int(over[0])
            which = "" if np.ndim(robot_radius) == 0 and np.ndim(sweep_radius) == 0 else f" of robot_{i}"
            raise ValueError(
                f"robot_radius ({self._robot_radii[i]:g}){which} must not exceed sweep_radius "
                f"({self._radii[i]:g}): the sweeping disc covers the robot; leave robot_radius=None "
                "for 0.6*sweep_radius"
            )
        # relative to r, so that a map in metres moves as one in pixels does (map units/s); a
        # mixed team's default is its largest radius's, for every robot
        self._speeds = (np.full(k, float(self._radii.max()) * SPEED_PER_RADIUS_NUM / SPEED_PER_RADIUS_DEN)
                        if max_speed is None else per_robot(max_speed, k, "max_speed"))
        self._r = float(self._radii.min())
        self._rr = float(self._robot_radii.max())
        self._max_speed = float(self._speeds.max())
        self._ability = ability_block(self._speeds, self._radii).astype(float)
        self._dt = check_number(dt, "dt")
        # per episode constants of the step: each robot's longest step, and speeds as a column
        self._step_len = self._speeds * self._dt
        self._speed_col = self._speeds[:, None]
        # Refuse a step the physics would take minutes over (dt=1e6) before any work.
        self._max_substeps = check_int(max_substeps, "max_substeps", minimum=1)
        team_substeps(self._speeds, self._dt, self._robot_radii, max_substeps=self._max_substeps)
        self.max_cycles = check_int(max_cycles, "max_cycles", minimum=1)
        self.coverage_goal = check_fraction(coverage_goal, "coverage_goal")
        if kinematics not in KINEMATICS:
            raise ValueError(f"kinematics must be one of {KINEMATICS}, got {kinematics!r}")
        self._kinematics = kinematics
        self._max_turn_rate = check_number(max_turn_rate, "max_turn_rate")
        self.overlap_weight = check_number(overlap_weight, "overlap_weight", minimum=0.0)
        self.collision_weight = check_number(collision_weight, "collision_weight", minimum=0.0)
        self.team_ratio = check_fraction(team_ratio, "team_ratio", allow_zero=True)
        self.scarcity_cap = check_number(scarcity_cap, "scarcity_cap", minimum=1.0)
        self.milestone_bonus = check_number(milestone_bonus, "milestone_bonus", minimum=0.0)
        self.time_penalty = check_number(time_penalty, "time_penalty", minimum=0.0)
        self._finishing = self.scarcity_cap > 1.0 or self.milestone_bonus > 0.0 or self.time_penalty > 0.0
        self._quad_segs = check_int(quad_segs, "quad_segs", minimum=1)
        self.robot_sets = check_bool(robot_sets, "robot_sets")
        agents = [f"robot_{i}" for i in range(self.n_robots)]
        self._failures = _check_failures(failures, "failures", agents)
        self._pauses = _check_pauses(pauses, "pauses", agents)
        if not isinstance(failed_body, str) or failed_body not in FAILED_BODIES:
            raise ValueError(f"failed_body must be one of {FAILED_BODIES}, got {failed_body!r}")
        self._failed_body = failed_body
        self._action_noise = check_number(action_noise, "action_noise", minimum=0.0)
        self._position_noise = check_number(position_noise, "position_noise", minimum=0.0)
        if not any(info_metrics is form for form in (True, False)) and info_metrics != "flat":
            raise ValueError(f"info_metrics must be one of {INFO_METRICS}, got {info_metrics!r}")
        self._info_metrics = info_metrics
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be None or one of {self.metadata['render_modes']}, "
                f"got {render_mode!r}"
            )
        self.render_mode = render_mode
        self.metadata = {**type(self).metadata, "render_fps": 1.0 / self._dt}
        self._obs_spec = ObservationSpec(
            blocks=tuple(obs_blocks) if not isinstance(obs_blocks, str) else obs_blocks,
            n_neighbors=n_neighbors,
            n_rays=n_rays,
            ray_range=4.0 * self._r if ray_range is None else ray_range,
            patch_size=patch_size,
            patch_extent=3.0 * self._r if patch_extent is None else patch_extent,
            coverage_grid=coverage_grid,
        )
        self._coverage_maps: dict = {}  # {grid: CoverageMap}, made on first use, for the current coverage tracker
        self._random_area = isinstance(area, str) and area == "random"
        fixed = None if self._random_area else load_area(area)

        # ---- agents and spaces (cached objects: the same one every call)
        self.possible_agents = agents
        self.agents = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self._obs_space = self._obs_spec.space()
        self._act_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.observation_spaces = {a: self._obs_space for a in self.possible_agents}
        self.action_spaces = {a: self._act_space for a in self.possible_agents}
        self.state_space = spaces.Box(
            np.tile(self._obs_space.low, self.n_robots),
            np.tile(self._obs_space.high, self.n_robots),
            dtype=np.float32,
        )
        self.observation_layout = self._obs_spec.layout()
        self._patch = patch_offsets(self._obs_spec.patch_size, self._obs_spec.patch_extent)
        self._ray_angles = 2.0 * math.pi * np.arange(self._obs_spec.n_rays) / max(
            1, self._obs_spec.n_rays
        )
        self._np_random, self._np_random_seed = None, None
        self._renderer = None
        self._world_area = None  # the area in the local frame the simulation runs in
        self._map_area = None  # the area as given, in map coordinates
        self._frame = LocalFrame()
        if fixed is not None:
            self._build_world(fixed)

    # ------------------------------------------------------------- spaces
    def observation_space(self, agent):
        """The (cached) observation Box of ``agent``."""
        return self.observation_spaces[agent]

    def action_space(self, agent):
        """The (cached) action Box of ``agent``."""
        return self.action_spaces[agent]

    # ------------------------------------------------- read-only properties
    @property
    def area(self) -> Polygon:
        """The current work area (holes are obstacles), in map coordinates."""
        return self._map_area

    @property
    def frame(self) -> LocalFrame:
        """The local frame the physics, the coverage tracker and the renderer work in
        (:mod:`areas.frame`: shifted for a map far from the origin, else the identity);
        every position the environment reports is in map coordinates."""
        return self._frame

    @property
    def coverable(self):
        """The coverable region ``area.buffer(-r).buffer(r)`` of the current area (a mixed
        team's: the union of those of its radii), in map coordinates."""
        if self._map_coverable is None:
            self._map_coverable = self._frame.to_map(self._coverable)
        return self._map_coverable

    @property
    def body_free_space(self):
        """Where a robot's centre may be placed: the free space of its body,
        ``areas.free_space(area, robot_radius + wall thickness)`` (map coordinates; a mixed
        team's largest body: every robot fits there; each robot's own is :meth:`robot_free_space`)."""
        if self._map_free is None:
            self._map_free = self._frame.to_map(self._free)
            shapely.prepare(self._map_free)
        return self._map_free

    def robot_free_space(self, agent):
        """Where ``agent``'s (a name or an index) centre may be placed: the free space of its own
        body (map coordinates)."""
        i = self._index[agent] if isinstance(agent, str) else check_int(agent, "agent", minimum=0,
                                                                        maximum=self.n_robots - 1)
        rr = float(self._robot_radii[i])
        if rr == self._rr:
            return self.body_free_space
        return self._frame.to_map(self._frees[rr])

    @property
    def sweep_radius(self) -> float:
        """Radius of each robot's sweeping disc (a mixed team's smallest, see :attr:`sweep_radii`)."""
        return self._r

    @property
    def robot_radius(self) -> float:
        """Radius of each robot's collision disc (a mixed team's largest, see :attr:`robot_radii`)."""
        return self._rr

    @property
    def max_speed(self) -> float:
        """Largest speed (units/s) (a mixed team's largest, see :attr:`max_speeds`)."""
        return self._max_speed

    @property
    def sweep_radii(self) -> np.ndarray:
        """Each robot's sweep radius, shape (n_robots,) (a copy)."""
        return self._radii.copy()

    @property
    def robot_radii(self) -> np.ndarray:
        """Each robot's body radius, shape (n_robots,) (a copy)."""
        return self._robot_radii.copy()

    @property
    def max_speeds(self) -> np.ndarray:
        """Each robot's largest speed (units/s), shape (n_robots,) (a copy)."""
        return self._speeds.copy()

    @property
    def mixed_team(self) -> bool:
        """True when the robots differ in speed, sweep radius or body radius."""
        return bool(np.ptp(self._radii) or np.ptp(self._robot_radii) or np.ptp(self._speeds))

    @property
    def max_turn_rate(self) -> float:
        """Largest turn rate (rad/s) of unicycle robots."""
        return self._max_turn_rate

    @property
    def dt(self) -> float:
        """Step duration (s)."""
        return self._dt

    @property
    def failed_body(self) -> str:
        """What a failed robot leaves: ``"obstacle"`` (its body, static) or ``"removed"`` (nothing)."""
        return self._failed_body

    @property
    def kinematics(self) -> str:
        """``"omni"`` or ``"unicycle"``."""
        return self._kinematics

    @property
    def positions(self) -> np.ndarray:
        """Robot centres, shape (n_robots, 2) (a copy, in map coordinates)."""
        return self._pos.copy() if self._frame.is_identity else self._frame.points_to_map(self._pos)

    @property
    def headings(self) -> np.ndarray:
        """Robot headings in radians, shape (n_robots,) (a copy)."""
        return self._heading.copy()

    @property
    def bounds(self) -> tuple:
        """``(xmin, ymin, xmax, ymax)`` of the current area (map coordinates)."""
        return self._map_area.bounds

    @property
    def observation_spec(self) -> ObservationSpec:
        """The observation blocks and their parameters (ray count and range, patch size and extent)."""
        return self._obs_spec

    @property
    def coverage(self) -> float:
        """Covered fraction of the coverable area so far."""
        return min(1.0, self._cov.coverage)  # float round-off only

    @property
    def coverage_tracker(self) -> TiledCoverage:
        """The exact swept geometry (point queries, swept geometry for plots)."""
        return self._cov

    @property
    def np_random(self) -> np.random.Generator:
        """The environment's random generator (seeded by ``reset(seed=...)``)."""
        if self._np_random is None:
            self._np_random, self._np_random_seed = seeding.np_random()
        return self._np_random

    # ------------------------------------------------------------- world
    def _build_world(self, map_area: Polygon) -> None:
        r, q = self._r, self._quad_segs
        # A map far from the origin runs in its local frame (areas.frame): the tolerances of the
        # physics and the coverage, relative to r, stay above the spacing of the floats there.
        frame = LocalFrame.of(map_area)
        area = frame.to_local(map_area)
        coverable = team_coverable_region(area, self._radii)
        if not coverable.area > 0:
            raise ValueError(
                f"no part of the area is coverable with sweep_radius={r}: every passage is "
                "narrower than 2*sweep_radius; use a smaller sweep_radius"
            )
        physics = PhysicsWorld(area, robot_radius=self._robot_radii, max_speed=self._speeds, dt=self._dt,
                               max_substeps=self._max_substeps)
        # each body's free space (one per distinct radius); body_free_space is the largest body's
        frees = {rr: free_space(area, rr + physics.wall_thickness) for rr in sorted(set(self._robot_radii.tolist()))}
        free = frees[self._rr]
        if free.is_empty:
            raise ValueError(
                f"robots of radius {self._rr} do not fit anywhere in the area; "
                "use a smaller robot_radius"
            )
        self._world_area = area
        self._map_area = map_area
        self._frame = frame
        self._map_coverable = self._map_free = None  # made on first use
        self._coverable = coverable
        self._physics = physics
        self._free = free
        self._frees = frees
        for f in frees.values():
            shapely.prepare(f)
        # The robots' centres keep their body radius plus the walls' thickness from every
        # wall (less a little give under pushes): the reach pre-test clears capsules by it
        # (the smallest body's; its safe region is built for the largest sweep radius).
        clearance = min(0.98 * (float(self._robot_radii.min()) + physics.wall_thickness), float(self._radii.max()))
        self._cov = TiledCoverage(area, self.n_robots, self._radii if self.mixed_team else r, quad_segs=q,
                                  coverable=coverable, robot_sets=self.robot_sets, clearance=clearance)
        segs = boundary_segments(area)
        self._seg_a, self._seg_b = segs[:, 0].copy(), segs[:, 1].copy()
        self._rays = RayCaster(
            self._seg_a, self._seg_b, self._robot_radii, self._obs_spec.ray_range, angles=self._ray_angles
        )
        x0, y0, x1, y1 = area.bounds
        self._lo = np.array([x0, y0])
        self._span = np.array([x1 - x0, y1 - y0])
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def _resolve_area_option(self, spec) -> None:
        if isinstance(spec, str) and spec == "random":
            self._random_area = True
        else:
            self._random_area = False
            self._build_world(load_area(spec))

    # ------------------------------------------------------------- reset
    def reset(self, seed=None, options=None):
        """Start an episode; returns ``(observations, infos)``.

        Parameters
        ----------
        seed : int, optional
            Seeds the environment's generator (start positions, headings, random areas).
        options : dict, optional
            ``"start_positions"``: ``{agent: (x, y)}``; ``"start_headings"``:
            ``{agent: radians}``; ``"area"``: a new area spec (kept for later episodes);
            ``"failures"``: ``{agent: time_s}`` and ``"pauses"``: ``{agent: (time_s,
            duration_s) or a list of them}`` for this episode (in place of the
            constructor's). Other keys are ignored (Gymnasium's convention).

        Raises
        ------
        ValueError
            For unknown agents, infeasible start positions, bad failure or pause times;
            :class:`sweep_env.PlacementError` (a ``ValueError``) when the default starts
            cannot be drawn (the robots do not fit without overlap).
        TypeError
            For options, failures or pauses of the wrong type.
        """
        if seed is not None:
            self._np_random, self._np_random_seed = seeding.np_random(seed)
        rng = self.np_random
        options = {} if options is None else options
        if not isinstance(options, dict):
            raise TypeError(f"options must be a dict, got {type(options).__name__}")
        # A reset that fails (bad options) ends the running episode: the world may
        # already be rebuilt, so nothing of the old episode can be stepped on.
        self.agents = []
        failures = self._failures if "failures" not in options else _check_failures(
            options["failures"], 'options["failures"]', self.possible_agents)
        pauses = self._pauses if "pauses" not in options else _check_pauses(
            options["pauses"], 'options["pauses"]', self.possible_agents)
        if "area" in options:
            self._resolve_area_option(options["area"])
        if self._random_area:
            from areas.procgen import random_area

            # the widest sweeping disc of the team passes every doorway
            self._build_world(random_area(rng, sweep_radius=float(self._radii.max())))

        k = self.n_robots
        starts = self._start_positions(options.get("start_positions"), rng)
        headings = rng.uniform(-math.pi, math.pi, size=k)
        if options.get("start_headings") is not None:
            for agent, h in self._per_agent(options["start_headings"], "start_headings").items():
                headings[self._index[agent]] = check_number(
                    h, f"start_headings[{agent!r}]", positive=False
                )
        self._physics.place(starts, headings)
        self._cov.reset()
        self._schedule(failures, pauses)
        # The noises draw from streams of their own, spawned from the seed's sequence: they
        # replay with the seed, and switching one on or off changes no other draw.
        act_seq, pos_seq = rng.bit_generator.seed_seq.spawn(2)
        self._act_rng = np.random.default_rng(act_seq)
        self._pos_rng = np.random.default_rng(pos_seq)
        self.agents = list(self.possible_agents)
        self._live_idx = list(range(k))
        self._pos = starts.copy()
        self._heading = headings.copy()
        self._motion_dir = headings.copy()
        self._vel = np.zeros((k, 2))
        self._path_len = np.zeros(k)
        self._blocked = 0.0
        self._steps = 0
        self._completion_time = None
        self._metrics_cache = None
        if self.render_mode is not None:
            self._ensure_renderer().reset()
        self._obs_pos = self._observed(self._pos)
        self._obs = self._observe()
        if self.render_mode == "human":
            self.render()
        obs = {a: self._obs[i] for i, a in enumerate(self.agents)}
        starts, seen = self._in_map(starts), self._in_map(self._obs_pos)
        infos = {
            a: {
                "position": (float(starts[i, 0]), float(starts[i, 1])),
                "observed_position": (float(seen[i, 0]), float(seen[i, 1])),
                "heading": float(headings[i]),
                "new_area": 0.0,
                "collided": False,
                "failed": False,
                "paused": False,
            }
            for i, a in enumerate(self.agents)
        }
        if self._info_metrics == "flat":
            for info in infos.values():
                info.update(_flat_metrics(None, k))
        return obs, infos

    def _schedule(self, failures: dict, pauses: dict) -> None:
        """Failures and pauses of the episode as step numbers (see the class docstring)."""
        k, dt = self.n_robots, self._dt
        self._fail_time = dict(failures)
        self._fail_step = np.full(k, _NEVER, dtype=np.int64)
        self._move_steps = np.full(k, _NEVER, dtype=np.int64)
        for agent, t in failures.items():
            i = self._index[agent]
            self._fail_step[i] = _failing_step(t, dt)
            self._move_steps[i] = _moving_steps(t, dt)
        # a pause (t, d) holds every step that overlaps (t, t + d): steps p0..p1
        self._pause_steps = [
            (self._index[agent], _moving_steps(t, dt) + 1, math.ceil((t + d) / dt - _STEP_TOL))
            for agent, spans in pauses.items() for t, d in spans
        ]
        self._faulty = bool(failures or self._pause_steps)
        self._alive = np.ones(k, dtype=bool)
        self._failed = {}

    def _observed(self, true: np.ndarray) -> np.ndarray:
        """Where the robots believe they are: the true centres plus Gaussian noise of std
        ``position_noise``, kept inside the area's bounds (the very array when noise is off)."""
        if not self._position_noise:
            return true
        noisy = true + self._position_noise * self._pos_rng.standard_normal(true.shape)
        return np.minimum(np.maximum(noisy, self._lo), self._lo + self._span, out=noisy)

    def _in_map(self, points: np.ndarray) -> np.ndarray:
        """Points of the local frame in map coordinates (the very array in the identity frame)."""
        return points if self._frame.is_identity else self._frame.points_to_map(points)

    def _per_agent(self, mapping, name: str) -> dict:
        if not isinstance(mapping, dict):
            raise TypeError(f"{name} must be a dict {{agent: value}}, got {type(mapping).__name__}")
        bad = [a for a in mapping if a not in self._index]
        if bad:
            raise ValueError(f"{name} names unknown agent(s) {bad}: agents are {self.possible_agents}")
        return mapping

    def _start_positions(self, given, rng) -> np.ndarray:
        k = self.n_robots
        rr = self._robot_radii
        pos = np.full((k, 2), np.nan)
        if given is not None:
            for agent, xy in self._per_agent(given, "start_positions").items():
                p = np.asarray(xy, dtype=float)
                if p.shape != (2,) or not np.isfinite(p).all():
                    raise ValueError(
                        f"start_positions[{agent!r}] must be a finite (x, y), got {xy!r}"
                    )
                here = p if self._frame.is_identity else self._frame.points_to_local(p)
                i = self._index[agent]
                if not shapely.contains_xy(self._frees[float(rr[i])], here[0], here[1]):
                    raise ValueError(
                        f"start_positions[{agent!r}] = ({p[0]:.10g}, {p[1]:.10g}) is outside the robot's free "
                        f"space (inside the area, at least robot_radius={rr[i]:g} plus the "
                        "wall thickness from every wall and obstacle)"
                    )
                pos[i] = here
            placed = np.flatnonzero(~np.isnan(pos[:, 0]))
            for a_i in placed:
                for b_i in placed[placed > a_i]:
                    gap = rr[a_i] + rr[b_i]
                    if np.hypot(*(pos[a_i] - pos[b_i])) < gap:
                        raise ValueError(
                            f"start_positions of {self.possible_agents[a_i]} and "
                            f"{self.possible_agents[b_i]} overlap: centres must be at least "
                            f"the sum of their robot radii = {gap:g} apart"
                        )
        todo = np.flatnonzero(np.isnan(pos[:, 0]))
        for i in todo:
            free = self._frees[float(rr[i])]
            x0, y0, x1, y1 = free.bounds
            for _ in range(10000):
                p = rng.uniform([x0, y0], [x1, y1])
                if not shapely.contains_xy(free, p[0], p[1]):
                    continue
                placed = ~np.isnan(pos[:, 0])
                others = pos[placed]
                if len(others) and np.any(np.hypot(*(others - p).T) < rr[placed] + rr[i]):
                    continue
                pos[i] = p
                break
            else:
                raise PlacementError(
                    f"could not place {k} robots of radius {self._rr} without overlap in the "
                    "area's free space: use fewer robots, a smaller robot_radius, or give "
                    "start_positions"
                )
        return pos

    # -------------------------------------------------------------- step
    def _commands(self, actions) -> np.ndarray:
        if not isinstance(actions, dict):
            raise TypeError(f"actions must be a dict {{agent: action}}, got {type(actions).__name__}")
        agents = self.agents  # actions of failed agents (if given) are ignored
        missing = [a for a in agents if a not in actions]
        if missing:
            raise ValueError(f"actions are missing for {missing}: give one action per live agent")
        try:
            cmd = np.array([actions[a] for a in agents], dtype=float)
        except (ValueError, TypeError):
            cmd = None  # ragged or non-numeric: the loop below names the agent
        if cmd is None or cmd.shape != (len(agents), 2) or not np.isfinite(cmd).all():
            for agent in agents:
                a = np.asarray(actions[agent], dtype=float).reshape(-1)
                if a.shape != (2,):
                    raise ValueError(f"action of {agent} must have shape (2,), got {a.shape}")
                if not np.isfinite(a).all():
                    raise ValueError(f"action of {agent} is not finite: {a.tolist()}")
            cmd = np.array([np.asarray(actions[a], dtype=float).reshape(2) for a in agents])
        if len(agents) < self.n_robots:  # failed robots are commanded to stand still
            full = np.zeros((self.n_robots, 2))
            full[self._live_idx] = cmd
            cmd = full
        return np.minimum(np.maximum(cmd, -1.0), 1.0)

    def _holds(self, n: int):
        """``(held, paused, failing)`` bool arrays of step ``n``: who stands still (failed,
        failing before its end or paused), who is paused, whose failure takes effect."""
        k = self.n_robots
        paused = np.zeros(k, dtype=bool)
        for i, p0, p1 in self._pause_steps:
            if p0 <= n <= p1:
                paused[i] = True
        frozen = n > self._move_steps
        failing = self._alive & (self._fail_step <= n)
        paused &= self._alive & ~frozen  # a robot standing still for its failure is not paused
        return frozen | paused, paused, failing

    def step(self, actions):
        """Advance the live robots by ``dt``; returns PettingZoo's five dicts (keyed by the
        step's agents: a robot failing in it included, for the last time)."""
        if not self.agents:
            raise RuntimeError("the episode is over: call reset() before step()")
        cmd = self._commands(actions)
        k = self.n_robots
        if self._action_noise:  # drawn for every robot every step: the stream stays aligned
            cmd += self._action_noise * self._act_rng.standard_normal((k, 2))
            if self._kinematics == "unicycle":
                np.minimum(np.maximum(cmd, -1.0, out=cmd), 1.0, out=cmd)
        paused = failing = None
        if self._faulty:
            held, paused, failing = self._holds(self._steps + 1)
            cmd[held] = 0.0
        start = self._pos
        phys = self._physics
        speeds = self._speeds  # each robot's own
        step_len = self._step_len
        if self._kinematics == "omni":
            norm = np.hypot(cmd[:, 0], cmd[:, 1])
            cmd = cmd / np.maximum(norm, 1.0)[:, None]
            commanded = np.minimum(norm, 1.0) * step_len
            collided = phys.step_omni(cmd * self._speed_col)
        else:
            commanded = np.abs(cmd[:, 0]) * step_len
            collided = phys.step_unicycle(
                cmd[:, 0] * speeds, cmd[:, 1] * self._max_turn_rate
            )
        end = phys.positions
        delta = end - start
        moved = np.hypot(delta[:, 0], delta[:, 1])
        going = moved > 1e-9 * self._r
        self._motion_dir = np.where(going, np.arctan2(delta[:, 1], delta[:, 0]), self._motion_dir)
        if self._kinematics == "omni":
            self._heading = np.where(going, self._motion_dir, self._heading)
        else:
            self._heading = phys.headings.copy()
        covered_before = self._cov.coverage if self._finishing else 0.0
        new_area, new_overlap = self._cov.add(
            start, end, self._motion_dir, with_overlap=self.overlap_weight > 0
        )
        self._path_len += moved
        self._blocked += float(np.maximum(commanded - moved, 0.0).sum())
        self._vel = delta / self._dt
        self._pos = end
        self._steps += 1
        self._metrics_cache = None
        if self._renderer is not None:
            self._renderer.add_sweeps(start, end)

        local = local_rewards(
            new_area, new_overlap, collided, self._cov.coverable_area,
            overlap_weight=self.overlap_weight, collision_weight=self.collision_weight,
        )
        if self._finishing:  # off by default: the plain rewards stay bit for bit
            local = local + finish_rewards(
                new_area, self._cov.coverable_area, covered_before, self._cov.coverage,
                scarcity_cap=self.scarcity_cap, milestone_bonus=self.milestone_bonus, time_penalty=self.time_penalty,
            )
        agents, idx = self.agents, self._live_idx
        # the team mean is over the robots acting in this step (a failing one included)
        reward = mix_team(local, self.team_ratio, live=None if len(idx) == k else self._alive)
        fails = failing is not None and failing.any()
        if fails:
            for i in np.flatnonzero(failing):
                phys.retire(int(i), obstacle=self._failed_body == "obstacle")
                agent = self.possible_agents[i]
                self._failed[agent] = self._fail_time[agent]
            self._alive = self._alive & ~failing
        done = self._cov.coverage >= self.coverage_goal
        if done and self._completion_time is None:
            self._completion_time = self._steps * self._dt
        trunc = self._steps >= self.max_cycles or not self._alive.any()
        self._obs_pos = self._observed(end)
        if len(idx) == k and not fails:
            self._obs = self._observe()
        else:
            self._obs = self._observe_some(idx)
        # Python numbers once per array (tolist), not a numpy scalar per robot and key
        rows = self._obs
        obs = {a: rows[i] for a, i in zip(agents, idx, strict=True)}
        reward_of = reward.tolist()
        rewards = {a: reward_of[i] for a, i in zip(agents, idx, strict=True)}
        failing_of = None if failing is None else failing.tolist()
        if done or trunc or not fails:  # the episode's end (or its going on) decides for everyone
            terms = dict.fromkeys(agents, bool(done))
            truncs = dict.fromkeys(agents, bool(trunc and not done))
        else:  # a failure in an episode that goes on terminates that robot only
            terms = {a: failing_of[i] for a, i in zip(agents, idx, strict=True)}
            truncs = dict.fromkeys(agents, False)
        end_of, seen_of = self._in_map(end).tolist(), self._in_map(self._obs_pos).tolist()
        heading_of, area_of, collided_of = self._heading.tolist(), new_area.tolist(), collided.tolist()
        paused_of = None if paused is None else paused.tolist()
        infos = {
            a: {
                "position": tuple(end_of[i]),
                "observed_position": tuple(seen_of[i]),
                "heading": heading_of[i],
                "new_area": area_of[i],
                "collided": collided_of[i],
                "failed": failing_of is not None and failing_of[i],
                "paused": paused_of is not None and paused_of[i],
            }
            for a, i in zip(agents, idx, strict=True)
        }
        if self._info_metrics == "flat":
            flat = _flat_metrics(self.metrics() if done or trunc else None, k)
            for a in agents:
                infos[a].update(flat)
        if done or trunc:
            if self._info_metrics is True:
                m = self.metrics()
                for a in agents:
                    infos[a]["metrics"] = m
            self.agents = []
        elif fails:
            self._live_idx = [int(i) for i in np.flatnonzero(self._alive)]
            self.agents = [self.possible_agents[i] for i in self._live_idx]
        if self.render_mode == "human":
            self.render()
        return obs, rewards, terms, truncs, infos

    # ------------------------------------------------------- observations
    def _observe(self, idx=None, team=None, bodies=None) -> np.ndarray:
        """Observation rows of robots ``idx`` (None: all), float32.

        ``team`` (bool mask, None: all) are the robots listed as neighbours and
        ``bodies`` (None: all) the robot discs the rays meet; each observer also sees
        itself in neither. The position, neighbours and patch read the *observed*
        positions (``position_noise``), the rays the true ones (a range sensor measures
        from where the robot is).
        """
        spec = self._obs_spec
        seen = self._obs_pos
        pos = seen if idx is None else seen[idx]
        heading = self._heading if idx is None else self._heading[idx]
        parts = []
        blocks = spec.blocks
        uni = self._kinematics == "unicycle"
        if "position" in blocks:
            parts.append(2.0 * (pos - self._lo) / self._span - 1.0)
        if "velocity" in blocks:
            vel = (self._vel / self._speed_col if idx is None
                   else self._vel[idx] / self._speeds[idx][:, None])
            # in place: np.clip's Python wrapper alone costs several microseconds on a (k, 2) array
            np.minimum(vel, VELOCITY_BOUND, out=vel)
            parts.append(np.maximum(vel, -VELOCITY_BOUND, out=vel))
        if "heading" in blocks:
            hs = np.empty((len(pos), 2))
            np.cos(heading, out=hs[:, 0])
            np.sin(heading, out=hs[:, 1])
            parts.append(hs)
        if "neighbors" in blocks and spec.n_neighbors:
            def neighbours(ix):
                return nearest_neighbors(seen if ix is None else seen[ix], spec.n_neighbors, self._span)

            parts.append(neighbours(None) if idx is None and team is None else _rows_among(neighbours, idx, team))
        if "rays" in blocks and spec.n_rays:
            true = self._pos

            def rays(ix):
                origins = true if ix is None else true[ix]
                h = self._heading if ix is None else self._heading[ix]
                return self._rays.cast(origins, self._ray_angles[None, :] + h[:, None] if uni else None,
                                       robot_radii=None if ix is None else self._robot_radii[ix])

            rows = rays(None) if idx is None and bodies is None else _rows_among(rays, idx, bodies)
            parts.append(rows * (1.0 / spec.ray_range))
        if "patch" in blocks:
            parts.append(self._patch_values(pos, heading if uni else None))
        if "ability" in blocks:
            parts.append(self._ability if idx is None else self._ability[idx])
        if "coverage_map" in blocks:
            parts.append(self._coverage_rows(spec.coverage_grid, pos, heading if uni else None))
        # cast to float32 while joining (the same values as joining, then casting)
        return np.concatenate(parts, axis=1, dtype=np.float32)

    def _observe_some(self, idx: list) -> np.ndarray:
        """All rows, those of robots ``idx`` (the step's agents) new: the others failed
        earlier and keep their last observation. Failed robots are no neighbours; their
        bodies still meet the rays unless ``failed_body="removed"``."""
        out = self._obs.copy()
        ix = np.asarray(idx, dtype=np.intp)
        bodies = None if self._failed_body == "obstacle" else self._alive
        out[ix] = self._observe(ix, team=self._alive, bodies=bodies)
        return out

    def _patch_values(self, pos: np.ndarray, heading) -> np.ndarray:
        off = self._patch  # (m, 2) in the robot frame
        if heading is not None:  # turn with the robot
            c, s = np.cos(heading)[:, None], np.sin(heading)[:, None]
            xs = pos[:, None, 0] + c * off[None, :, 0] - s * off[None, :, 1]
            ys = pos[:, None, 1] + s * off[None, :, 0] + c * off[None, :, 1]
            pts = np.stack([xs, ys], axis=-1).reshape(-1, 2)
        else:
            pts = (pos[:, None, :] + off[None, :, :]).reshape(-1, 2)
        return self._cov.sample(pts).reshape(len(pos), -1)

    def _coverage_rows(self, grid: int, pos, heading) -> np.ndarray:
        # one map per grid: a policy reading another grid than the observation's (coverage_map_rows)
        # would otherwise rebuild both maps at every step
        cmap = self._coverage_maps.get(grid)
        if cmap is None or cmap.coverage is not self._cov:
            if cmap is not None:  # a new tracker (a reset): every map is stale
                self._coverage_maps.clear()
            cmap = self._coverage_maps[grid] = CoverageMap(self._cov, grid)
        return cmap.block(pos, heading)

    def coverage_map_rows(self, grid: int | None = None) -> np.ndarray:
        """Every robot's ``coverage_map`` block now, shape (n_robots, grid**2 + 2), float32,
        whether ``obs_blocks`` names it or not (for a policy trained with the block).

        ``grid`` defaults to ``coverage_grid``; see :mod:`sweep_env.coverage_map`.

        Examples
        --------
        >>> env = SweepEnv(area="cross", n_robots=2, max_cycles=3)
        >>> _ = env.reset(seed=0)
        >>> env.coverage_map_rows(4).shape
        (2, 18)
        """
        grid = self._obs_spec.coverage_grid if grid is None else check_int(grid, "grid", minimum=1)
        uni = self._kinematics == "unicycle"
        return self._coverage_rows(grid, self._obs_pos, self._heading if uni else None).astype(np.float32)

    def observe(self, agent):
        """The latest observation of ``agent``."""
        return self._obs[self._index[agent]]

    def state(self) -> np.ndarray:
        """All robots' observations concatenated in agent order (for centralised critics)."""
        return self._obs.reshape(-1).copy()

    # ------------------------------------------------------------ metrics
    def metrics(self) -> dict:
        """Metrics of the episode so far (see :class:`~sweep_env.metrics.EpisodeMetrics`).

        Examples
        --------
        >>> env = SweepEnv(n_robots=1)
        >>> _ = env.reset(seed=1)
        >>> env.metrics()["coverage"], env.metrics()["path_lengths"]
        (0.0, [0.0])
        """
        if self._metrics_cache is not None:
            m = self._metrics_cache
            return self._metrics_copy(m)
        cov = self._cov
        covered = min(cov.covered_area, cov.coverable_area)
        overlap_area = overlap_ratio = resweep = None
        if self.robot_sets:
            per_robot = cov.robot_swept_areas()
            union = cov.robot_union_area()
            overlap_ratio = float(np.sum(per_robot) / union - 1.0) if union > 0 else 0.0
            overlap_area = max(0.0, cov.overlap_area())
            resweep = self._resweep_area()
        m = EpisodeMetrics(
            coverage=self.coverage,
            covered_area=covered,
            coverable_area=cov.coverable_area,
            overlap_area=overlap_area,
            overlap_ratio=overlap_ratio,
            resweep_area=resweep,
            collisions=self._physics.pair_collisions,
            wall_contacts=int(np.sum(self._physics.wall_contacts)),
            contact_time=float(np.sum(self._physics.contact_time)),
            blocked_distance=self._blocked,
            path_lengths=tuple(self._path_len),
            time=self._steps * self._dt,
            completion_time=self._completion_time,
            failures=dict(self._failed),
            repairs=self._repairs(),
            speeds=tuple(self._speeds.tolist()),
            sweep_radii=tuple(self._radii.tolist()),
            robot_radii=tuple(self._robot_radii.tolist()),
        ).to_dict()
        self._metrics_cache = m
        return self._metrics_copy(m)

    @staticmethod
    def _metrics_copy(m: dict) -> dict:
        # a caller may change what it gets: lists and dicts are its own
        return dict(m, path_lengths=list(m["path_lengths"]), failures=dict(m["failures"]),
                    repairs=dict(m["repairs"]), speeds=list(m["speeds"]), sweep_radii=list(m["sweep_radii"]),
                    robot_radii=list(m["robot_radii"]))

    def _repairs(self) -> dict:
        # The coverage tracker's result-changing fallbacks; the environment has none of its own.
        return {name: n for name, n in self._cov.repairs.items() if n}

    def _resweep_area(self) -> float:
        # 2*r_i*L_i + A_disc(r_i) is what robot i's disc would sweep driving L_i without
        # ever passing over its own track again; the shortfall of its swept set is the resweep.
        ideal_disc = np.array([disc_area(r, self._quad_segs) for r in self._radii.tolist()])
        swept = self._cov.robot_swept_areas_unclipped()
        moved = swept > 0
        return float(np.sum((2.0 * self._radii * self._path_len + ideal_disc - swept)[moved]))

    # ------------------------------------------------------------- render
    def _ensure_renderer(self):
        if self._renderer is None:
            from sweep_env.render import Renderer

            self._renderer = Renderer(
                self._world_area,
                sweep_radius=self._radii if self.mixed_team else self._r,
                n_robots=self.n_robots,
                render_mode=self.render_mode or "rgb_array",
                fps=self.metadata["render_fps"],
            )
        return self._renderer

    def render(self):
        """Draw the current frame: an RGB array (``rgb_array``) or a window (``human``)."""
        if self.render_mode is None:
            import gymnasium

            gymnasium.logger.warn(
                "render() called without a render_mode: pass render_mode='rgb_array' "
                "or 'human' to the constructor"
            )
            return None
        if self._world_area is None or not hasattr(self, "_pos"):
            raise RuntimeError("call reset() before render()")
        text = f"t={self._steps * self._dt:.1f}s  coverage={self.coverage:.3f}"
        return self._ensure_renderer().render(self._pos, self._heading,
                                              self._robot_radii if self.mixed_team else self._rr, text,
                                              failed=~self._alive)

    def close(self):
        """Close the render window, if any."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
