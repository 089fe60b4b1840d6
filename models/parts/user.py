"""User parts: SDF/URDF model files, or OBJ meshes with a density sidecar YAML.

``load_user_parts(directory)`` reads every ``*.sdf``, ``*.urdf`` and ``*.obj`` there:

* SDF/URDF: one link; its inertia is taken from the file (a link without ``<inertial>``
  needs a ``<name>.yaml`` sidecar with ``density`` and gets the inertia of its collision
  geometry).  f_Q is computed.
* OBJ: needs ``<name>.yaml`` with ``density: 700  # kg/m^3``; mass and inertia from the
  closed mesh (Drake's CalcSpatialInertia, divergence theorem); collision = its convex
  hull.  A generated SDF is written to ``out/.user_parts/``.

Every problem raises ``PartFileError`` naming the file and what was expected.
"""


import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_load_typed
from pydrake.geometry import Box, Capsule, Convex, Cylinder, Ellipsoid, Mesh, Role, SceneGraph
from pydrake.geometry import Sphere as DrakeSphere
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import BodyIndex, CalcSpatialInertia, SpatialInertia

from diagrams.plant_config import PART_CONTACT, sdf_proximity_xml
from models.parts.inertia import principal_features
from models.parts.spec import PartFileError, PartSpec

OUT_DIR = Path(__file__).resolve().parents[2] / "out" / ".user_parts"
MODEL_SUFFIXES = (".sdf", ".urdf")


@dataclass
class UserMaterial:
    """Sidecar ``<name>.yaml`` of a user part."""

    density: float = 0.0  # [kg/m^3], > 0 required
    material: str = "user"  # free text, e.g. "beech"


def _read_material(path: Path, what: str) -> UserMaterial:
    sidecar = path.with_suffix(".yaml")
    if not sidecar.is_file():
        raise PartFileError(
            f"{path}: {what} needs a sidecar {sidecar.name} with 'density: <kg/m^3>'"
        )
    try:
        material = yaml_load_typed(schema=UserMaterial, filename=str(sidecar))
    except Exception as e:  # noqa: BLE001 -- the YAML parser raises RuntimeError
        raise PartFileError(f"{sidecar}: expected 'density: <kg/m^3>' ({e})") from e
    if not material.density > 0:
        raise PartFileError(f"{sidecar}: density must be > 0 [kg/m^3], got {material.density}")
    return material


def _shape_points(shape) -> np.ndarray:
    """Points (in the shape frame) whose hull contains the shape [m]."""
    if isinstance(shape, Box):
        h = np.array([shape.width(), shape.depth(), shape.height()]) / 2
    elif isinstance(shape, DrakeSphere):
        h = np.full(3, shape.radius())
    elif isinstance(shape, Ellipsoid):
        h = np.array([shape.a(), shape.b(), shape.c()])
    elif isinstance(shape, Cylinder):
        h = np.array([shape.radius(), shape.radius(), shape.length() / 2])
    elif isinstance(shape, Capsule):
        h = np.array([shape.radius(), shape.radius(), shape.length() / 2 + shape.radius()])
    elif isinstance(shape, Mesh | Convex):
        return np.array(_hull_vertices(shape))
    else:
        raise PartFileError(f"unsupported collision shape {type(shape).__name__}")
    signs = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)])
    return signs * h


def _hull_vertices(shape) -> list[np.ndarray]:
    hull = shape.GetConvexHull()
    return [np.asarray(hull.vertex(i)) for i in range(hull.num_vertices())]


def _spec_from_model_file(path: Path) -> PartSpec:
    plant = MultibodyPlant(0.0)
    scene_graph = SceneGraph()
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    try:
        Parser(plant).AddModels(str(path))
    except Exception as e:  # noqa: BLE001 -- Drake's parser raises RuntimeError
        raise PartFileError(f"{path}: expected a valid SDF/URDF model ({e})") from e
    bodies = [plant.get_body(BodyIndex(i)) for i in range(1, plant.num_bodies())]
    if len(bodies) != 1:
        raise PartFileError(f"{path}: expected exactly one link, found {len(bodies)}")
    body = bodies[0]
    inspector = scene_graph.model_inspector()
    frame_id = plant.GetBodyFrameIdOrThrow(body.index())
    points = []
    shapes = []
    for gid in inspector.GetGeometries(frame_id, Role.kProximity):
        X_BG = inspector.GetPoseInFrame(gid)
        shape = inspector.GetShape(gid)
        shapes.append((shape, X_BG))
        pts = _shape_points(shape)
        points.append(pts @ X_BG.rotation().matrix().T + X_BG.translation())
    if not points:
        raise PartFileError(f"{path}: expected collision geometry on link {body.name()!r}")
    has_inertial = re.search(r"<inertial[\s>]", path.read_text()) is not None
    if has_inertial:
        M_BBo_B = body.default_spatial_inertia()
        material = "user"
        density = float("nan")
    else:
        mat = _read_material(path, "a link without <inertial>")
        material, density = mat.material, mat.density
        M_BBo_B = SpatialInertia.Zero()
        for shape, X_BG in shapes:
            M_GGo_G = CalcSpatialInertia(shape, density)
            M_BBo_B += M_GGo_G.ReExpress(X_BG.rotation()).Shift(-X_BG.translation())
    name = path.stem
    return _spec(name, material, density, M_BBo_B, path, np.vstack(points))


