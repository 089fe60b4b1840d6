"""Sleeping parts: settled parts far from the gripper are frozen to keep the cell real-time.

Physics engines put bodies at rest to sleep; so does the cell's runner.  A sleeping part
has its floating joint locked (SAP removes its degrees of freedom) and its contact with
other sleepers and with the static scene filtered out (SceneGraph skips those queries);
awake parts still collide with it as with a fixed obstacle.  Both live in the Context
(joint locks and a transient collision filter), so a Context copy keeps them.

A part wakes when the gripper frame G comes within ``wake_radius`` of it, or when an awake
part that moves faster than ``rest_speed`` comes within ``neighbour_radius``; an awake part
falls asleep again after ``rest_time`` below ``rest_speed`` while G is farther than
``sleep_radius``.  ``SleepConfig(enabled=False)`` keeps every part awake (the reference
against which the approximation is measured in ``benchmarks.scene``).

``SleepConfig(wake="proximity")`` decides by geometry instead of origin distances (the way
physics engines wake contact islands): every collision shape of the parts and of the robot
is covered by spheres (``shape_spheres``); a sleeping part wakes when a robot sphere, or a
sphere of an awake part moving faster than ``rest_speed``, comes within ``wake_margin`` of
one of its spheres, the gap shortened by how far that sphere can travel in 1.5 check
periods; an awake part sleeps after ``rest_time`` at rest with every robot sphere farther
than ``sleep_margin``.  In a pile the gripper then wakes the part it reaches for and what
that part touches when it moves, not every part within 0.15 m of G.

Seats (``Seat``: a fixture's seat, e.g. the feeder's) replace the gripper-distance rule for
a part whose origin is within ``Seat.radius`` of the seat: it sleeps after
``seat_rest_time`` below ``rest_speed`` once the gripper looks down with its jaw tips
``Seat.clearance`` above the part's origin (nothing of the gripper can touch it), and wakes
when the tips come lower.  The seat's fixture is static, so a seated part at rest stops
costing its contact with it (a rod on the feeder: 18 patches, ~430 polygons per step).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import (
    Box,
    Capsule,
    CollisionFilterDeclaration,
    Cylinder,
    Ellipsoid,
    GeometrySet,
    Sphere,
)

from diagrams.pile import part_body

WAKE_RULES = ("radius", "proximity")


class SleepConfigError(ValueError):
    """A sleep parameter is out of range."""


@dataclass
class SleepConfig:
    enabled: bool = True  # put resting parts far from the gripper to sleep
    wake_radius: float = 0.15  # G this close to a part's origin wakes it [m]
    sleep_radius: float = 0.25  # G must be farther than this for a part to sleep [m]
    neighbour_radius: float = 0.08  # a moving awake part wakes parts this close [m]
    rest_speed: float = 0.005  # below this a part counts as resting [m/s]
    rest_time: float = 0.3  # resting this long puts a part to sleep [s]
    period: float = 0.02  # how often the runner checks [s]
    seat_rest_time: float = 0.1  # resting this long puts a part on a seat to sleep [s]
    # "radius": the origin-distance rules above; "proximity": by geometry (module docstring)
    wake: str = "radius"
    wake_margin: float = 0.01  # "proximity": geometry this close wakes a part [m]
    sleep_margin: float = 0.03  # "proximity": the robot farther than this to sleep [m]

    def validate(self) -> None:
        for name in ("wake_radius", "sleep_radius", "neighbour_radius", "rest_speed",
                     "rest_time", "period", "seat_rest_time", "wake_margin", "sleep_margin"):
            if not getattr(self, name) > 0:
                raise SleepConfigError(f"sleep.{name} must be > 0, got {getattr(self, name)}")
        if self.sleep_radius < self.wake_radius:
            raise SleepConfigError("sleep.sleep_radius must be >= sleep.wake_radius [m]")
        if self.wake not in WAKE_RULES:
            raise SleepConfigError(f"sleep.wake must be one of {WAKE_RULES}, got {self.wake!r}")
        if self.sleep_margin < self.wake_margin:
            raise SleepConfigError("sleep.sleep_margin must be >= sleep.wake_margin [m]")


@dataclass(frozen=True)
class Seat:
    """A fixture's seat for the seat rule (module docstring); its fixture's bodies belong
    in the sleeper's static bodies."""

    p_W: tuple  # the seated part's origin [m], world frame
    radius: float  # a part origin this close to p_W is on the seat [m]
    clearance: float  # jaw tips this high above the part's origin cannot touch it [m]

    def __post_init__(self) -> None:
        if len(self.p_W) != 3 or not (self.radius > 0 and self.clearance > 0):
            raise SleepConfigError(f"Seat needs p_W = (x, y, z) [m] and radius, clearance > 0 "
                                   f"[m], got {self.p_W}, {self.radius}, {self.clearance}")


