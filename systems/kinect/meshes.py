"""Make OBJ meshes without normals renderable by RenderEngineVtk (which refuses them).

For each perception geometry of a source whose OBJ file has no ``vn`` lines, a copy of the
file with flat face normals is written (content-addressed, under the system's temporary
directory), registered on the same frame at the same pose with the same perception
properties, and the original loses its perception role (it keeps its other roles, so
Meshcat and contact are unchanged).
"""

import hashlib
import os
import tempfile
from pathlib import Path

import numpy as np
from pydrake.geometry import GeometryInstance, Mesh, PerceptionProperties, Role, SceneGraph

MESH_CACHE = Path(tempfile.gettempdir()) / "bincell_kinect_meshes"


def obj_has_normals(text: str) -> bool:
    return any(line.startswith("vn ") for line in text.splitlines())


def obj_with_face_normals(text: str) -> str:
    """The OBJ text with one flat normal per face (faces fan-triangulated)."""
    vertices, faces = [], []
    for line in text.splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            vertices.append([float(x) for x in parts[1:4]])
        elif parts[0] == "f":
            faces.append([int(p.split("/")[0]) for p in parts[1:]])
    v = np.array(vertices)
    out = [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in v]
    normals, tris = [], []
    for face in faces:
        idx = [i - 1 if i > 0 else len(v) + i for i in face]
        for k in range(1, len(idx) - 1):
            a, b, c = idx[0], idx[k], idx[k + 1]
            n = np.cross(v[b] - v[a], v[c] - v[a])
            norm = np.linalg.norm(n)
            normals.append(n / norm if norm > 0 else np.array([0.0, 0.0, 1.0]))
            tris.append((a + 1, b + 1, c + 1, len(normals)))
    out += [f"vn {x:.6f} {y:.6f} {z:.6f}" for x, y, z in normals]
    out += [f"f {a}//{n} {b}//{n} {c}//{n}" for a, b, c, n in tris]
    return "\n".join(out) + "\n"


def renderable_copy(path: Path) -> Path:
    """A cached copy of the OBJ file at ``path`` with face normals."""
    text = path.read_text()
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    target = MESH_CACHE / f"{path.stem}_{digest}.obj"
    if not target.is_file():
        MESH_CACHE.mkdir(parents=True, exist_ok=True)
        tmp = target.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(obj_with_face_normals(text))
        os.replace(tmp, target)
    return target


def make_meshes_renderable(scene_graph: SceneGraph, source_id) -> list[str]:
    """Replaces the perception role of ``source_id``'s OBJ meshes without normals by a
    renderable copy (see the module docstring).  Returns the original files concerned."""
    inspector = scene_graph.model_inspector()
    fixed = []
    for gid in inspector.GetAllGeometryIds(Role.kPerception):
        if not inspector.BelongsToSource(gid, source_id):
            continue
        shape = inspector.GetShape(gid)
        if not isinstance(shape, Mesh) or not shape.source().is_path():
            continue
        path = Path(shape.source().path())
        if path.suffix.lower() != ".obj" or not path.is_file():
            continue
        if obj_has_normals(path.read_text()):
            continue
        copy = Mesh(str(renderable_copy(path)), shape.scale3())
        instance = GeometryInstance(inspector.GetPoseInFrame(gid), copy,
                                    inspector.GetName(gid) + "_kinect")
        new_id = scene_graph.RegisterGeometry(source_id, inspector.GetFrameId(gid), instance)
        scene_graph.AssignRole(source_id, new_id,
                               PerceptionProperties(inspector.GetPerceptionProperties(gid)))
        scene_graph.RemoveRole(source_id, gid, Role.kPerception)
        fixed.append(str(path))
    return sorted(set(fixed))
