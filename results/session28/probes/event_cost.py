"""Session 28 probe: the CPU of each Python system's periodic callback, inputs pulled inside it
included (so what a callback's input evaluation computes upstream, e.g. the sensor frame's
kinematics, counts for the first callback that pulls it), in the benchmark's cell of one mode
from T0 to T1, against the whole steps' CPU.

    PYTHONPATH=. python results/session28/probes/event_cost.py known 0.3 0.9
"""

import collections
import importlib
import sys
import time

CALLBACKS = [
    ("systems.kinect.averaging", "FrameAverager", "_tick"),
    ("systems.kinect.noise", "KinectNoise", "_advance"),
    ("systems.supervisor.cell_supervisor", "CellSupervisor", "_update"),
    ("systems.supervisor.grasp_clue", "GraspClue", "_update"),
    ("systems.planner.planner_system", "RequestDrivenPlanner", "_on_step"),
    ("systems.gripper.pneumatic", "PneumaticGripper", "_update"),
    ("systems.sensors.ft_sensor", "ForceTorqueSensor", "_update"),
    ("systems.sensors.imu", "ImuNoise", "_update"),
    ("systems.sensors.encoder_kf", "EncoderKalmanFilter", "_update"),
    ("systems.motion.otg", "OtgController", "_update"),
    ("systems.motion.gripper_driver", "GripperDriver", "_update"),
    ("systems.inertial.skld_system", "SkldSwitch", "_update"),
    ("systems.inertial.estimator_system", "InertialParameterEstimator", "_update"),
]
spent = collections.Counter()
calls = collections.Counter()
state = {"on": False, "depth": 0}


def wrap(name, fn):
    def timed(self, *args):
        if not state["on"] or state["depth"]:
            return fn(self, *args)
        state["depth"] += 1
        c0 = time.process_time()
        try:
            return fn(self, *args)
        finally:
            spent[name] += time.process_time() - c0
            calls[name] += 1
            state["depth"] -= 1
    return timed


for module, cls, method in CALLBACKS:
    klass = getattr(importlib.import_module(module), cls)
    setattr(klass, method, wrap(f"{cls}.{method}", getattr(klass, method)))

from benchmarks.cell import mode_options  # noqa: E402
from diagrams.cell_run import run_cell  # noqa: E402


def main(mode: str, t0: float, t1: float) -> None:
    mark = {}

    def probe(t, cell, context):
        if t >= t0 - 1e-9 and "cpu" not in mark:
            state["on"] = True
            mark["cpu"], mark["t"] = time.process_time(), t

    result = run_cell(mode_options(mode, 4, 2, 0), None, max_time=t1, record=False, probe=probe)
    total = time.process_time() - mark["cpu"]
    steps = round((result.sim_time - mark["t"]) / 0.002)
    print(f"{mode} {mark['t']:.1f}-{result.sim_time:.1f} s: {1e3 * total / steps:.3f} ms CPU a "
          f"step; Python callbacks (inputs they pull included):")
    for name, s in spent.most_common():
        print(f"  {1e3 * s / steps:6.3f} ms a step  {calls[name] / steps:4.2f} calls  {name}")
    rest = total - sum(spent.values())
    print(f"  {1e3 * rest / steps:6.3f} ms a step  the rest (plant, C++ systems, dispatch)")


if __name__ == "__main__":
    main(sys.argv[1], float(sys.argv[2]), float(sys.argv[3]))