def shape_spheres(shape, X_BG) -> tuple[np.ndarray, np.ndarray]:
    """Spheres that cover ``shape`` (placed at ``X_BG`` in its body's frame B): centres in B
    (n, 3) and radii (n,) [m].  Boxes, cylinders and capsules are cut along their longest
    axis into pieces about as long as they are wide, so the cover stays tight for long thin
    shapes (a rod's shank); other shapes get one bounding sphere."""
    if isinstance(shape, Box):
        dims = np.array([shape.width(), shape.depth(), shape.height()])
        k = int(np.argmax(dims))
        rest = np.delete(dims, k)
        n = int(np.clip(np.ceil(dims[k] / max(rest.max(), 1e-3)), 1, 16))
        h = dims[k] / n
        axis = np.eye(3)[k]
        radius = 0.5 * float(np.sqrt(h * h + rest.dot(rest)))
    elif isinstance(shape, (Cylinder, Capsule)):
        r = shape.radius()
        length = shape.length() + (2 * r if isinstance(shape, Capsule) else 0.0)
        n = int(np.clip(np.ceil(length / (2 * r)), 1, 16))
        h = length / n
        axis = np.array([0.0, 0.0, 1.0])
        radius = float(np.hypot(r, h / 2))
    else:
        if isinstance(shape, Sphere):
            c, radius = np.zeros(3), shape.radius()
        elif isinstance(shape, Ellipsoid):
            c, radius = np.zeros(3), max(shape.a(), shape.b(), shape.c())
        else:  # Convex, Mesh: the hull's vertices
            hull = shape.GetConvexHull()
            v = np.array([hull.vertex(i) for i in range(hull.num_vertices())])
            c = 0.5 * (v.min(axis=0) + v.max(axis=0))
            radius = float(np.linalg.norm(v - c, axis=1).max())
        return X_BG.multiply(c.reshape(3, 1)).T, np.array([radius])
    offsets = (np.arange(n) + 0.5) * h - n * h / 2
    centres = X_BG.multiply((offsets[:, None] * axis).T).T
    return centres, np.full(n, radius)


def body_spheres(plant, scene_graph, body) -> tuple[np.ndarray, np.ndarray]:
    """The spheres covering every collision geometry of ``body``: centres in the body's
    frame (n, 3) and radii (n,) [m] (``shape_spheres``)."""
    from diagrams.ring_contact import is_ring_mesh

    inspector = scene_graph.model_inspector()
    # (a rod's ring meshes, CellOptions.ring_meshes, repeat its segments' outline)
    parts = [shape_spheres(inspector.GetShape(g), inspector.GetPoseInFrame(g))
             for g in plant.GetCollisionGeometriesForBody(body)
             if not is_ring_mesh(inspector.GetName(g))]
    if not parts:
        return np.zeros((0, 3)), np.zeros(0)
    return np.vstack([c for c, _ in parts]), np.concatenate([r for _, r in parts])


