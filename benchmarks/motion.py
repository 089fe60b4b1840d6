"""Motion benchmarks: ``python -m benchmarks.motion`` prints one JSON object.

Figures (all timings are wall-clock on whatever machine runs this; provisional on a
shared machine):
  * otg_update_us_median / _p99: the OtgController's periodic update (ruckig plan or
    sample, excitation, state write) inside a Simulator, over a seeded random target
    sequence with switches and excitation; wall clock, and thread CPU time (_cpu_), which
    excludes the time the shared machine's scheduler takes the core away.
  * ik_us_median: ``solve_ik_gripper`` over random reachable poses.
  * switch_latency_cycles: cycles from a new target on the input to the first output
    sample on the new trajectory (max over random switch instants).
  * tracking_rms_mrad (max over joints) / tracking_rms_mrad_per_joint: the plant's PD +
    inverse-dynamics feed-forward on the typical transfer with a 0.4 kg part in the hand;
    tracking_alternatives: PD alone, PD + gravity, InverseDynamicsController (with the
    rig's real-time factor, which includes the part's contact and the pneumatic gripper).
  * transfer_s: the typical bin-to-feeder transfer (above the bin after the depart, to
    above the feeder) at ``PrimitiveConfig.transfer_limit_scale`` (0.7) of the RX60's limits;
    transfer_excited_s with the cell's excitation
    (``excitation.estimation_excitation``: 1.5 / 2.0 / 2.5 Hz fitted into the plain
    transfer by the OTG), transfer_lengthening_pct, the amplitudes that fitted
    (excitation_amplitude_rad) and the data-matrix condition numbers of both.
  * primitive_durations_s: the typical pick-and-place cycle (home -> approach -> depart ->
    transfer -> place -> retreat) run back to back through the OTG, each target sent as
    soon as the previous one is reached (as the supervisor does), blended (the default
    ``PrimitiveConfig``) and rest-to-rest (``blend=False``, primitive_durations_rest_s);
    cycle_motion_s / cycle_motion_rest_s their sums; line_deviation_mm_max: the largest
    distance of G (FK of the OTG samples) from the straight line of the blended approach,
    place and the lifts (beyond a lift's top excluded: it is passed moving up).
"""

import argparse
import json
import time
from dataclasses import dataclass, replace

import numpy as np
from pydrake.systems.analysis import Simulator

from models.specs import LAYOUT, RX60
from systems.motion.arm_control import ArmControlConfig
from systems.motion.excitation import estimation_excitation
from systems.motion.excitation_quality import data_matrix_condition
from systems.motion.ik import solve_ik_gripper
from systems.motion.kinematics import fk_gripper
from systems.motion.otg import OtgController
from systems.motion.otg_core import JointTarget, MotionLimits, OtgPlanner, OtgState
from systems.motion.primitives import (
    PrimitiveConfig,
    approach,
    depart,
    gripper_pose,
    place,
    retreat,
    transfer,
)
from systems.motion.tracking_rig import build_tracking_rig, init_rig_context, tracking_errors

Q_HOME = np.array([0.0, 0.3, 1.5, 0.0, 1.3, 0.0])


@dataclass
class MotionBenchmarkConfig:
    """Benchmark settings (YAML-loadable with ``yaml_load_typed``)."""

    random_seed: int = 20140601  # seeds every random draw below
    n_ik: int = 2000  # IK solves timed
    otg_sim_time: float = 4.0  # simulated time of the timed OTG run [s]
    n_switch_trials: int = 20  # random switch instants for the latency
    payload_mass: float = 0.4  # part in the hand for the tracking run [kg]
    pick_surface_z: float = LAYOUT.bin_floor_top_z + 0.03  # typical pick surface [m]
    d_a: float = 0.02  # typical approach depth [m]
    place_height: float = 0.02  # G above the feeder top at release [m]


