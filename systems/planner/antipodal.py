"""Baseline: the point-cloud antipodal grasp sampler of the MIT Robotic Manipulation course
(PyPI ``manipulation``, ``manipulation.clutter``), run on our gripper for comparison.

``GenerateAntipodalGraspCandidate`` / ``GraspCandidateCost`` are called unchanged.  They
need a free-floating body named "body" in a frame like the Schunk WSG-50's (x = closing
axis, y = approach direction towards the fingertips) and hard-code WSG-50 constants: the
finger region crop x in [-0.05, 0.05], y in [0.1, 0.1125], z in [-0.00625, 0.00625] and the
sample offset p_GS_G = [0.044, 0.10625, 0] [m].  Geometry matching (``GEOMETRY_NOTES``):
our gripper's boxes (specs.GRIPPER: palm, two jaws at the maximum opening, the F/T sensor
cylinder) are built as one rigid body "body" whose frame B has B_x = G_x (jaw axis),
B_y = G_z (approach) and its origin 0.1125 m behind the jaw tips, so the WSG finger-region
band y in [0.1, 0.1125] is the last 12.5 mm of our jaws.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import SceneGraph
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.perception import BaseField, Fields, PointCloud
from pydrake.systems.framework import DiagramBuilder

from models.specs import FT_SENSOR, GRIPPER, GripperSpec

TIP_Y = 0.1125  # WSG-50 finger-region far edge in the body frame [m]
# The finger region hard-coded in GraspCandidateCost (crop_min, crop_max) [m]: a candidate
# is only counted as a grasp if some cloud point lies in it (the package's cost is finite
# for an empty gripper too).
WSG_CROP_MIN = np.array([-0.05, 0.1, -0.00625])
WSG_CROP_MAX = np.array([0.05, 0.1125, 0.00625])
GEOMETRY_NOTES = (
    "antipodal baseline: manipulation.clutter.GenerateAntipodalGraspCandidate / "
    "GraspCandidateCost called unchanged on a free-floating rigid copy of our gripper "
    "(specs.GRIPPER palm 80x60x80 mm, jaws 12 x jaw_y x 60 mm held at the 65 mm maximum "
    "opening, F/T sensor cylinder), as body 'body' in the WSG-50 frame convention (x = jaw "
    "axis, y = approach) with the jaw tips at y = 0.1125 m, so the package's hard-coded "
    "WSG-50 finger region (x +-50 mm, y 100..112.5 mm, z +-6.25 mm) is the last 12.5 mm of "
    "our jaws; mismatches kept as the package has them: the region is 100 mm wide (our "
    "opening 65 mm: points between 32.5 and 44.5 mm lie inside our jaws and make the "
    "candidate collide, 44.5..50 mm are counted in the cost) and +-6.25 mm thick (our jaws "
    "are jaw_y wide); the sample offset 44 mm puts the sampled point inside our jaw before "
    "the package re-centres the gripper on the points between the fingers.")


def _box(name, size, xyz, rpy=(0.0, 0.0, 0.0)):
    pose = " ".join(f"{v:.6f}" for v in (*xyz, *rpy))
    geom = f"<box><size>{size[0]} {size[1]} {size[2]}</size></box>"
    return (f"<collision name='{name}'><pose>{pose}</pose><geometry>{geom}</geometry>"
            f"</collision><visual name='{name}_v'><pose>{pose}</pose><geometry>{geom}"
            f"</geometry></visual>")


def gripper_body_sdf(gripper: GripperSpec = GRIPPER) -> str:
    """SDF of the free-floating rigid gripper copy "body" (frame B, see module docstring)."""
    jx, jy, jz = gripper.jaw_size
    px, py, pz = gripper.palm_size
    jaw_c = gripper.opening_max / 2 + jx / 2
    parts = [_box("jaw_left", (jx, jz, jy), (-jaw_c, TIP_Y - jz / 2, 0.0)),
             _box("jaw_right", (jx, jz, jy), (jaw_c, TIP_Y - jz / 2, 0.0)),
             _box("palm", (px, pz, py), (0.0, TIP_Y - jz - pz / 2, 0.0))]
    ft_y = TIP_Y - jz - pz - FT_SENSOR.thickness / 2
    parts.append(
        f"<collision name='ft'><pose>0 {ft_y:.6f} 0 1.5707963 0 0</pose><geometry><cylinder>"
        f"<radius>{FT_SENSOR.diameter / 2}</radius><length>{FT_SENSOR.thickness}</length>"
        f"</cylinder></geometry></collision>")
    mass = gripper.palm_mass + 2 * gripper.jaw_mass
    return (f"<?xml version='1.0'?><sdf version='1.7'><model name='antipodal_gripper'>"
            f"<link name='body'><inertial><mass>{mass}</mass><inertia><ixx>0.002</ixx>"
            f"<iyy>0.002</iyy><izz>0.002</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>"
            f"</inertial>{''.join(parts)}</link></model></sdf>")


# Frame B of the copy relative to our gripper frame G (jaw-tip centre, z = approach).
R_GB = RotationMatrix(np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]))
X_GB = RigidTransform(R_GB, [0.0, 0.0, -TIP_Y])


@dataclass
class AntipodalScene:
    diagram: object
    context: object
    plant: object


def build_scene(add_obstacles=None, gripper: GripperSpec = GRIPPER) -> AntipodalScene:
    """Plant + SceneGraph with the free gripper copy and the obstacles (e.g. the bin) that
    are not in the point cloud, as ``GraspCandidateCost`` expects."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    assert isinstance(scene_graph, SceneGraph)
    Parser(plant).AddModelsFromString(gripper_body_sdf(gripper), "sdf")
    if add_obstacles is not None:
        add_obstacles(plant, Parser(plant))
    plant.Finalize()
    diagram = builder.Build()
    return AntipodalScene(diagram, diagram.CreateDefaultContext(), plant)