class PartSleeper:
    """Decides which parts sleep and applies it to a cell's context."""

    def __init__(self, plant, scene_graph, part_instances, gripper_frame, static_bodies,
                 config: SleepConfig, seats: tuple = (), robot_bodies: tuple = ()):
        config.validate()
        self._seats = tuple(seats)
        self._plant = plant
        self._sg = scene_graph
        self._cfg = config
        self._bodies = [part_body(plant, m) for m in part_instances]
        self._joints = [[plant.get_joint(j) for j in plant.GetJointIndices(m)]
                        for m in part_instances]
        self._index = {int(b.model_instance()): i for i, b in enumerate(self._bodies)}
        self._geoms = [plant.GetCollisionGeometriesForBody(b) for b in self._bodies]
        self._static = [g for b in static_bodies for g in plant.GetCollisionGeometriesForBody(b)]
        self._G = gripper_frame
        self._asleep = np.zeros(len(self._bodies), dtype=bool)
        self._retired = np.zeros(len(self._bodies), dtype=bool)  # asleep for good
        self._rest_since = np.full(len(self._bodies), np.inf)
        self._filter_id = None
        # the "proximity" rule's sphere covers (body frames), per part and of the robot
        self._robot = [b for b in robot_bodies if plant.GetCollisionGeometriesForBody(b)]
        if config.wake == "proximity":
            if not self._robot:
                raise SleepConfigError('sleep.wake = "proximity" needs the robot\'s bodies '
                                       "(robot_bodies, with collision geometry)")
            covers = [body_spheres(plant, scene_graph, b) for b in self._bodies]
            bare = [b.name() for b, (_, r) in zip(self._bodies, covers) if not len(r)]
            if bare:
                raise SleepConfigError(f'sleep.wake = "proximity" needs collision geometry '
                                       f"on every part; none on {bare}")
            self._part_c = [c for c, _ in covers]
            self._part_r = np.concatenate([r for _, r in covers])
            self._part_owner = np.concatenate([np.full(len(r), i)
                                               for i, (_, r) in enumerate(covers)])
            self._part_start = np.cumsum([0] + [len(r) for _, r in covers[:-1]])
            covers = [body_spheres(plant, scene_graph, b) for b in self._robot]
            self._robot_c = [c for c, _ in covers]
            self._robot_r = np.concatenate([r for _, r in covers])

    @property
    def asleep(self) -> np.ndarray:
        return self._asleep.copy()

    def update(self, root_context) -> None:
        if not self._cfg.enabled:
            return
        plant, cfg = self._plant, self._cfg
        pc = plant.GetMyMutableContextFromRoot(root_context)
        t = root_context.get_time()
        X_WG = self._G.CalcPoseInWorld(pc)
        p_G = X_WG.translation()
        p = np.array([plant.EvalBodyPoseInWorld(pc, b).translation() for b in self._bodies])
        speed = np.array([np.linalg.norm(plant.EvalBodySpatialVelocityInWorld(pc, b)
                                         .translational()) for b in self._bodies])
        seated, clear = self._seated(p, p_G, X_WG.rotation().matrix()[2, 2])
        moving = (~self._asleep) & (speed > cfg.rest_speed)
        if cfg.wake == "proximity":
            near_robot, near_mover = self._proximity(pc, moving)
            woken = near_robot < cfg.wake_margin
            woken |= near_mover < cfg.wake_margin
            far = near_robot > cfg.sleep_margin
        else:
            d_G = np.linalg.norm(p - p_G, axis=1)
            woken = d_G < cfg.wake_radius
            if np.any(moving):
                d = np.linalg.norm(p[:, None, :] - p[None, moving, :], axis=2)
                woken |= np.any(d < cfg.neighbour_radius, axis=1)
            far = d_G > cfg.sleep_radius
        wake = self._asleep & np.where(seated, ~clear, woken) & ~self._retired
        resting = (~self._asleep) & (speed <= cfg.rest_speed)
        self._rest_since = np.where(resting, np.minimum(self._rest_since, t), np.inf)
        sleep = resting & np.where(seated, clear & (t - self._rest_since >= cfg.seat_rest_time),
                                   (t - self._rest_since >= cfg.rest_time) & far)
        if np.any(wake) or np.any(sleep):
            self._asleep = (self._asleep | sleep) & ~wake
            self._rest_since[wake] = np.inf
            self._apply(root_context, pc)

    def _proximity(self, pc, moving) -> tuple[np.ndarray, np.ndarray]:
        """Per part: the least gap [m] between its sphere cover and the robot's, and between
        it and the covers of the other ``moving`` parts.  Each gap is shortened by how far
        the robot's (or the moving part's) sphere can travel in 1.5 check periods (its
        speed: the body's velocity at the sphere's centre plus the angular speed times its
        radius), so a part wakes before anything can reach it between two checks."""
        lead = 1.5 * self._cfg.period

        def world(bodies, centres, radii):
            out_c, out_s, k = [], [], 0
            for b, c_B in zip(bodies, centres):
                X = self._plant.EvalBodyPoseInWorld(pc, b)
                V = self._plant.EvalBodySpatialVelocityInWorld(pc, b)
                c_W = X.multiply(c_B.T).T
                w = V.rotational()
                out_c.append(c_W)
                out_s.append(np.linalg.norm(V.translational() + np.cross(w, c_W - X.translation()),
                                            axis=1) + np.linalg.norm(w) * radii[k:k + len(c_B)])
                k += len(c_B)
            return np.vstack(out_c), np.concatenate(out_s)

        pc_W, p_speed = world(self._bodies, self._part_c, self._part_r)
        rc_W, r_speed = world(self._robot, self._robot_c, self._robot_r)
        n = len(self._bodies)
        gap = (np.linalg.norm(rc_W[:, None, :] - pc_W[None, :, :], axis=2)
               - self._robot_r[:, None] - self._part_r[None, :]
               - lead * r_speed[:, None])
        near_robot = np.minimum.reduceat(gap.min(axis=0), self._part_start)
        near_mover = np.full(n, np.inf)
        movers = np.flatnonzero(moving[self._part_owner])
        if movers.size:
            gap = (np.linalg.norm(pc_W[movers, None, :] - pc_W[None, :, :], axis=2)
                   - self._part_r[movers, None] - self._part_r[None, :]
                   - lead * p_speed[movers, None])
            gap[self._part_owner[movers][:, None] == self._part_owner[None, :]] = np.inf
            near_mover = np.minimum.reduceat(gap.min(axis=0), self._part_start)
        return near_robot, near_mover

    def _seated(self, p, p_G, zz_G) -> tuple[np.ndarray, np.ndarray]:
        """Per part: on a seat?, and the gripper clear of it (looking down, jaw tips
        ``clearance`` above the part's origin)?"""
        seated = np.zeros(len(p), dtype=bool)
        clear = np.zeros(len(p), dtype=bool)
        for seat in self._seats:
            on = np.linalg.norm(p - np.asarray(seat.p_W), axis=1) < seat.radius
            seated |= on
            clear |= on & (zz_G < -0.9) & (p_G[2] > p[:, 2] + seat.clearance)
        return seated, clear

    def retire(self, root_context, instances) -> None:
        """Put the given part instances to sleep for good (locked where they are, never woken
        again: parts out of the game, e.g. lost on the floor), also with sleeping disabled."""
        pc = self._plant.GetMyMutableContextFromRoot(root_context)
        for m in instances:
            i = self._index[int(m)]
            self._retired[i] = self._asleep[i] = True
            for j in self._joints[i]:
                if not j.is_locked(pc):
                    j.Lock(pc)
        if self._cfg.enabled:
            self._apply(root_context, pc)

    def wake(self, root_context, instances) -> None:
        """Wake the given part instances now (e.g. a part moved by a fault event); retired
        ones stay asleep."""
        changed = False
        for m in instances:
            i = self._index.get(int(m))
            if i is not None and self._asleep[i] and not self._retired[i]:
                self._asleep[i] = False
                self._rest_since[i] = np.inf
                changed = True
        if changed:
            self._apply(root_context, self._plant.GetMyMutableContextFromRoot(root_context))

    def sleep_all(self, root_context) -> None:
        if not self._cfg.enabled:
            return
        self._asleep[:] = True
        self._apply(root_context, self._plant.GetMyMutableContextFromRoot(root_context))

    def _apply(self, root_context, pc) -> None:
        for joints, asleep in zip(self._joints, self._asleep):
            for j in joints:
                if asleep and not j.is_locked(pc):
                    j.Lock(pc)
                elif not asleep and j.is_locked(pc):
                    j.Unlock(pc)
        manager = self._sg.collision_filter_manager(self._sg.GetMyMutableContextFromRoot(
            root_context))
        if self._filter_id is not None:
            manager.RemoveDeclaration(self._filter_id)
            self._filter_id = None
        frozen = [g for gs, a in zip(self._geoms, self._asleep) if a for g in gs]
        if frozen:
            decl = CollisionFilterDeclaration().ExcludeWithin(GeometrySet(frozen + self._static))
            self._filter_id = manager.ApplyTransient(decl)
