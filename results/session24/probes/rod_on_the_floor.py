"""Session 24 probe: a rigid piston rod lying on the bin floor, compliant or rigid bins:
after a spin (0.4 rad/s) or a push (50 mm/s), how far it turns or slides in 0.5 s, its
speed then, and the CPU per 2 ms step.

    python results/session24/probes/rod_on_the_floor.py
"""

import math
import time

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from diagrams.pile import add_parts, part_body
from diagrams.plant_config import cell_plant_config
from diagrams.station import make_bins_compliant, make_parts_rigid
from models.bins import add_bins, bin_interior_bounds
from models.parts import PART_LIBRARY
from models.specs import PISTON_ROD


def run(compliant: bool, spin: float, push: float) -> str:
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(cell_plant_config(), builder)
    parser = Parser(plant)
    add_bins(plant, parser)
    spec = PART_LIBRARY["piston_rod"]
    (m,) = add_parts(plant, parser, [spec.name], {spec.name: spec})
    plant.Finalize()
    make_parts_rigid(plant, scene_graph, [m])
    if compliant:
        make_bins_compliant(plant, scene_graph)
    sim = Simulator(builder.Build())
    pc = plant.GetMyMutableContextFromRoot(sim.get_mutable_context())
    body = part_body(plant, m)
    lo, hi = bin_interior_bounds()
    centre = 0.5 * (lo + hi)
    p = np.array([centre[0] - 0.05, centre[1], lo[2] + PISTON_ROD.ring_thickness / 2 + 1e-4])
    plant.SetFreeBodyPose(pc, body, RigidTransform(RollPitchYaw(0, 0, 0.3), p))
    sim.AdvanceTo(0.3)
    X0 = plant.EvalBodyPoseInWorld(pc, body)
    plant.SetFreeBodySpatialVelocity(pc, body, SpatialVelocity([0, 0, spin], [push, 0, 0]))
    c0 = time.process_time()
    sim.AdvanceTo(0.8)
    cpu_ms = 1e3 * (time.process_time() - c0) / 250
    X1 = plant.EvalBodyPoseInWorld(pc, body)
    V = plant.EvalBodySpatialVelocityInWorld(pc, body)
    yaw = RollPitchYaw(X1.rotation()).yaw_angle() - RollPitchYaw(X0.rotation()).yaw_angle()
    return (f"{'compliant' if compliant else 'rigid'} bins, spin {spin} rad/s, push {push} "
            f"m/s: turned {math.degrees(math.remainder(yaw, 2 * math.pi)):.3f} deg, moved "
            f"{1e3 * np.linalg.norm(X1.translation() - X0.translation()):.3f} mm, speed then "
            f"{1e3 * np.linalg.norm(V.translational()):.3f} mm/s, "
            f"{abs(V.rotational()[2]):.4f} rad/s; {cpu_ms:.2f} ms CPU a step")


if __name__ == "__main__":
    for compliant in (True, False):
        for spin, push in ((0.0, 0.0), (0.4, 0.0), (0.0, 0.05)):
            print(run(compliant, spin, push), flush=True)
