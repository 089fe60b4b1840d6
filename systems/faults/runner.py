"""Runner-level fault events, applied to a cell's context between simulation chunks.

They act on the plant's state as a real disturbance would (a part slips out of the jaws, a
part is knocked out of the bin); the cell's own sensing and supervisor must cope, and
``diagrams.cell_run.account_for_parts`` reports where every part ended.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialVelocity

from diagrams.pile import part_body
from models.bins import bin_interior_bounds, drop_bin_interior_bounds, inside_box
from systems.faults.config import FaultConfig, FaultTypeError

HELD_RADIUS = 0.15  # a part origin this close to the gripper frame G can be held [m]
# (the piston rod is 0.152 m long and its origin ~0.09 m from G in an inner grasp)
SLIP_DROP = 0.12  # a slipping part is moved this far down along W_z, out of the jaws [m]
FLOOR_DROP_HEIGHT = 0.05  # a knocked-out part is released this high above the floor [m]
FLOOR_GAP = 0.15  # ... and this far beyond the bin's outer wall along W_x [m]


def _unlock(plant, plant_context, instance) -> None:
    for j in plant.GetJointIndices(instance):
        joint = plant.get_joint(j)
        if joint.is_locked(plant_context):
            joint.Unlock(plant_context)


def _wake(cell, context, instance) -> None:
    """Wake a sleeping part (``diagrams.sleep``): its joints unlocked and its transient
    collision filter lifted, or it would fall through the floor."""
    sleeper = getattr(cell, "sleeper", None)
    if sleeper is None:
        return
    if hasattr(sleeper, "wake"):  # the public API, once the sleeper has one
        sleeper.wake(context, [instance])
        return
    i = list(cell.part_instances).index(instance)
    if sleeper._asleep[i]:  # no public API yet: see the campaign report
        sleeper._asleep[i] = False
        sleeper._rest_since[i] = np.inf
        sleeper._apply(context, cell.plant.GetMyMutableContextFromRoot(context))


def _move(cell, context, instance, X_WB: RigidTransform) -> None:
    plant = cell.plant
    plant_context = plant.GetMyMutableContextFromRoot(context)
    body = part_body(plant, instance)
    _wake(cell, context, instance)
    _unlock(plant, plant_context, instance)
    plant.SetFreeBodyPose(plant_context, body, X_WB)
    plant.SetFreeBodySpatialVelocity(plant_context, body,
                                     SpatialVelocity(np.zeros(3), np.zeros(3)))


def held_part(cell, plant_context):
    """The part instance nearest the gripper frame within ``HELD_RADIUS``, or None."""
    plant = cell.plant
    p_WG = cell.robot.gripper_frame.CalcPoseInWorld(plant_context).translation()
    best, best_d = None, HELD_RADIUS
    for m in cell.part_instances:
        p = plant.EvalBodyPoseInWorld(plant_context, part_body(plant, m)).translation()
        d = float(np.linalg.norm(p - p_WG))
        if d < best_d:
            best, best_d = m, d
    return best


def slip_part(cell, context) -> dict | None:
    """The held part slips: it is moved ``SLIP_DROP`` down out of the jaws, at rest, and
    falls wherever it is.  Returns the event (part, where from) or None if nothing is held."""
    plant = cell.plant
    pc = plant.GetMyMutableContextFromRoot(context)
    m = held_part(cell, pc)
    if m is None:
        return None
    X = plant.EvalBodyPoseInWorld(pc, part_body(plant, m))
    p = X.translation() - np.array([0.0, 0.0, SLIP_DROP])
    _move(cell, context, m, RigidTransform(X.rotation(), p))
    return {"fault": "slip", "part": plant.GetModelInstanceName(m),
            "p_W": np.round(X.translation(), 3).tolist()}


def knock_out_part(cell, context, rng: np.random.Generator) -> dict | None:
    """A part in the bin (not held) is knocked out onto the floor beside the bin, along
    W_x.  Returns the event (part, where to) or None if the bin holds no free part."""
    if not isinstance(rng, np.random.Generator):
        raise FaultTypeError(f"rng must be a numpy Generator, got {type(rng).__name__}")
    plant = cell.plant
    pc = plant.GetMyMutableContextFromRoot(context)
    held = held_part(cell, pc)
    lo, hi = bin_interior_bounds()
    in_bin = [m for m in cell.part_instances if m != held and inside_box(
        plant.EvalBodyPoseInWorld(pc, part_body(plant, m)).translation(), (lo, hi), 0.01)]
    if not in_bin:
        return None
    m = in_bin[int(rng.integers(len(in_bin)))]
    side = 1.0 if rng.random() < 0.5 else -1.0
    x = hi[0] + FLOOR_GAP if side > 0 else lo[0] - FLOOR_GAP
    y = float(rng.uniform(lo[1], hi[1]))
    p = np.array([x, y, FLOOR_DROP_HEIGHT])
    if inside_box(p, drop_bin_interior_bounds(), 0.1):  # never into the drop bin
        p[0] = lo[0] - FLOOR_GAP if side > 0 else hi[0] + FLOOR_GAP
    X = plant.EvalBodyPoseInWorld(pc, part_body(plant, m))
    _move(cell, context, m, RigidTransform(X.rotation(), p))
    return {"fault": "knock_out", "part": plant.GetModelInstanceName(m),
            "p_W": np.round(p, 3).tolist()}


def hazard_probability(rate: float, dt: float) -> float:
    """P(at least one event in dt [s]) for a Poisson hazard ``rate`` [1/s]."""
    return float(1.0 - np.exp(-rate * dt))


def apply_runner_faults(cell, context, t: float, config: FaultConfig | None,
                        rng: np.random.Generator, dt: float = 0.1) -> list[dict]:
    """Draw and apply this chunk's runner events (``dt`` [s] since the last call, at time
    ``t`` [s]): "slip" only while the supervisor is transferring, "knock_out" any time.
    Returns the events applied (each a dict with fault, part, p_W and t)."""
    if config is None or not (config.enabled("slip") or config.enabled("knock_out")):
        return []
    if not isinstance(rng, np.random.Generator):
        raise FaultTypeError(f"rng must be a numpy Generator, got {type(rng).__name__}")
    from systems.supervisor.state import Phase

    events = []
    if config.enabled("slip"):
        phase = cell.supervisor.get_state(cell.supervisor.GetMyContextFromRoot(context)).phase
        if phase is Phase.TRANSFER and rng.random() < hazard_probability(
                config.rate("slip"), dt):
            events.append(slip_part(cell, context))
    if config.enabled("knock_out") and rng.random() < hazard_probability(
            config.rate("knock_out"), dt):
        events.append(knock_out_part(cell, context, rng))
    return [dict(e, t=float(t)) for e in events if e is not None]
