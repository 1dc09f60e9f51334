"""The pymunk world of the sweeping environment: walls, robot discs, kinematics, contacts.

Every ring of the work area (the outer wall and each obstacle) becomes static
pymunk segments with a small thickness; each robot is a dynamic circle of
``robot_radius`` with infinite moment (it never spins from a contact). Control is
kinematic: at every substep the body's velocity is *set* from the command, so a
robot does what it is told unless a contact stops it, and nothing is teleported
or clamped. The number of substeps per step is chosen so that a robot moves at
most ``min(2.5, 0.5 * robot_radius)`` per substep, which keeps fast robots from
tunnelling through walls. A step may take at most ``max_substeps`` substeps
(default :data:`MAX_SUBSTEPS`, 1000): more is refused with a ``ValueError`` rather
than simulated for minutes.

Contacts are counted with pymunk 7's ``Space.on_collision`` callbacks: a robot-robot
``begin`` is a collision, a robot-wall ``begin`` a wall contact, and a robot is *in
contact* from a ``begin`` until the matching ``separate``.

A failed robot is *retired* (:meth:`PhysicsWorld.retire`): its body leaves the
dynamics, and a static disc may take its place, which the others meet as a wall.

A mixed team gives ``robot_radius`` and ``max_speed`` one value per robot: each body
has its own radius, the substeps are chosen for the robot that needs most, and the
walls' thickness and the contact slop follow the smallest body.

Examples
--------
>>> import numpy as np
>>> from shapely.geometry import box
>>> world = PhysicsWorld(box(0, 0, 100, 100), robot_radius=5.0, max_speed=10.0, dt=0.1)
>>> world.place(np.array([[50.0, 50.0]]), np.zeros(1))
>>> world.step_omni(np.array([[10.0, 0.0]]))  # returns who was in contact
array([False])
>>> world.positions.round(6).tolist()
[[51.0, 50.0]]
"""

from __future__ import annotations

import math

import numpy as np
import pymunk
from shapely.geometry import Polygon

try:  # pymunk's own C calls for a body's velocity and position, without the property and
    # setattr layers around them (the same calls: about 2 us less per body and substep)
    from pymunk._chipmunk import lib as _chipmunk

    _SET_VELOCITY, _GET_POSITION = _chipmunk.cpBodySetVelocity, _chipmunk.cpBodyGetPosition
except (ImportError, AttributeError):  # another pymunk: its public properties
    _SET_VELOCITY = _GET_POSITION = None

from areas.checks import check_int, check_number

__all__ = ["MAX_SUBSTEPS", "PhysicsWorld", "boundary_segments", "substeps_for", "team_substeps"]

ROBOT = 1
WALL = 2
#: Largest distance a robot may travel in one substep (world units), whatever its size.
MAX_SUBSTEP_TRAVEL = 2.5
#: Default cap on substeps per step (``max_substeps``): a step of 1000 substeps
#: already costs milliseconds per robot; pass a larger ``max_substeps`` to lift it.
MAX_SUBSTEPS = 1000


def substeps_for(max_speed: float, dt: float, robot_radius: float, *,
                 max_substeps: int = MAX_SUBSTEPS) -> int:
    """Substeps per step so each moves at most ``min(2.5, 0.5*robot_radius)``.

    Parameters
    ----------
    max_speed, dt, robot_radius : float
        Largest speed (units/s), step duration (s) and robot radius (units), all > 0.
    max_substeps : int
        Most substeps a step may take (default :data:`MAX_SUBSTEPS`).

    Raises
    ------
    ValueError
        If a step would need more than ``max_substeps`` substeps (for example
        ``dt=1e6``): use a smaller ``dt`` or ``max_speed``, or pass a larger
        ``max_substeps``.

    Examples
    --------
    >>> substeps_for(20.0, 0.1, 9.0), substeps_for(2000.0, 0.05, 9.0)
    (1, 40)
    >>> substeps_for(20.0, 1e6, 9.0)
    Traceback (most recent call last):
    ...
    ValueError: a step of dt=1e+06 s at max_speed=20 needs 8000000 physics substeps ...
    """
    max_speed = check_number(max_speed, "max_speed")
    dt = check_number(dt, "dt")
    robot_radius = check_number(robot_radius, "robot_radius")
    max_substeps = check_int(max_substeps, "max_substeps", minimum=1)
    limit = min(MAX_SUBSTEP_TRAVEL, 0.5 * robot_radius)
    need = max_speed * dt / limit - 1e-12
    if need > max_substeps:
        raise ValueError(
            f"a step of dt={dt:g} s at max_speed={max_speed:g} needs {math.ceil(need)} physics "
            f"substeps (a robot moves at most {limit:g} units per substep), more than "
            f"max_substeps={max_substeps}: use a smaller dt or max_speed, or pass a larger "
            "max_substeps to lift the limit"
        )
    return max(1, math.ceil(need))