def typical_cycle(cfg: MotionBenchmarkConfig | None = None,
                  pcfg: PrimitiveConfig | None = None):
    """Primitives of a typical pick at the bin centre and place at the feeder."""
    cfg = MotionBenchmarkConfig() if cfg is None else cfg
    pcfg = PrimitiveConfig() if pcfg is None else pcfg
    X_pick = gripper_pose((*LAYOUT.bin_center_xy, cfg.pick_surface_z), 0.0)
    X_place = gripper_pose(np.array(LAYOUT.feeder_xyz) + [0, 0, cfg.place_height],
                           LAYOUT.feeder_yaw)
    pre, line = approach(X_pick, cfg.d_a, Q_HOME, pcfg)
    up = depart(line.waypoints[-1].X_WG, line.q_end, pcfg)
    tr = transfer(X_place, up.q_end, None, pcfg)
    down = place(X_place, tr.q_end, pcfg, tr.speed_end)
    back = retreat(X_place, down.q_end, pcfg)
    return {"approach_joint": pre, "approach": line, "depart": up, "transfer": tr,
            "place": down, "retreat": back}


ORDER = ("approach_joint", "approach", "depart", "transfer", "place", "retreat")


def run_chain(planner, q0, primitives):
    """The primitives' targets back to back; (samples (n, 18), primitive name per sample)."""
    s, rows, names, seq = OtgState.hold(q0), [], [], 0
    for prim in primitives:
        targets = prim.targets(seq)
        seq += len(targets)
        i = 0
        while i < len(targets):
            s = planner.step(s, targets[i])
            if s.last_target_rejected:
                raise RuntimeError(f"{prim.name}: target refused: {s.message}")
            rows.append(np.r_[s.p, s.v, s.a])
            names.append(prim.name)
            if s.reached and s.seq_accepted == targets[i].seq:
                i += 1
    return np.array(rows), np.array(names)


def line_deviation(cycle, H, names) -> float:
    """Largest distance [m] of G from the straight lines of the cycle's line primitives."""
    worst = 0.0
    for name in ("approach", "depart", "place", "retreat"):
        path = cycle[name].waypoints[-1].path
        if path is None:  # rest-to-rest pieces
            continue
        p0, p1 = fk_gripper(path.q[0])[:3, 3], fk_gripper(path.q[-1])[:3, 3]
        d = p1 - p0
        for q in H[names == name, :6]:
            p = fk_gripper(q)[:3, 3]
            u = (p - p0) @ d / (d @ d)
            if u <= 1.0:
                worst = max(worst, float(np.linalg.norm(p - p0 - max(u, 0.0) * d)))
    return worst


def _run(planner, q0, targets):
    s, rows, i = OtgState.hold(q0), [], 0
    while True:
        s = planner.step(s, targets[i])
        if s.last_target_rejected:
            raise RuntimeError(f"target {targets[i].seq} refused: {s.message}")
        rows.append(np.r_[s.p, s.v, s.a])
        if s.reached and s.seq_accepted == targets[i].seq:
            if i == len(targets) - 1:
                return np.array(rows)
            i += 1


class _TimedOtg(OtgController):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.samples: list[float] = []
        self.cpu_samples: list[float] = []

    def _update(self, context, state):
        c0, t0 = time.thread_time(), time.perf_counter()
        super()._update(context, state)
        self.samples.append(time.perf_counter() - t0)
        self.cpu_samples.append(time.thread_time() - c0)


def bench_otg(cfg, limits, rng):
    otg = _TimedOtg(limits, q0=Q_HOME)
    ctx = otg.CreateDefaultContext()
    sim = Simulator(otg, ctx)
    exc = estimation_excitation()
    span = limits.q_upper - limits.q_lower
    t, seq = 0.0, 0
    while t < cfg.otg_sim_time:
        q = rng.uniform(limits.q_lower + 0.25 * span, limits.q_upper - 0.25 * span)
        target = JointTarget.position(q, seq, excitation=exc if seq % 3 == 1 else None)
        otg.get_target_input_port().FixValue(ctx, target)
        t += float(rng.uniform(0.05, 0.6))
        sim.AdvanceTo(t)
        seq += 1
    us = np.array(otg.samples) * 1e6
    cpu = np.array(otg.cpu_samples) * 1e6
    return (float(np.median(us)), float(np.percentile(us, 99)), len(us),
            float(np.median(cpu)), float(np.percentile(cpu, 99)))