def depth_to_cloud(depth: np.ndarray, intrinsics, X_WC: RigidTransform, lo_W, hi_W,
                   voxel: float = 0.005) -> PointCloud:
    """World point cloud with normals (the course's preprocessing): back-project valid
    pixels, crop to [lo_W, hi_W], voxel down-sample, estimate normals, flip to the camera."""
    v, u = np.nonzero(np.isfinite(depth) & (depth > 0))
    z = depth[v, u].astype(float)
    p_C = np.stack([(u - intrinsics.cx) * z / intrinsics.fx,
                    (v - intrinsics.cy) * z / intrinsics.fy, z])
    p_W = X_WC.multiply(p_C)
    keep = np.all((p_W >= np.asarray(lo_W)[:, None]) & (p_W <= np.asarray(hi_W)[:, None]),
                  axis=0)
    cloud = PointCloud(int(keep.sum()), Fields(BaseField.kXYZs))
    cloud.mutable_xyzs()[:] = p_W[:, keep]
    cloud = cloud.VoxelizedDownSample(voxel)
    cloud.EstimateNormals(radius=0.1, num_closest=30)
    cloud.FlipNormalsTowardPoint(X_WC.translation())
    return cloud


def holds_points(X_WB: RigidTransform, cloud: PointCloud) -> bool:
    """True if some cloud point lies in the WSG finger region of the candidate."""
    p_B = X_WB.inverse().multiply(cloud.xyzs())
    return bool(np.any(np.all((p_B >= WSG_CROP_MIN[:, None]) & (p_B <= WSG_CROP_MAX[:, None]),
                              axis=0)))


def valid_grasps(scene: AntipodalScene, cloud: PointCloud, rng: np.random.Generator,
                 max_samples: int, max_time_s: float, wanted: int = 1):
    """Samples candidates until ``wanted`` of them have a finite cost with points between
    the fingers (or a cap is hit): (list of (cost, X_WB) in sampling order, samples)."""
    from manipulation.clutter import GenerateAntipodalGraspCandidate

    t0 = time.perf_counter()
    found = []
    samples = 0
    for samples in range(1, max_samples + 1):  # noqa: B007 - the count is returned
        try:
            cost, X_WB = GenerateAntipodalGraspCandidate(scene.diagram, scene.context, cloud,
                                                         rng)
        except (RuntimeError, ValueError):  # degenerate frames from near-vertical normals
            cost, X_WB = np.inf, None
        if np.isfinite(cost) and holds_points(X_WB, cloud):
            found.append((float(cost), X_WB))
            if len(found) >= wanted:
                break
        if time.perf_counter() - t0 > max_time_s:
            break
    return found, samples


def first_valid_grasp(scene: AntipodalScene, cloud: PointCloud, rng: np.random.Generator,
                      max_samples: int, max_time_s: float):
    """Samples candidates until the first finite cost with points between the fingers:
    (seconds, samples, cost, X_WB); cost inf and X_WB None if none within the caps."""
    t0 = time.perf_counter()
    found, n = valid_grasps(scene, cloud, rng, max_samples, max_time_s, 1)
    if found:
        return time.perf_counter() - t0, n, found[0][0], found[0][1]
    return time.perf_counter() - t0, n, float("inf"), None
