"""Run the cell's Diagram: simulate, unload the feeder, record, account for every part."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Context

from diagrams.pile import PileConfig, part_body
from diagrams.station import Cell, CellOptions, build_cell
from models.bins import INSIDE_MARGIN, bin_interior_bounds, drop_bin_interior_bounds, inside_box
from models.fixtures.feeder import X_WO_feeder
from systems.faults.runner import apply_runner_faults
from systems.supervisor.state import EndReason, SupervisorState

CHUNK = 0.1  # simulated seconds between progress updates and feeder checks [s]
MACHINE_SHELF = np.array([-0.6, 0.6, 0.2])  # where the machine puts the rods it took [m]
REJECT_SHELF = np.array([-0.6, 0.8, 0.2])  # where it puts rods that were not seated [m]
FEEDER_REACH = 0.12  # a rod this close to its feeder pose is on the feeder [m]
# a part's origin this close to G is in the gripper (a held rod's origin, its big-bore
# centre, is ~0.09 m from G) [m]
GRIPPER_REACH = 0.15
# A part whose origin is this low outside the bins and the feeder lies on the cell's floor
# (top face at z = 0) [m]: lost, and locked where it lies (``retire_floor_parts``).
FLOOR_PART_HEIGHT = 0.06


@dataclass
class CellRun:
    state: SupervisorState
    sim_time: float
    accounting: dict
    options_dict: dict
    jkl_threshold: float
    fault_events: list = dataclasses.field(default_factory=list)
    f_Q: tuple | None = None  # the known part's reference features (None: unknown mode)
    pile_redrops: int = 0  # waves of the pile dropped again because they did not settle
    # parts that fell onto the cell's floor, locked where they lay: {"part", "t", "where"}
    floor_parts: list = dataclasses.field(default_factory=list)
    # F/T calibration windows the estimator refused: the sensor read a load when the
    # gripper should have been empty (EstimatorConfig.max_offset_jump; known mode)
    calibrations_refused: int = 0


def options_from_args(args) -> CellOptions:
    """CellOptions from the scenario (name or YAML) with the command line's overrides."""
    try:
        from diagrams.scenario import cell_options, load_scenario
    except ImportError:  # scenarios not available: the embedded default
        options = CellOptions(pile=PileConfig(pile_type="piston_rods", n_parts=6))
    else:
        options = cell_options(load_scenario(args.scenario))
    from diagrams.cell import PILE_ALIASES

    pile = options.pile
    if args.pile is not None:
        pile = dataclasses.replace(pile, pile_type=PILE_ALIASES[args.pile])
    if args.parts is not None:
        pile = dataclasses.replace(pile, n_parts=args.parts)
    if args.seed is not None:
        pile = dataclasses.replace(pile, random_seed=args.seed)
        options = dataclasses.replace(options, random_seed=args.seed,
                                      kinect=dataclasses.replace(options.kinect,
                                                                 random_seed=args.seed))
    options = dataclasses.replace(options, pile=pile)
    if args.mode is not None:
        options = dataclasses.replace(options, mode=args.mode)
    if args.cycles is not None:
        options = dataclasses.replace(options, cycles=args.cycles)
    if getattr(args, "no_standby", False):
        options = dataclasses.replace(options, standby=False)
    if getattr(args, "rigid_bins", False):
        options = dataclasses.replace(options, compliant_bins=False)
    if getattr(args, "ring_meshes", False):
        options = dataclasses.replace(options, ring_meshes=True)
    if getattr(args, "no_ring_meshes", False):
        options = dataclasses.replace(options, ring_meshes=False)
    if getattr(args, "rearrangements", None) is not None:
        options = dataclasses.replace(options, rearrangements=args.rearrangements)
    if getattr(args, "max_lever", None) is not None:
        from diagrams.outer_grasp import max_lever_from_mm

        options = dataclasses.replace(options, max_lever=max_lever_from_mm(args.max_lever))
    if getattr(args, "pad_modulus", None) is not None:
        options = dataclasses.replace(options, jaw_pad_modulus=1.0e6 * args.pad_modulus)
    if args.user_parts is not None:
        if not args.user_parts.is_dir():
            raise FileNotFoundError(f"--user-parts: {args.user_parts} is not a directory")
        options = dataclasses.replace(options, user_parts_dir=str(args.user_parts))
    options.validate()
    return options


def _containers() -> tuple:
    """(name, interior bounds) of the bin and the drop bin, for ``_container``."""
    return (("bin", bin_interior_bounds()), ("drop_bin", drop_bin_interior_bounds()))


def _container(p: np.ndarray, containers: tuple) -> str | None:
    """The container whose interior (grown by INSIDE_MARGIN) holds the point p, or None."""
    for name, bounds in containers:
        if inside_box(p, bounds, margin=INSIDE_MARGIN):
            return name
    return None