def bench_ik(cfg, rng):
    qs = rng.uniform(RX60.q_lower_array, RX60.q_upper_array, (cfg.n_ik, 6))
    poses = [fk_gripper(q) for q in qs]
    times = []
    for X, q in zip(poses, qs):
        t0 = time.perf_counter()
        res = solve_ik_gripper(X, q)
        times.append(time.perf_counter() - t0)
        assert res.ok
    return float(np.median(times) * 1e6)


def bench_switch_latency(cfg, limits, rng):
    """Cycles until the OtgController's output follows a target switched at random."""
    worst = 0
    span = limits.q_upper - limits.q_lower
    for _ in range(cfg.n_switch_trials):
        q_a = rng.uniform(limits.q_lower + 0.2 * span, limits.q_upper - 0.2 * span)
        q_b = rng.uniform(limits.q_lower + 0.2 * span, limits.q_upper - 0.2 * span)
        k_switch = int(rng.integers(10, 200))
        otg = OtgController(limits, q0=Q_HOME)
        ctx = otg.CreateDefaultContext()
        sim = Simulator(otg, ctx)
        otg.get_target_input_port().FixValue(ctx, JointTarget.position(q_a, 0))
        sim.AdvanceTo((k_switch - 0.5) * otg.dt)  # mid-cycle: no event-time rounding
        s_new = s_old = otg.get_otg_state(ctx)
        ref = OtgPlanner(limits, otg.dt)
        otg.get_target_input_port().FixValue(ctx, JointTarget.position(q_b, 1))
        for n in range(1, 6):
            s_new = ref.step(s_new, JointTarget.position(q_b, 1))
            s_old = ref.step(s_old, JointTarget.position(q_a, 0))
            sim.AdvanceTo((k_switch + n - 0.5) * otg.dt)
            # compare the whole sample: a jerk-limited switch changes p by only ~j dt^3 / 6
            # in the first cycle, but a by up to j dt
            x = np.r_[otg.q_desired_port.Eval(ctx), otg.v_desired_port.Eval(ctx),
                      otg.a_desired_port.Eval(ctx)]
            x_new, x_old = np.r_[s_new.p, s_new.v, s_new.a], np.r_[s_old.p, s_old.v, s_old.a]
            if np.abs(x - x_new).max() <= 1e-12 and np.abs(x - x_old).max() > 1e-6:
                break
        worst = max(worst, n)
    return worst