def team_substeps(max_speeds, dt: float, robot_radii, *, max_substeps: int = MAX_SUBSTEPS) -> int:
    """Substeps per step for a team: the most that any robot needs (:func:`substeps_for`).

    Parameters
    ----------
    max_speeds, robot_radii : float or array_like of float
        Each robot's largest speed and body radius (a number: the same for all).
    dt : float
        Step duration (s).
    max_substeps : int
        Most substeps a step may take.

    Raises
    ------
    ValueError
        As :func:`substeps_for`, for the first robot that would need too many.

    Examples
    --------
    >>> team_substeps([20.0, 40.0], 0.1, [9.0, 1.0])  # the fast small robot: 4 units in 0.5-unit substeps
    8
    """
    speeds = np.atleast_1d(np.asarray(max_speeds, dtype=float))
    radii = np.atleast_1d(np.asarray(robot_radii, dtype=float))
    speeds, radii = np.broadcast_arrays(speeds, radii)
    # one call per distinct (speed, radius): the same checks and message as for one robot
    pairs = dict.fromkeys(zip(speeds.tolist(), radii.tolist(), strict=True))
    return max(substeps_for(v, dt, r, max_substeps=max_substeps) for v, r in pairs)


class PhysicsWorld:
    """Robots as discs in a pymunk space bounded by the work area's walls.

    Parameters
    ----------
    area : shapely.geometry.Polygon
        The work area; its exterior and holes become walls.
    robot_radius : float or array_like of float
        Radius of each robot's collision disc (one value per robot for a mixed
        team; :meth:`place` then needs that many robots).
    max_speed : float or array_like of float
        Largest commanded speed (units per second), used to choose substeps; one
        value per robot for a mixed team.
    dt : float
        Step duration (seconds).
    max_substeps : int, optional
        Most substeps a step may take (default :data:`MAX_SUBSTEPS`); see
        :func:`substeps_for`.
    wall_thickness : float, optional
        Radius of the static wall segments (default ``0.05 * robot_radius``, of the
        smallest body in a mixed team). Walls are drawn on the area boundary, so a
        robot touching a wall keeps its centre ``robot_radius + wall_thickness``
        from the boundary.

    Attributes
    ----------
    robot_radii : numpy.ndarray
        Each robot's body radius, shape (k,) (when one radius was given for all,
        shape (1,) until :meth:`place`, and then as many as it placed).
    robot_radius : float
        The largest body radius.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> PhysicsWorld(box(0, 0, 50, 50), robot_radius=2.0, max_speed=20.0, dt=0.1).substeps
    2
    """

    def __init__(
        self,
        area: Polygon,
        *,
        robot_radius: float,
        max_speed: float,
        dt: float,
        max_substeps: int = MAX_SUBSTEPS,
        wall_thickness: float | None = None,
    ):
        self.substeps = team_substeps(max_speed, dt, robot_radius, max_substeps=max_substeps)
        self.robot_radii = np.atleast_1d(np.asarray(robot_radius, dtype=float)).copy()
        self._one_radius = np.ndim(robot_radius) == 0  # any number of robots, all of this radius
        self.robot_radius = float(self.robot_radii.max())
        smallest = float(self.robot_radii.min())
        self.dt = float(dt)
        self.sub_dt = self.dt / self.substeps
        self.wall_thickness = (
            0.05 * smallest if wall_thickness is None
            else check_number(wall_thickness, "wall_thickness")
        )
        self.space = pymunk.Space()
        self.space.iterations = 10
        # Keep the allowed interpenetration small against the smallest robot's size.
        self.space.collision_slop = min(0.1, 0.01 * smallest)
        self.space.on_collision(ROBOT, ROBOT, begin=self._begin_rr, separate=self._sep_rr)
        self.space.on_collision(ROBOT, WALL, begin=self._begin_rw, separate=self._sep_rw)
        self._add_walls(area)
        self.bodies: list[pymunk.Body] = []
        self._moving: list[tuple[int, pymunk.Body]] = []
        self._direct, self._handles, self._moving_handles = False, [], []
        self._wrecks: list[pymunk.Shape] = []  # static discs of failed robots
        self.n = 0

    def _add_walls(self, area: Polygon) -> None:
        static = self.space.static_body
        rings = [area.exterior, *area.interiors]
        segs = []
        for ring in rings:
            c = np.asarray(ring.coords)
            for a, b in zip(c[:-1], c[1:], strict=True):
                s = pymunk.Segment(static, tuple(a), tuple(b), self.wall_thickness)
                s.collision_type = WALL
                s.friction = 0.0
                s.elasticity = 0.0
                segs.append(s)
        self.space.add(*segs)

    # ------------------------------------------------------------- contacts
    def _robot_index(self, arbiter, which: int) -> int:
        body = arbiter.shapes[which].body
        # -1: the shape is being freed with the space (separate is still called then).
        if body is None:
            return -1
        i = getattr(body, "_robot_index", None)
        if i is None:
            # Removing a robot that touches a failed robot's static disc (two circles),
            # pymunk may hand the separate callback the shapes in the other order.
            other = arbiter.shapes[1 - which].body
            i = -1 if other is None else getattr(other, "_robot_index", -1)
        return i

    def _begin_rr(self, arbiter, space, data):
        i, j = self._robot_index(arbiter, 0), self._robot_index(arbiter, 1)
        self.collisions[i] += 1
        self.collisions[j] += 1
        self.pair_collisions += 1
        self._touching[i] += 1
        self._touching[j] += 1

    def _sep_rr(self, arbiter, space, data):
        i, j = self._robot_index(arbiter, 0), self._robot_index(arbiter, 1)
        if i < 0 or j < 0:
            return
        self._touching[i] -= 1
        self._touching[j] -= 1

    def _begin_rw(self, arbiter, space, data):
        i = self._robot_index(arbiter, 0)
        # A wall is many segments: a contact begins when a robot touching no wall
        # touches one (sliding from segment to segment is the same contact).
        if self._wall_touching[i] == 0:
            self.wall_contacts[i] += 1
        self._wall_touching[i] += 1
        self._touching[i] += 1

    def _sep_rw(self, arbiter, space, data):
        i = self._robot_index(arbiter, 0)
        if i < 0:
            return
        self._wall_touching[i] -= 1
        self._touching[i] -= 1

    # --------------------------------------------------------------- robots
    def place(self, positions: np.ndarray, headings: np.ndarray) -> None:
        """Remove all robots (and failed robots' bodies) and add one per row of ``positions``
        (start of an episode)."""
        for _, body in self._moving:
            self.space.remove(body, *body.shapes)
        if self._wrecks:
            self.space.remove(*self._wrecks)
        self._wrecks = []
        positions = np.asarray(positions, dtype=float).reshape(-1, 2)
        self.n = len(positions)
        if self._one_radius:
            self.robot_radii = np.full(self.n, self.robot_radius)
        elif len(self.robot_radii) != self.n:
            raise ValueError(f"{self.n} positions for a team of {len(self.robot_radii)} robot radii: "
                             "give one position per robot")
        self.collisions = np.zeros(self.n, dtype=np.int64)
        self.wall_contacts = np.zeros(self.n, dtype=np.int64)
        self.pair_collisions = 0
        self._touching = np.zeros(self.n, dtype=np.int64)
        self._wall_touching = np.zeros(self.n, dtype=np.int64)
        self.contact_time = np.zeros(self.n)
        self.bodies = []
        for i, p in enumerate(positions):
            body = pymunk.Body(1.0, math.inf)
            body.position = (float(p[0]), float(p[1]))
            body._robot_index = i
            shape = pymunk.Circle(body, float(self.robot_radii[i]))
            shape.collision_type = ROBOT
            shape.friction = 0.0
            shape.elasticity = 0.0
            self.space.add(body, shape)
            self.bodies.append(body)
        # (index, body) of the robots that move: a retired robot leaves this list
        self._moving = list(enumerate(self.bodies))
        self._direct = _SET_VELOCITY is not None and all(hasattr(b, "_body") for b in self.bodies)
        self._handles = [b._body for b in self.bodies] if self._direct else []
        self._moving_handles = [(i, b, b._body) for i, b in self._moving] if self._direct else []
        self.headings = np.asarray(headings, dtype=float).reshape(-1).copy()

    def retire(self, i: int, *, obstacle: bool) -> None:
        """Take robot ``i`` out of the dynamics for good (a failed robot).

        Its body leaves the space (pymunk calls the ``separate`` callbacks of its
        contacts, so the contact counts stay balanced) and its position stays where it
        stopped (``positions`` keeps reporting it). With ``obstacle=True`` a static disc
        of ``robot_radius`` takes its place: the others collide with it as with a wall
        or obstacle (a contact with it counts in ``wall_contacts``, not as a robot-robot
        collision); it has the robot's own radius. With ``obstacle=False`` nothing is left: the others drive through.

        Examples
        --------
        >>> import numpy as np
        >>> from shapely.geometry import box
        >>> world = PhysicsWorld(box(0, 0, 100, 100), robot_radius=5.0, max_speed=10.0, dt=0.1)
        >>> world.place(np.array([[20.0, 50.0], [40.0, 50.0]]), np.zeros(2))
        >>> world.retire(1, obstacle=True)
        >>> world.active.tolist()
        [True, False]
        """
        body = self.bodies[i]
        if not any(j == i for j, _ in self._moving):
            raise ValueError(f"robot {i} is already retired")
        self.space.remove(body, *body.shapes)
        self._moving = [(j, b) for j, b in self._moving if j != i]
        self._moving_handles = [m for m in self._moving_handles if m[0] != i]
        self._touching[i] = self._wall_touching[i] = 0
        if obstacle:
            wreck = pymunk.Circle(self.space.static_body, float(self.robot_radii[i]), offset=tuple(body.position))
            wreck.collision_type = WALL
            wreck.friction = 0.0
            wreck.elasticity = 0.0
            self.space.add(wreck)
            self._wrecks.append(wreck)

    @property
    def active(self) -> np.ndarray:
        """Bool array (n,): robots still in the dynamics (not retired)."""
        out = np.zeros(self.n, dtype=bool)
        out[[i for i, _ in self._moving]] = True
        return out

    @property
    def positions(self) -> np.ndarray:
        """Robot centres, shape (n, 2) (a fresh array)."""
        if self._direct:
            return np.array([(p.x, p.y) for p in map(_GET_POSITION, self._handles)], dtype=float).reshape(-1, 2)
        return np.array([b.position for b in self.bodies], dtype=float).reshape(-1, 2)

    def _substep(self, vel: np.ndarray, in_contact: np.ndarray) -> None:
        touching_before = self._touching.tolist()
        vel = vel.tolist()
        if self._direct:
            set_velocity = _SET_VELOCITY
            for i, body, handle in self._moving_handles:
                vx, vy = vel[i]
                if touching_before[i] > 0:
                    vx, vy = self._slide(body, vx, vy)
                set_velocity(handle, (vx, vy))
        else:
            for i, body in self._moving:
                vx, vy = vel[i]
                if touching_before[i] > 0:
                    vx, vy = self._slide(body, vx, vy)
                body.velocity = (vx, vy)
        self.space.step(self.sub_dt)
        touching = self._touching > 0
        in_contact |= touching
        self.contact_time += self.sub_dt * touching

    @staticmethod
    def _slide(body, vx: float, vy: float) -> tuple[float, float]:
        """Remove the parts of a command that push into current contacts.

        pymunk integrates positions with the velocity *before* solving contacts, so a
        velocity set every substep would drive a robot into a wall it already touches
        (the solver's correction is overwritten). Projecting the command onto the
        contacts' tangent planes keeps robots out of walls, obstacles and each other;
        only a first touch can overlap, by at most one substep's travel, and pymunk's
        position correction removes that overlap.
        """
        normals = []
        body.each_arbiter(lambda arb: normals.append(tuple(arb.normal)))
        # Round-off below this is not a push (normals are unit vectors up to 1 ulp).
        eps = 1e-9 * math.hypot(vx, vy)
        for _ in range(3):  # corners: repeat until no normal is pushed into
            pushed = False
            for nx, ny in normals:
                into = vx * nx + vy * ny
                if into > eps:
                    vx -= into * nx
                    vy -= into * ny
                    pushed = True
            if not pushed:
                return vx, vy
        return 0.0, 0.0

    def step_omni(self, velocities: np.ndarray) -> np.ndarray:
        """Advance one step with world-frame velocity commands, shape (n, 2).

        Returns a bool array: robots that were in contact during the step.
        """
        in_contact = self._touching > 0
        vel = np.asarray(velocities, dtype=float)
        for _ in range(self.substeps):
            self._substep(vel, in_contact)
        # Velocities are set anew before every substep: no need to zero them here.
        return in_contact

    def step_unicycle(self, forward: np.ndarray, turn_rate: np.ndarray) -> np.ndarray:
        """Advance one step with forward speeds and turn rates, shape (n,) each.

        The heading turns by ``turn_rate * sub_dt`` at the start of each substep
        and the robot then drives along it, so ``forward = 0`` turns in place.
        Returns a bool array: robots that were in contact during the step.
        """
        in_contact = self._touching > 0
        forward = np.asarray(forward, dtype=float)
        turn = np.asarray(turn_rate, dtype=float) * self.sub_dt
        for _ in range(self.substeps):
            self.headings = self.headings + turn
            vel = forward[:, None] * np.stack(
                [np.cos(self.headings), np.sin(self.headings)], axis=1
            )
            self._substep(vel, in_contact)
        self.headings = np.mod(self.headings + math.pi, 2 * math.pi) - math.pi
        return in_contact


def boundary_segments(area: Polygon) -> np.ndarray:
    """All boundary segments of ``area`` (exterior and holes) as an array (m, 2, 2)."""
    out = []
    for ring in [area.exterior, *area.interiors]:
        c = np.asarray(ring.coords)
        out.append(np.stack([c[:-1], c[1:]], axis=1))
    return np.concatenate(out, axis=0) if out else np.zeros((0, 2, 2))
