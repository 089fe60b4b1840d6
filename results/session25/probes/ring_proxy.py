"""Session 25 probe: what a rod lying on the compliant bin floor would cost if its contact
with the bin used one rigid mesh per ring (an n-gon annulus prism: 10-gon for the big end,
8-gon for the small end) instead of the ring's 10 + 8 box segments.  The segments keep
every other contact (jaws, other rods); the shaft box keeps its own bin contact.  Not the
cell: only a measurement of the polygons and the CPU per 2 ms step.

    python results/session25/probes/ring_proxy.py

Scene: 1 or 4 rigid rods lying side by side, head to tail, clear of each other and of the
walls, on the compliant floor; 0.3 s to settle, then 0.5 s timed; also how far the rods
then moved (a spin of 0.4 rad/s given to the first rod at 0.3 s shows the friction
torque's effect).
"""

import math
import tempfile
import time
from pathlib import Path

import numpy as np
from pydrake.geometry import (
    AddRigidHydroelasticProperties,
    CollisionFilterDeclaration,
    GeometrySet,
    Mesh,
    ProximityProperties,
)
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from diagrams.pile import add_parts, part_body
from diagrams.plant_config import cell_plant_config
from diagrams.ring_contact import ring_obj, rod_rings
from diagrams.station import make_bins_compliant, make_parts_rigid
from models.bins import add_bins, bin_interior_bounds
from models.parts import PART_LIBRARY
from models.specs import PISTON_ROD


def run(proxy: bool, n: int, spin: float, tmp: Path) -> str:
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(cell_plant_config(), builder)
    parser = Parser(plant)
    bins = add_bins(plant, parser)
    spec = PART_LIBRARY["piston_rod"]
    models = add_parts(plant, parser, [spec.name] * n, {spec.name: spec})
    bodies = [part_body(plant, m) for m in models]
    proxies = []
    if proxy:
        meshes = [ring_obj(tmp / f"ring{i}.obj", *ring) for i, ring in enumerate(rod_rings())]
        for body in bodies:
            for i, mesh in enumerate(meshes):
                props = ProximityProperties()
                props.AddProperty("material", "coulomb_friction", CoulombFriction(0.5, 0.5))
                props.AddProperty("material", "point_contact_stiffness", 2e5)
                props.AddProperty("material", "hunt_crossley_dissipation", 20.0)
                props.AddProperty("material", "relaxation_time", 0.004)
                AddRigidHydroelasticProperties(0.005, props)
                proxies.append(plant.RegisterCollisionGeometry(
                    body, RigidTransform(), Mesh(str(mesh)), f"ring_proxy_{i}", props))
    plant.Finalize()
    make_parts_rigid(plant, scene_graph, models)
    make_bins_compliant(plant, scene_graph)
    if proxy:
        bin_geoms = [g for m in (bins.bin, bins.drop_bin) for b in plant.GetBodyIndices(m)
                     for g in plant.GetCollisionGeometriesForBody(plant.get_body(b))]
        segments = [g for body in bodies for g in plant.GetCollisionGeometriesForBody(body)
                    if g not in proxies and "c18" not in
                    scene_graph.model_inspector().GetName(g)]
        rods = [g for body in bodies for g in plant.GetCollisionGeometriesForBody(body)]
        manager = scene_graph.collision_filter_manager()
        manager.Apply(CollisionFilterDeclaration()
                      .ExcludeBetween(GeometrySet(segments), GeometrySet(bin_geoms))
                      .ExcludeBetween(GeometrySet(proxies), GeometrySet(rods))
                      .ExcludeWithin(GeometrySet(proxies)))
    diagram = builder.Build()
    sim = Simulator(diagram)
    pc = plant.GetMyMutableContextFromRoot(sim.get_mutable_context())
    lo, hi = bin_interior_bounds()
    centre = 0.5 * (lo + hi)
    for i, body in enumerate(bodies):  # side by side, head to tail, clear of the walls
        flip = i % 2
        p = np.array([centre[0] + (0.048 if flip else -0.048), centre[1] - 0.066 + 0.044 * i,
                      lo[2] + PISTON_ROD.ring_thickness / 2 + 1e-4])
        plant.SetFreeBodyPose(pc, body, RigidTransform(RollPitchYaw(0, 0, math.pi * flip), p))
    sim.AdvanceTo(0.3)
    X0 = plant.EvalBodyPoseInWorld(pc, bodies[0])
    if spin:
        plant.SetFreeBodySpatialVelocity(pc, bodies[0], SpatialVelocity([0, 0, spin],
                                                                        [0, 0, 0]))
    res = plant.get_contact_results_output_port().Eval(pc)
    patches = res.num_hydroelastic_contacts()
    polygons = sum(res.hydroelastic_contact_info(k).contact_surface().num_faces()
                   for k in range(patches))
    c0 = time.process_time()
    sim.AdvanceTo(0.8)
    cpu_ms = 1e3 * (time.process_time() - c0) / 250
    X1 = plant.EvalBodyPoseInWorld(pc, bodies[0])
    yaw = RollPitchYaw(X1.rotation()).yaw_angle() - RollPitchYaw(X0.rotation()).yaw_angle()
    speed = max(np.linalg.norm(plant.EvalBodySpatialVelocityInWorld(pc, b).translational())
                for b in bodies)
    z = min(plant.EvalBodyPoseInWorld(pc, b).translation()[2] - lo[2] for b in bodies)
    return (f"{'ring meshes' if proxy else 'box segments'}, {n} rods, spin {spin}: "
            f"{patches} patches, {polygons} polygons at 0.3 s; {cpu_ms:.2f} ms CPU per 2 ms; "
            f"first rod turned {math.degrees(math.remainder(yaw, 2 * math.pi)):.3f} deg; "
            f"fastest rod then {1e3 * speed:.3f} mm/s; lowest origin {1e3 * z:.3f} mm up")


if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as d:
        for n, spin in ((1, 0.0), (4, 0.0), (1, 0.4)):
            for proxy in (False, True):
                print(run(proxy, n, spin, Path(d)), flush=True)
