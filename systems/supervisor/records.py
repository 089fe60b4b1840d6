"""What the cell supervisor logs: phases, pick attempts and their totals.

Plain dataclasses so that a run's log can be written to ``summary.json`` and read back
by the campaign runner without Drake.  Times are simulated seconds unless named ``_ms``
(wall-clock milliseconds of a computation).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field


@dataclass
class PhaseRecord:
    """One phase of the cycle of paper Fig. 6 (a bar of the Gantt chart)."""

    name: str  # e.g. "acquire", "plan", "approach", "grasp", "transfer", "place"
    t_start: float  # [s]
    t_end: float  # [s]
    resource: str = "robot"  # "robot" or "vision": which lane of the timeline

    @property
    def duration(self) -> float:
        return self.t_end - self.t_start


@dataclass
class CycleRecord:
    """One pick attempt: from the start of its approach to the next attempt's start."""

    index: int
    # "pick", or "rearrange": an outer grasp that lifts a part and releases it back in the
    # bin elsewhere because no inner grasp was valid (SupervisorConfig.max_rearrangements);
    # not a pick (never a success), left out of the pick totals
    kind: str = "pick"
    part: str = ""  # name of the part the gripper closed on ("" if none)
    success: bool = False
    retries: int = 0  # attempts before this one that failed for the same pick
    failure: str = ""  # "" on success, else the detected cause
    t_start: float = 0.0  # [s]
    t_end: float = 0.0  # [s]
    dead_time_s: float = 0.0  # robot idle waiting for vision [s]
    planner_ms: float = 0.0  # measured wall-clock time of Algorithm 1 [ms]
    planner_cpu_ms: float = math.nan  # its CPU time (independent of the machine's load) [ms]
    grasp: str = "outer"  # "outer" or "inner"
    d_a: float = math.nan  # approach depth of the planned pose [m]
    switch_time_s: float = math.nan  # transfer start to the SKLD switch [s]
    angle_est_deg: float = math.nan  # estimated grasp angle about the approach axis
    angle_true_deg: float = math.nan  # the true one, from the simulation
    angle_error_deg: float = math.nan  # wrapped |est - true| (mod the part's symmetry)
    # InertialPose's status of the pose placed with ("UNIQUE", "RESOLVED_BY_IMAGE": the
    # depth-image clue decided, "AMBIGUOUS"; "" if none was used)
    pose_status: str = ""
    fit_chi2: float = math.nan  # that pose's model-fit chi^2 (PoseResult.fit_chi2)
    # how the estimate was taken: "passed" (the switch and its gate), "transfer_end" (the
    # transfer ended first: placed with the last estimate), "" (none)
    estimate_gate: str = ""
    # the retreat after the release: "" as planned (inner grasps along the jaws' axis),
    # "vertical" or "none" where the planned line was unreachable
    retreat: str = ""
    # diagnosis (SupervisorConfig.angle_trace_period): (t - transfer start [s], angle
    # error [deg], fit chi^2, J_KL) during the transfer
    angle_trace: list = field(default_factory=list)
    # how far the part turned / moved in the jaws between the estimate and the release
    # (ground truth): placement errors that the estimate cannot explain
    grasp_drift_deg: float = math.nan
    grasp_drift_mm: float = math.nan
    # the same at the top of the place descent, before the part can touch the feeder (the
    # transfer's share of the drift; the rest is the feeder turning the part in the jaws),
    # and where the part then is against its target: the x-y offset of its origin and its
    # yaw error (ground truth, known mode: what the feeder's lead-ins have to absorb)
    transfer_drift_deg: float = math.nan
    transfer_drift_mm: float = math.nan
    preplace_offset_mm: float = math.nan
    preplace_yaw_error_deg: float = math.nan
    # the part's origin (the piston rod: the big bore's centre) in G at the estimate [mm],
    # estimated and true (ground truth, log): how far the grasp left the bore off the jaws
    p_GO_est_mm: tuple[float, ...] = ()
    p_GO_true_mm: tuple[float, ...] = ()
    # what hung from the jaws at the depart's end, from the F/T (``logic.held_load``): its
    # mass and its centre of mass's horizontal offset from G
    load_kg: float = math.nan
    load_offset_mm: float = math.nan
    load_tilt_deg: float = math.nan  # that load's angle to the vertical (logic.load_tilt)
    # the planned pose's lever (outer grasps, GraspPose.lever): G to the centroid of the
    # object's visible top along G_y [mm]
    lever_mm: float = math.nan
    # other parts that moved with G through the transfer to the drop bin (ground truth:
    # lifted together or hooked on the held one), and those of them that lie in the drop
    # bin at the attempt's end (delivered with it; not attempts of their own)
    carried_with: tuple[str, ...] = ()
    also_delivered: tuple[str, ...] = ()
    placement_error_mm: float = math.nan  # final part position vs its target
    placement_angle_error_deg: float = math.nan
    destination: str = ""  # "feeder", "drop_bin", "bin", "lost"
    phases: list[PhaseRecord] = field(default_factory=list)
    jkl_trace: list[tuple[float, float]] = field(default_factory=list)  # (t [s], J_KL)
    # (t [s], m, I1, I2, I3, and their std) of the estimate, logged with J_KL
    features_trace: list[tuple[float, ...]] = field(default_factory=list)

    @property
    def cycle_s(self) -> float:
        return self.t_end - self.t_start

    def to_json(self) -> dict:
        d = asdict(self)
        d["cycle_s"] = self.cycle_s
        return _finite_or_none(d)


