"""Session 25 probe: what 1-4 rigid piston rods lying on the compliant bin floor cost per
2 ms of simulated time, the cell's discrete SAP plant against a continuous plant integrated
by CENIC in fixed 2 ms steps (session 22 measured the held rod: SAP 2.22 ms, CENIC 0.69).
The rods lie side by side, 0.3 s to settle, then 0.5 s timed.

    python results/session25/probes/rods_cenic.py
"""

import time

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder

from diagrams.pile import add_parts, part_body
from diagrams.plant_config import cell_plant_config
from diagrams.station import make_bins_compliant, make_parts_rigid
from models.bins import add_bins, bin_interior_bounds
from models.parts import PART_LIBRARY
from models.specs import PISTON_ROD


def run(kind: str, n: int) -> str:
    builder = DiagramBuilder()
    config = cell_plant_config()
    if kind == "cenic":
        config.time_step = 0.0
    plant, scene_graph = AddMultibodyPlant(config, builder)
    parser = Parser(plant)
    add_bins(plant, parser)
    spec = PART_LIBRARY["piston_rod"]
    models = add_parts(plant, parser, [spec.name] * n, {spec.name: spec})
    plant.Finalize()
    make_parts_rigid(plant, scene_graph, models)
    make_bins_compliant(plant, scene_graph)
    sim = Simulator(builder.Build())
    if kind == "cenic":
        ApplySimulatorConfig(SimulatorConfig(integration_scheme="cenic", max_step_size=0.002,
                                             use_error_control=False), sim)
    pc = plant.GetMyMutableContextFromRoot(sim.get_mutable_context())
    lo, hi = bin_interior_bounds()
    centre = 0.5 * (lo + hi)
    bodies = [part_body(plant, m) for m in models]
    for i, body in enumerate(bodies):
        p = np.array([centre[0] - 0.06, centre[1] - 0.09 + 0.06 * i,
                      lo[2] + PISTON_ROD.ring_thickness / 2 + 1e-4])
        plant.SetFreeBodyPose(pc, body, RigidTransform(RollPitchYaw(0, 0, 0.2 * i), p))
    sim.AdvanceTo(0.3)
    c0 = time.process_time()
    sim.AdvanceTo(0.8)
    cpu_ms = 1e3 * (time.process_time() - c0) / 250
    speed = max(np.linalg.norm(plant.EvalBodySpatialVelocityInWorld(pc, b).translational())
                for b in bodies)
    z = min(plant.EvalBodyPoseInWorld(pc, b).translation()[2] - lo[2] for b in bodies)
    return (f"{kind:5s} {n} rods: {cpu_ms:6.2f} ms CPU per 2 ms, fastest rod then "
            f"{1e3 * speed:.3f} mm/s, lowest origin {1e3 * z:.3f} mm above the floor")


if __name__ == "__main__":
    for n in (1, 4):
        for kind in ("sap", "cenic"):
            print(run(kind, n), flush=True)