def bench_tracking(cfg, q_from, q_to, arm_cfg=None):
    rig = build_tracking_rig(cfg.payload_mass, arm_cfg, q_from)
    ctx = init_rig_context(rig, q_from)
    otg_ctx = rig.arm.otg.GetMyMutableContextFromRoot(ctx)
    rig.arm.target_input.FixValue(otg_ctx, JointTarget.position(q_to, 0))
    duration = rig.arm.otg.planner.plan(np.r_[q_from, np.zeros(12)],
                                        JointTarget.position(q_to, 0))[0].duration
    sim = Simulator(rig.diagram, ctx)
    sim.Initialize()
    t0 = time.perf_counter()
    sim.AdvanceTo(duration + 0.2)
    wall = time.perf_counter() - t0
    e = tracking_errors(rig, ctx)
    rms = np.sqrt(np.mean(e**2, axis=0)) * 1e3
    return rms, float(np.abs(e).max() * 1e3), (duration + 0.2) / wall


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=MotionBenchmarkConfig.random_seed)
    args = ap.parse_args(argv)
    cfg = MotionBenchmarkConfig(random_seed=args.seed)
    rng = np.random.default_rng(cfg.random_seed)
    limits = MotionLimits.from_spec()
    planner = OtgPlanner(limits)
    cycle = typical_cycle(cfg)
    q_start, q_end = cycle["depart"].q_end, cycle["transfer"].q_end
    plain = _run(planner, q_start, cycle["transfer"].targets(0))
    exc = estimation_excitation()
    excited_target = replace(cycle["transfer"].targets(0)[0], excitation=exc)
    excited = _run(planner, q_start, [excited_target])
    fitted = planner.excitation_of(np.r_[q_start, np.zeros(12)], excited_target)
    H, names = run_chain(planner, Q_HOME, [cycle[k] for k in ORDER])
    rest = typical_cycle(cfg, PrimitiveConfig(blend=False))
    H_rest, names_rest = run_chain(planner, Q_HOME, [rest[k] for k in ORDER])
    durations = {k: round(float(np.sum(names == k)) * planner.dt, 3) for k in ORDER}
    durations_rest = {k: round(float(np.sum(names_rest == k)) * planner.dt, 3) for k in ORDER}
    med, p99, n_updates, cpu_med, cpu_p99 = bench_otg(cfg, limits, rng)
    rms, max_err, rtf = bench_tracking(cfg, q_start, q_end)
    tracking_alternatives = {}
    for name, arm_cfg in (("pd_only", ArmControlConfig(feedforward="none")),
                          ("pd_gravity", ArmControlConfig(feedforward="gravity")),
                          ("idc", ArmControlConfig(tracking="idc"))):
        r, _, f = bench_tracking(cfg, q_start, q_end, arm_cfg)
        tracking_alternatives[name] = {"rms_mrad_max_joint": round(float(r.max()), 4),
                                       "realtime_factor": round(f, 2)}
    out = {
        "otg_update_us_median": round(med, 1),
        "otg_update_us_p99": round(p99, 1),
        "otg_updates_timed": n_updates,
        "otg_update_cpu_us_median": round(cpu_med, 1),
        "otg_update_cpu_us_p99": round(cpu_p99, 1),
        "ik_us_median": round(bench_ik(cfg, rng), 1),
        "switch_latency_cycles": bench_switch_latency(cfg, limits, rng),
        "tracking_rms_mrad": round(float(rms.max()), 4),
        "tracking_rms_mrad_per_joint": [round(float(x), 4) for x in rms],
        "tracking_max_mrad": round(max_err, 4),
        "tracking_rig_realtime_factor": round(rtf, 2),
        "tracking_alternatives": tracking_alternatives,
        "transfer_s": round(len(plain) * planner.dt, 3),
        "transfer_excited_s": round(len(excited) * planner.dt, 3),
        "transfer_lengthening_pct": round(100.0 * (len(excited) - len(plain)) / len(plain), 1),
        "excitation_amplitude_rad": [round(a, 4) for a in fitted.amplitude],
        "excitation_amplitude_max_rad": [round(a, 4) for a in exc.amplitude],
        "excitation_frequency_hz": list(exc.frequency),
        "cond_data_matrix_transfer": round(data_matrix_condition(
            plain[:, :6], plain[:, 6:12], plain[:, 12:]), 1),
        "cond_data_matrix_excited": round(data_matrix_condition(
            excited[:, :6], excited[:, 6:12], excited[:, 12:]), 1),
        "primitive_durations_s": durations,
        "primitive_durations_rest_s": durations_rest,
        "cycle_motion_s": round(len(H) * planner.dt, 3),
        "cycle_motion_rest_s": round(len(H_rest) * planner.dt, 3),
        "line_deviation_mm_max": round(1e3 * line_deviation(cycle, H, names), 5),
        "machine_note": "2 shared cores, timings provisional",
        "random_seed": cfg.random_seed,
    }
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
