"""Closed triangle meshes (OBJ) for the visuals of round parts: annuli and boxes.

The collision model of a ring is a set of box segments (bores open, see inertia.py);
its visual is the true annulus, so that the depth camera sees round rings and bores.
"""

from __future__ import annotations

import numpy as np

from models.parts.inertia import Solid


def annulus_mesh(r_in, r_out, thickness, center=(0.0, 0.0, 0.0), n: int = 48):
    """Vertices (V, 3) and outward-oriented triangles (F, 3) of a ring about z [m]."""
    a = 2 * np.pi * np.arange(n) / n
    c, s = np.cos(a), np.sin(a)
    h = thickness / 2
    rings = [(r_out, -h), (r_out, h), (r_in, h), (r_in, -h)]  # outer-bottom, outer-top, ...
    V = np.vstack([np.column_stack([r * c, r * s, np.full(n, z)]) for r, z in rings])
    V += np.asarray(center)
    F = []
    for k in range(n):
        k1 = (k + 1) % n
        ob, ot, it, ib = (0 * n + k, 1 * n + k, 2 * n + k, 3 * n + k)
        ob1, ot1, it1, ib1 = (0 * n + k1, 1 * n + k1, 2 * n + k1, 3 * n + k1)
        F += [(ob, ob1, ot1), (ob, ot1, ot)]  # outer wall, normal outwards
        F += [(ot, ot1, it1), (ot, it1, it)]  # top face, normal +z
        F += [(it, it1, ib1), (it, ib1, ib)]  # inner wall, normal towards the axis
        F += [(ib, ib1, ob1), (ib, ob1, ob)]  # bottom face, normal -z
    return V, np.array(F)


def box_mesh(solid: Solid):
    """Vertices and outward triangles of a box solid, posed in O [m]."""
    h = np.array(solid.dims) / 2
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * h
    V = corners @ solid.R_OP.T + np.array(solid.xyz)
    # Corner index = 4 ix + 2 iy + iz.
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    F = [(q[0], q[1], q[2]) for q in quads] + [(q[0], q[2], q[3]) for q in quads]
    return V, np.array(F)


def merge(meshes) -> tuple[np.ndarray, np.ndarray]:
    Vs, Fs, offset = [], [], 0
    for V, F in meshes:
        Vs.append(V)
        Fs.append(F + offset)
        offset += len(V)
    return np.vstack(Vs), np.vstack(Fs)


def obj_text(V: np.ndarray, F: np.ndarray, comment: str) -> str:
    lines = [f"# {comment}"]
    lines += [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in V]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in F]
    return "\n".join(lines) + "\n"


def signed_volume(V: np.ndarray, F: np.ndarray) -> float:
    """Volume enclosed by a closed, outward-oriented mesh (divergence theorem) [m^3]."""
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)