def _p_WG(cell: Cell, plant_context) -> np.ndarray:
    return cell.plant.CalcRelativeTransform(plant_context, cell.plant.world_frame(),
                                            cell.robot.gripper_frame).translation()


def account_for_parts(cell: Cell, plant_context, shelved: set[str],
                      rejected: set[str] = frozenset()) -> dict:
    """Where every part is: bin, feeder (seated, taken by the machine), rejected (placed
    but not seated, taken off the feeder), drop bin, gripper, or lost (with where)."""
    out = {"bin": [], "feeder": sorted(shelved), "rejected": sorted(rejected),
           "drop_bin": [], "gripper": [], "lost": []}
    p_feeder = X_WO_feeder().translation()
    p_G = _p_WG(cell, plant_context)
    containers = _containers()
    for m in cell.part_instances:
        name = cell.plant.GetModelInstanceName(m)
        if name in shelved or name in rejected:
            continue
        p = cell.plant.EvalBodyPoseInWorld(plant_context, part_body(cell.plant, m)).translation()
        if not np.all(np.isfinite(p)):
            out["lost"].append({"part": name, "where": "non-finite pose"})
        elif (where := _container(p, containers)) is not None:
            out[where].append(name)
        elif np.linalg.norm(p - p_feeder) < 0.03:
            out["feeder"].append(name)
        elif np.linalg.norm(p - p_G) < GRIPPER_REACH:
            out["gripper"].append(name)
        else:
            out["lost"].append({"part": name, "where": np.round(p, 3).tolist()})
    out["total"] = len(cell.part_instances)
    return out


def _unload_feeder(cell: Cell, plant_context, state: SupervisorState, shelved: set[str],
                   rejected: set[str]):
    """The machine takes every rod placed into the feeder once its cycle has ended: a rod
    seated at the defined pose goes to the machine's shelf, a misplaced one to the reject
    shelf (a real feeder's reject chute), so the feeder is free for the next one.  Both
    are locked there and accounted for ("feeder" and "rejected")."""
    for rec in state.records:
        if rec.destination != "feeder" or not rec.part or rec.part in shelved \
                or rec.part in rejected:
            continue
        m = cell.plant.GetModelInstanceByName(rec.part)
        body = part_body(cell.plant, m)
        if rec.success:
            p = MACHINE_SHELF + np.array([0.0, 0.0, 0.05 * len(shelved)])
            shelved.add(rec.part)
        else:
            p_now = cell.plant.EvalBodyPoseInWorld(plant_context, body).translation()
            if np.linalg.norm(p_now - X_WO_feeder().translation()) > FEEDER_REACH:
                continue  # not on the feeder (fell off, or never got there): leave it
            p = REJECT_SHELF + np.array([0.0, 0.0, 0.05 * len(rejected)])
            rejected.add(rec.part)
        cell.plant.SetFreeBodyPose(plant_context, body, RigidTransform(p))
        cell.plant.SetFreeBodySpatialVelocity(plant_context, body, _zero_velocity())
        for j in cell.plant.GetJointIndices(m):
            cell.plant.get_joint(j).Lock(plant_context)


def retire_floor_parts(cell: Cell, root_context, t: float, retired: list) -> list:
    """Lock every part that lies on the cell's floor outside the bins and the feeder where
    it is (it is lost: nothing picks it up again) and log it in ``retired`` as
    ``{"part", "t", "where"}``; returns the newly retired ones.

    A part thrown out of the cell (an abort's jolt, a knock-out fault) can land spinning
    about a short axis; a discrete plant treats the gyroscopic terms explicitly, so such a
    spin grows without bound on the floor (unknown-objects seed 15: a steel shaft from 150 to
    3e22 rad/s within a second, then NaN poses and a lost trial).  Locked, it keeps its
    place in the accounting ("lost", where it lay) and its collision geometry."""
    plant_context = cell.plant.GetMyContextFromRoot(root_context)
    new, instances = [], []
    done = {r["part"] for r in retired}
    p_feeder = X_WO_feeder().translation()
    p_G = _p_WG(cell, plant_context)
    containers = _containers()
    for m in cell.part_instances:
        name = cell.plant.GetModelInstanceName(m)
        if name in done:
            continue
        p = cell.plant.EvalBodyPoseInWorld(plant_context, part_body(cell.plant, m)).translation()
        if not (np.all(np.isfinite(p)) and p[2] < FLOOR_PART_HEIGHT):
            continue
        if _container(p, containers) is not None \
                or np.linalg.norm(p[:2] - p_feeder[:2]) < FEEDER_REACH \
                or np.linalg.norm(p - p_G) < GRIPPER_REACH:
            continue
        instances.append(m)
        entry = {"part": name, "t": round(float(t), 3), "where": np.round(p, 3).tolist()}
        retired.append(entry)
        new.append(entry)
    if instances:
        cell.sleeper.retire(root_context, instances)
    return new