def _finite_or_none(obj):
    """JSON has no NaN: write missing numbers as null, never as a silent NaN."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite_or_none(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_finite_or_none(v) for v in obj]
    return obj


def _median(values: list[float]) -> float:
    vals = sorted(v for v in values if v is not None and math.isfinite(v))
    if not vals:
        return math.nan
    n = len(vals)
    return vals[n // 2] if n % 2 else 0.5 * (vals[n // 2 - 1] + vals[n // 2])


def summarize(cycles: list[CycleRecord], sim_time_s: float) -> dict:
    """Totals over a run: picks, successes, cycle times, picks per hour (the pick
    attempts; rearrangements are counted on their own, their waits in the dead time)."""
    everything, cycles = cycles, [c for c in cycles if c.kind == "pick"]
    successes = [c for c in cycles if c.success]
    cycle_times = [c.cycle_s for c in successes]
    mean_cycle = sum(cycle_times) / len(cycle_times) if cycle_times else math.nan
    angle_errors = [c.angle_error_deg for c in successes if math.isfinite(c.angle_error_deg)]
    return _finite_or_none(
        {
            "attempts": len(cycles),
            "picks": len(successes),
            "successes": len(successes),
            "success_rate": len(successes) / len(cycles) if cycles else math.nan,
            "retries": sum(1 for c in cycles if not c.success),
            "mean_cycle_s": mean_cycle,
            "median_cycle_s": _median(cycle_times),
            "picks_per_hour": 3600.0 / mean_cycle if cycle_times else 0.0,
            "rearrangements": len(everything) - len(cycles),
            # parts delivered into the drop bin along with a held one (not attempts)
            "parts_delivered_along": sum(len(c.also_delivered) for c in successes),
            "dead_time_s_total": sum(c.dead_time_s for c in everything),
            "dead_time_s_median": _median([c.dead_time_s for c in cycles]),
            "angle_error_deg_mean": (
                sum(angle_errors) / len(angle_errors) if angle_errors else math.nan
            ),
            "placement_error_mm_median": _median([c.placement_error_mm for c in successes]),
            "switch_time_s_median": _median([c.switch_time_s for c in successes]),
            "planner_ms_median": _median([c.planner_ms for c in cycles]),
            "sim_time_s": sim_time_s,
            "failures": _count(c.failure for c in cycles if c.failure),
        }
    )


def _count(items) -> dict[str, int]:
    out: dict[str, int] = {}
    for it in items:
        out[it] = out.get(it, 0) + 1
    return out