def _spec(name, material, density, M_BBo_B, path, hull) -> PartSpec:
    mass = float(M_BBo_B.get_mass())
    if not mass > 0:
        raise PartFileError(f"{path}: expected a positive mass, got {mass} kg")
    p_OBcm = np.asarray(M_BBo_B.get_com())
    I_BBcm_O = M_BBo_B.Shift(p_OBcm).CalcRotationalInertia().CopyToFullMatrix3()
    if np.isnan(density):
        volume = _hull_volume(hull)
        density = mass / volume if volume > 0 else float("nan")
    try:
        return PartSpec(
            name=name,
            category="user",
            material=material,
            density=float(density),
            mass=mass,
            p_OBcm=p_OBcm,
            I_BBcm_O=I_BBcm_O,
            f_Q=principal_features(mass, I_BBcm_O),
            sdf=path,
            hull_points_O=hull,
        )
    except ValueError as e:
        raise PartFileError(f"{path}: {e}") from e


def _hull_volume(points: np.ndarray) -> float:
    from scipy.spatial import ConvexHull

    try:
        return float(ConvexHull(points).volume)
    except Exception:  # noqa: BLE001 -- degenerate hull
        return 0.0


def mesh_part_sdf(name: str, mesh: Path, M_BBo_B, material: str) -> str:
    """SDF text of a mesh part: the mesh as visual, its convex hull as collision."""
    p = np.asarray(M_BBo_B.get_com())
    I = M_BBo_B.Shift(p).CalcRotationalInertia().CopyToFullMatrix3()
    uri = mesh.resolve().as_uri()
    prox = sdf_proximity_xml(PART_CONTACT, "  ")
    return f"""<?xml version="1.0"?>
<!-- Generated by models/parts/user.py from {mesh.name} ({material}). -->
<sdf version="1.7" xmlns:drake="http://drake.mit.edu">
  <model name="{name}">
    <link name="{name}">
      <inertial>
        <pose>{p[0]:.12g} {p[1]:.12g} {p[2]:.12g} 0 0 0</pose>
        <mass>{M_BBo_B.get_mass():.12g}</mass>
        <inertia><ixx>{I[0, 0]:.12g}</ixx><ixy>{I[0, 1]:.12g}</ixy><ixz>{I[0, 2]:.12g}</ixz>
          <iyy>{I[1, 1]:.12g}</iyy><iyz>{I[1, 2]:.12g}</iyz><izz>{I[2, 2]:.12g}</izz></inertia>
      </inertial>
      <collision name="hull">
        <geometry><mesh><uri>{uri}</uri><drake:declare_convex/></mesh></geometry>
{prox}      </collision>
      <visual name="mesh">
        <geometry><mesh><uri>{uri}</uri></mesh></geometry>
      </visual>
    </link>
  </model>
</sdf>
"""


def _spec_from_mesh(path: Path) -> PartSpec:
    mat = _read_material(path, "a mesh part")
    mesh = Mesh(str(path))
    try:
        M_BBo_B = CalcSpatialInertia(mesh, mat.density)
        hull = np.array(_hull_vertices(mesh))
    except Exception as e:  # noqa: BLE001 -- Drake raises RuntimeError on bad meshes
        raise PartFileError(f"{path}: expected a closed triangle mesh in OBJ format ({e})") from e
    if not M_BBo_B.get_mass() > 0 or not M_BBo_B.IsPhysicallyValid():
        raise PartFileError(
            f"{path}: expected a closed, outward-oriented mesh; its volume gives mass "
            f"{M_BBo_B.get_mass():.6g} kg"
        )
    OUT_DIR.mkdir(parents=True, exist_ok=True)
    sdf = OUT_DIR / f"{path.stem}.sdf"
    sdf.write_text(mesh_part_sdf(path.stem, path, M_BBo_B, mat.material))
    return _spec(path.stem, mat.material, mat.density, M_BBo_B, sdf, hull)


def load_user_parts(directory) -> list[PartSpec]:
    """Every part in ``directory`` (sorted by file name); see the module docstring."""
    d = Path(directory)
    if not d.is_dir():
        raise PartFileError(f"user_parts_dir {d}: expected an existing directory")
    specs = []
    for path in sorted(d.iterdir()):
        suffix = path.suffix.lower()
        if suffix in MODEL_SUFFIXES:
            specs.append(_spec_from_model_file(path))
        elif suffix == ".obj":
            specs.append(_spec_from_mesh(path))
    if not specs:
        raise PartFileError(f"user_parts_dir {d}: expected at least one *.sdf, *.urdf or *.obj")
    names = [s.name for s in specs]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise PartFileError(f"user_parts_dir {d}: part names must be unique, repeated {dupes}")
    return specs
