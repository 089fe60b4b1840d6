"""One campaign trial: a seeded cell run reduced to a plain, JSON-able dict.

``run_trial(experiment, seed, settings)`` is top level and picklable, so the same function
runs in a local process pool and as a Ray task.  It never raises: an exception becomes a
record with ``status = "error"`` and its text, a wall-time overrun ``status = "timeout"``.
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
import time
import traceback
from dataclasses import dataclass

EXPERIMENTS = ("unknown-objects", "bin-picking")
PLANNERS = ("matched-filter", "antipodal")
# paper Fig. 8: (a) identical metal parts, (b) mixed metal, (c) toys, (d) a mix of all
UNKNOWN_PILES = ("piston_rods", "mixed_metal", "toys", "mix")


class CampaignError(ValueError):
    """A campaign argument is out of range or of the wrong form."""


class TrialTimeout(RuntimeError):
    """The trial ran longer than its wall-time budget."""


@dataclass(frozen=True)
class TrialSettings:
    """What every trial of a campaign shares (the seed varies)."""

    n_parts: int = 6  # parts in the pile [-]
    picks: int | None = None  # successful picks to stop at; None: all parts (unknown), 1 (known)
    max_time: float = 90.0  # simulated-time budget of one trial [s]
    timeout_s: float = 900.0  # wall-time budget of one trial [s]
    planner: str = "matched-filter"  # one of PLANNERS
    faults: str = ""  # "name[=rate],..." (systems.faults.FaultConfig.parse)
    compliant_bins: bool = True  # CellOptions.compliant_bins
    # CellOptions.ring_meshes, recorded resolved: None becomes True with compliant bins (the
    # default since session 26), False with rigid ones (compliant_bins False, or set so in
    # cell_set); campaign.json files without it ran False
    ring_meshes: bool | None = None
    standby: bool | None = None  # CellOptions.standby (None: the mode's default)
    rearrangements: int | None = None  # CellOptions.rearrangements (None: its default)
    # CellOptions.max_lever in mm (unknown objects' outer grasps); None: its default, 0: off
    max_lever_mm: float | None = None
    sleep_wake: str = "radius"  # SleepConfig.wake: "radius" (default) or "proximity"
    # CellOptions overrides, FIELD=VALUE as benchmarks.cell's --set takes them
    # (diagrams.cell_overrides), applied last: e.g. ("jaw_pad_modulus=1e7",
    # "sleep.rest_time=0.1"); kept as text so campaign.json and --resume compare them
    cell_set: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.ring_meshes is None:
            object.__setattr__(self, "ring_meshes", self.bins_compliant())

    def bins_compliant(self) -> bool:
        """compliant_bins as the trials get it, after cell_set (a cell_set that does not
        parse is left to ``validate`` to report)."""
        from diagrams.cell_overrides import parse_overrides

        try:
            overrides = parse_overrides(list(self.cell_set))
        except (TypeError, ValueError):
            overrides = {}
        return bool(overrides.get("compliant_bins", self.compliant_bins))

    def validate(self) -> None:
        from diagrams.sleep import WAKE_RULES

        if not isinstance(self.ring_meshes, bool):
            raise CampaignError(f"ring_meshes must be None, True or False, got "
                                f"{self.ring_meshes!r}")
        if self.ring_meshes and not self.bins_compliant():
            raise CampaignError("ring_meshes needs compliant bins: against a rigid bin a "
                                "ring mesh touches with its convex hull at one point")

        if self.sleep_wake not in WAKE_RULES:
            raise CampaignError(f"sleep_wake must be one of {WAKE_RULES}, got "
                                f"{self.sleep_wake!r}")
        if self.planner not in PLANNERS:
            raise CampaignError(f"planner must be one of {PLANNERS}, got {self.planner!r}")
        if self.rearrangements is not None and not (
                isinstance(self.rearrangements, int) and self.rearrangements >= 0):
            raise CampaignError(f"rearrangements must be None or an int >= 0, got "
                                f"{self.rearrangements!r}")
        if self.max_lever_mm is not None and not (
                isinstance(self.max_lever_mm, int | float)
                and not isinstance(self.max_lever_mm, bool)
                and math.isfinite(self.max_lever_mm) and self.max_lever_mm >= 0):
            raise CampaignError(f"max_lever_mm must be None or a finite number >= 0 [mm], "
                                f"got {self.max_lever_mm!r}")
        if self.picks is not None and (not isinstance(self.picks, int) or self.picks < 1):
            raise CampaignError(f"picks must be an int >= 1 or None, got {self.picks!r}")
        for name in ("max_time", "timeout_s"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise CampaignError(f"{name} must be a finite number > 0 [s], got {v!r}")
        if self.faults:
            from systems.faults import FaultConfig

            FaultConfig.parse(self.faults)  # raises FaultConfigError naming the bad fault
        if not (isinstance(self.cell_set, tuple | list)
                and all(isinstance(item, str) for item in self.cell_set)):
            raise CampaignError(f"cell_set must be a tuple of FIELD=VALUE strings, got "
                                f"{self.cell_set!r}")
        if self.cell_set:
            from diagrams.cell_overrides import parse_overrides

            try:
                overrides = parse_overrides(list(self.cell_set))
            except ValueError as error:
                raise CampaignError(str(error)) from None
            if overrides.get("ring_meshes") and not self.bins_compliant():
                raise CampaignError("--set ring_meshes=true needs compliant bins: against a "
                                    "rigid bin a ring mesh touches with its convex hull at "
                                    "one point")


def pile_type_for(experiment: str, seed: int) -> str:
    """The pile of a trial: unknown objects cycle through the four piles of Fig. 8."""
    if experiment == "bin-picking":
        return "piston_rods"
    if experiment == "unknown-objects":
        return UNKNOWN_PILES[seed % len(UNKNOWN_PILES)]
    raise CampaignError(f"experiment must be one of {EXPERIMENTS}, got {experiment!r}")


def cell_options_for(experiment: str, seed: int, settings: TrialSettings):
    """CellOptions of one trial (every random source seeded from ``seed``)."""
    from diagrams.kinect import KinectConfig
    from diagrams.pile import PileConfig
    from diagrams.station import CellOptions

    known = experiment == "bin-picking"
    picks = settings.picks if settings.picks is not None else (1 if known else settings.n_parts)
    pile = PileConfig(pile_type=pile_type_for(experiment, seed), n_parts=settings.n_parts,
                      random_seed=seed)
    kwargs = {}
    names = {f.name for f in dataclasses.fields(CellOptions)}
    if settings.faults and "faults" in names:
        from systems.faults import FaultConfig

        kwargs["faults"] = FaultConfig.parse(settings.faults, random_seed=seed)
    if "planner" in names:
        kwargs["planner"] = settings.planner
    if "compliant_bins" in names:
        kwargs["compliant_bins"] = settings.compliant_bins
    if "ring_meshes" in names:
        kwargs["ring_meshes"] = settings.ring_meshes
    if "standby" in names:
        kwargs["standby"] = settings.standby
    if settings.rearrangements is not None:
        kwargs["rearrangements"] = settings.rearrangements
    if settings.sleep_wake != "radius" and "sleep" in names:
        from diagrams.sleep import SleepConfig

        kwargs["sleep"] = SleepConfig(wake=settings.sleep_wake)
    if settings.max_lever_mm is not None and "max_lever" in names:
        from diagrams.outer_grasp import max_lever_from_mm

        kwargs["max_lever"] = max_lever_from_mm(settings.max_lever_mm)
    if settings.cell_set:
        from diagrams.cell_overrides import parse_overrides

        # (the sleeper's fields start from the campaign's wake rule, not the default's)
        wake = [] if settings.sleep_wake == "radius" else [f"sleep.wake={settings.sleep_wake}"]
        kwargs.update(parse_overrides(wake + list(settings.cell_set)))
    return CellOptions(pile=pile, mode="known" if known else "unknown", cycles=picks,
                       kinect=dataclasses.replace(KinectConfig(), random_seed=seed),
                       random_seed=seed, **kwargs)


def _maxrss_mb() -> float | None:
    try:
        import resource
    except ImportError:  # not on POSIX
        return None
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / (1024.0 * 1024.0 if sys.platform == "darwin" else 1024.0)  # bytes / KiB


def _finite(x) -> float | None:
    return float(x) if x is not None and math.isfinite(x) else None


def _base(experiment: str, seed: int, settings: TrialSettings) -> dict:
    pile = None
    try:
        pile = pile_type_for(experiment, seed)
    except CampaignError:
        pass
    return {"experiment": experiment, "seed": int(seed), "pile_type": pile,
            "planner": settings.planner, "faults": settings.faults, "status": "ok",
            "error": "", "wall_s": 0.0, "cpu_s": 0.0, "sim_time": 0.0, "end": "", "attempts": 0,
            "successes": 0, "success": [], "failure": [], "cycle_s": [], "planner_ms": [],
            "angle_error_deg": [], "placement_error_mm": [], "placement_angle_error_deg": [],
            "destination": [], "also_delivered": [], "accounting": None, "fault_events": [],
            "faults_wired": None, "pile_redrops": 0, "floor_parts": [], "rearrangements": [],
            "calibrations_refused": 0}


def _fill(out: dict, run, experiment: str) -> None:
    # the rearrangements are not picks: listed on their own, left out of the attempts
    records = [r for r in run.state.records if r.kind == "pick"]
    out["rearrangements"] = [{"part": r.part, "failure": r.failure, "cycle_s": _finite(r.cycle_s)}
                             for r in run.state.records if r.kind == "rearrange"]
    out["sim_time"] = float(run.sim_time)
    end = run.state.end.value
    out["end"] = "time_budget" if end == "running" else end
    out["attempts"] = len(records)
    out["successes"] = sum(1 for r in records if r.success)
    out["success"] = [bool(r.success) for r in records]
    out["failure"] = [r.failure for r in records]
    out["destination"] = [r.destination for r in records]
    # the parts each attempt delivered into the drop bin with the one it held
    out["also_delivered"] = [list(r.also_delivered) for r in records]
    out["cycle_s"] = [_finite(r.cycle_s) for r in records]
    out["planner_ms"] = [_finite(r.planner_ms) for r in records]
    out["angle_error_deg"] = [_finite(r.angle_error_deg) for r in records]
    out["placement_error_mm"] = [_finite(r.placement_error_mm) for r in records]
    out["placement_angle_error_deg"] = [_finite(r.placement_angle_error_deg) for r in records]
    # known mode, per attempt (ground truth, diagnosis): the grasp in the jaws at the
    # estimate and the part against its target at the top of the place descent
    out["grasp_log"] = [{k: _finite(v) if isinstance(v, float) else list(v) for k, v in (
        ("angle_true_deg", r.angle_true_deg), ("p_GO_est_mm", r.p_GO_est_mm),
        ("p_GO_true_mm", r.p_GO_true_mm), ("preplace_offset_mm", r.preplace_offset_mm),
        ("preplace_yaw_error_deg", r.preplace_yaw_error_deg),
        ("transfer_drift_mm", r.transfer_drift_mm), ("switch_time_s", r.switch_time_s),
        ("fit_chi2", r.fit_chi2), ("load_kg", r.load_kg), ("load_offset_mm", r.load_offset_mm),
        ("load_tilt_deg", r.load_tilt_deg), ("lever_mm", r.lever_mm))}
        | {"estimate_gate": r.estimate_gate, "retreat": r.retreat} for r in records]
    out["accounting"] = run.accounting
    out["fault_events"] = list(getattr(run, "fault_events", []) or [])
    out["pile_redrops"] = int(getattr(run, "pile_redrops", 0))
    out["floor_parts"] = list(getattr(run, "floor_parts", []) or [])
    out["calibrations_refused"] = int(getattr(run, "calibrations_refused", 0))


def _fill_partial(out: dict, error: BaseException, experiment: str) -> None:
    """A trial stopped by ``error`` mid-run (``run_cell`` attaches the run up to its last
    completed step as ``error.partial_run``): where every part was then (``accounting``,
    counted in the campaign's parts), the simulated time, and its pick attempts so far
    under ``partial`` only: a stopped trial's attempts are not in the campaign's rates."""
    run = getattr(error, "partial_run", None)
    if run is None:
        return
    done = dict(out)  # filled as a finished trial's, then only its parts and time kept
    try:
        _fill(done, run, experiment)
    except Exception:  # noqa: BLE001 - keep the record as it is
        return
    out["accounting"] = done["accounting"]
    out["sim_time"] = done["sim_time"]
    out["floor_parts"] = done["floor_parts"]
    out["partial"] = {k: done[k] for k in ("attempts", "successes", "success", "failure",
                                           "cycle_s", "rearrangements")}


def run_trial(experiment: str, seed: int, settings: TrialSettings) -> dict:
    """Run one seeded trial and return its record (see the module docstring)."""
    out = _base(experiment, seed, settings)
    t0 = time.perf_counter()
    c0 = time.process_time()  # CPU of this process, all threads (vs wall: was it scheduled?)
    try:
        settings.validate()
        if settings.planner == "antipodal":
            from systems.planner.antipodal_system import (
                PlannerDependencyError,
                require_manipulation,
            )

            try:
                require_manipulation()
            except PlannerDependencyError as error:
                out.update(status="not_available", error=str(error))
                return out
        options = cell_options_for(experiment, seed, settings)
        out["faults_wired"] = (hasattr(options, "faults") if settings.faults else None)
        from diagrams.cell_run import run_cell

        def progress(t, state):
            if time.perf_counter() - t0 > settings.timeout_s:
                raise TrialTimeout(f"trial exceeded its wall-time budget of "
                                   f"{settings.timeout_s:.0f} s at sim t = {t:.1f} s")

        run = run_cell(options, None, max_time=settings.max_time, progress=progress,
                       record=False)
        _fill(out, run, experiment)
    except TrialTimeout as error:
        out.update(status="timeout", error=str(error))
        _fill_partial(out, error, experiment)
    except Exception as error:  # noqa: BLE001 - a trial's failure is data, never a crash
        out.update(status="error", error=f"{type(error).__name__}: {error}",
                   traceback=traceback.format_exc(limit=8))
        _fill_partial(out, error, experiment)
    finally:
        out["wall_s"] = time.perf_counter() - t0
        out["cpu_s"] = time.process_time() - c0
        out["pid"] = os.getpid()  # the worker process (replaced every few trials)
        out["maxrss_mb"] = _maxrss_mb()  # the worker's peak resident memory so far
    return out