def _zero_velocity():
    from pydrake.multibody.math import SpatialVelocity

    return SpatialVelocity(np.zeros(3), np.zeros(3))


def start_cell(options: CellOptions, meshcat: Meshcat | None = None, record: bool = False,
               meshcat_live: bool = False) -> tuple[Cell, Simulator, Context]:
    """Build the cell, put its settled parts to sleep and initialize the simulator (with
    ``record``, Meshcat records from the start): ``(cell, simulator, root context)``, as
    ``run_cell`` and the diagnosis scripts start a run."""
    cell = build_cell(options, meshcat)
    simulator = Simulator(cell.diagram)
    context = simulator.get_mutable_context()
    if record and cell.meshcat_visualizer is not None:
        cell.meshcat_visualizer.StartRecording(set_transforms_while_recording=meshcat_live)
    cell.sleeper.sleep_all(context)
    simulator.Initialize()
    return cell, simulator, context


def run_cell(options: CellOptions, out: Path | None = None, max_time: float = 120.0,
             progress: Callable[[float, SupervisorState], None] | None = None,
             meshcat_live: bool = False, record: bool = True,
             probe: Callable[[float, Cell, Context], None] | None = None) -> CellRun:
    """Build and simulate the cell until the supervisor ends or ``max_time`` [s].

    ``progress(t, state)`` is called every CHUNK of simulated time; ``probe(t, cell,
    context)`` right after it, for measurements that must leave the run as it was
    (``benchmarks.step_cost``)."""
    meshcat = Meshcat() if (record or meshcat_live) else None
    if meshcat_live:
        print(f"Meshcat: {meshcat.web_url()}")
    cell, simulator, context = start_cell(options, meshcat, record=record,
                                          meshcat_live=meshcat_live)
    plant_context = cell.plant.GetMyMutableContextFromRoot(context)
    sup_context = cell.supervisor.GetMyContextFromRoot(context)
    shelved: set[str] = set()
    rejected: set[str] = set()
    floor_parts: list = []
    events: list = []
    rng = np.random.default_rng([options.faults.random_seed, 1]) if options.faults else None
    t, period = 0.0, options.sleep.period
    next_report = CHUNK

    def finish() -> CellRun:
        threshold = float("nan")
        if cell.estimation is not None:
            threshold = float(getattr(cell.estimation, "jkl_threshold", float("nan")))
        accounting = account_for_parts(cell, plant_context, shelved, rejected)
        f_Q, refused = None, 0
        if cell.estimation is not None:
            from models.parts import PART_LIBRARY

            f_Q = tuple(float(v) for v in PART_LIBRARY["piston_rod"].f_Q)
            estimator = cell.estimation.estimator
            refused = estimator.calibrations_refused(estimator.GetMyContextFromRoot(context))
        return CellRun(cell.supervisor.get_state(sup_context), context.get_time(), accounting,
                       _options_dict(options), threshold, events, f_Q,
                       pile_redrops=int(getattr(cell.pile, "redrops", 0)),
                       floor_parts=floor_parts, calibrations_refused=refused)

    try:
        while t < max_time - 1e-9:
            t = min(t + period, max_time)
            simulator.AdvanceTo(t)
            cell.sleeper.update(context)
            if t + 1e-9 < next_report and t < max_time:
                continue
            next_report += CHUNK
            state = cell.supervisor.get_state(sup_context)
            _unload_feeder(cell, plant_context, state, shelved, rejected)
            retire_floor_parts(cell, context, t, floor_parts)
            if options.faults is not None:
                events += apply_runner_faults(cell, context, t, options.faults, rng, dt=CHUNK)
            if progress is not None:
                progress(t, state)
            if probe is not None:
                probe(t, cell, context)
            if state.end is not EndReason.RUNNING:
                break
    except Exception as error:
        # what the run did up to its last completed step (the simulator leaves the context
        # there when a step fails): its records and where every part is
        try:
            error.partial_run = finish()
        except Exception:  # noqa: BLE001 - the original error is the one to report
            pass
        raise
    if record and cell.meshcat_visualizer is not None and out is not None:
        cell.meshcat_visualizer.StopRecording()
        cell.meshcat_visualizer.PublishRecording()
        (Path(out) / "recording.html").write_text(meshcat.StaticHtml())
    return finish()


def _options_dict(options: CellOptions) -> dict:
    return {"mode": options.mode, "cycles": options.cycles,
            "pile": dataclasses.asdict(options.pile), "random_seed": options.random_seed,
            "user_parts_dir": options.user_parts_dir, "estimation": options.estimation}
