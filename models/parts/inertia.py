"""Mass properties of composite solids: boxes and cylinders, holes subtracted.

A part's mass model is a list of ``Solid`` primitives, each with a sign (+1 material,
-1 a hole cut from it).  ``composite_mass_properties`` sums them with the parallel-axis
theorem.  Object frame O = the part's body frame; each solid has its own frame P posed by
``xyz`` and ``rpy`` in O (a cylinder's axis is P's z axis, as in SDF).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RollPitchYaw, RotationMatrix

SOLID_KINDS = ("box", "cylinder")


class GeometryError(ValueError):
    """A solid's kind or dimensions are not valid."""


@dataclass(frozen=True)
class Solid:
    """A primitive in the object frame O.

    kind "box": dims = (x, y, z) edge lengths [m]; kind "cylinder": dims = (radius,
    length) [m], axis along P's z.  sign = +1 for material, -1 for a hole.
    """

    kind: str
    dims: tuple[float, ...]
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)  # p_OP [m]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)  # R_OP roll-pitch-yaw [rad]
    sign: int = 1

    def __post_init__(self) -> None:
        expected = {"box": 3, "cylinder": 2}
        if self.kind not in expected:
            raise GeometryError(f"Solid.kind must be one of {SOLID_KINDS}, got {self.kind!r}")
        if len(self.dims) != expected[self.kind] or not all(d > 0 for d in self.dims):
            raise GeometryError(
                f"Solid.dims of a {self.kind} must be {expected[self.kind]} positive lengths "
                f"[m], got {self.dims}"
            )
        if self.sign not in (1, -1):
            raise GeometryError(f"Solid.sign must be +1 or -1, got {self.sign}")

    @property
    def R_OP(self) -> np.ndarray:
        return RotationMatrix(RollPitchYaw(self.rpy)).matrix()

    @property
    def volume(self) -> float:
        if self.kind == "box":
            return float(np.prod(self.dims))
        r, length = self.dims
        return float(np.pi * r * r * length)

    def unit_inertia_P(self) -> np.ndarray:
        """Inertia about the solid's centre, in P, per unit mass [m^2]."""
        if self.kind == "box":
            a, b, c = self.dims
            return np.diag([b * b + c * c, a * a + c * c, a * a + b * b]) / 12.0
        r, h = self.dims
        ixx = (3 * r * r + h * h) / 12.0
        return np.diag([ixx, ixx, r * r / 2.0])

    def hull_points_O(self, n_circle: int = 16) -> np.ndarray:
        """Points in O whose convex hull contains the solid (conservative) [m]."""
        if self.kind == "box":
            h = np.array(self.dims) / 2.0
            signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
            pts = signs * h
        else:
            r, length = self.dims
            rc = r / np.cos(np.pi / n_circle)  # circumscribed polygon
            a = 2 * np.pi * np.arange(n_circle) / n_circle
            ring = np.column_stack([rc * np.cos(a), rc * np.sin(a)])
            pts = np.vstack(
                [np.column_stack([ring, np.full(n_circle, z)]) for z in (-length / 2, length / 2)]
            )
        return pts @ self.R_OP.T + np.array(self.xyz)


@dataclass(frozen=True, eq=False)
class MassProperties:
    mass: float  # [kg]
    p_OBcm: np.ndarray  # centre of mass in O [m]
    I_BBcm_O: np.ndarray  # 3x3 inertia about Bcm, expressed in O [kg m^2]


def composite_mass_properties(solids: list[Solid], density: float) -> MassProperties:
    """Mass, COM and inertia about the COM of the signed union of ``solids``.

    Solids with sign +1 must not overlap each other; holes must lie inside material.
    """
    if not density > 0:
        raise GeometryError(f"density must be > 0 [kg/m^3], got {density}")
    masses = np.array([s.sign * density * s.volume for s in solids])
    mass = float(masses.sum())
    if not mass > 0:
        raise GeometryError(f"the solids' net volume must be > 0, got mass {mass} kg")
    centres = np.array([s.xyz for s in solids], dtype=float)
    p_OBcm = masses @ centres / mass
    inertia = np.zeros((3, 3))
    for m_i, s, p_i in zip(masses, solids, centres):
        R = s.R_OP
        d = p_i - p_OBcm
        inertia += m_i * (R @ s.unit_inertia_P() @ R.T + (d @ d) * np.eye(3) - np.outer(d, d))
    return MassProperties(mass, p_OBcm, 0.5 * (inertia + inertia.T))


def principal_features(mass: float, I_BBcm: np.ndarray) -> np.ndarray:
    """f_Q = [m, I1, I2, I3] with the principal moments ascending (paper Sec. III-C)."""
    return np.concatenate([[mass], np.sort(np.linalg.eigvalsh(np.asarray(I_BBcm)))])


def ring_segments(
    r_in: float,
    r_out: float,
    thickness: float,
    center: tuple[float, float, float] = (0.0, 0.0, 0.0),
    n: int = 12,
) -> list[Solid]:
    """A ring about O's z axis as ``n`` box segments (collision geometry, bore open).

    Each box's inner face is a chord at distance ``r_in`` from the axis, so a cylinder of
    radius ``r_in`` stays free: the bore is really open.  The outer corners lie on the
    circle of radius ``r_out`` (the outline is the inscribed regular n-gon, never larger
    than the part; it falls short of r_out by at most r_out (1 - cos(pi/n))).
    """
    if not 0 < r_in < r_out * np.cos(np.pi / n):
        raise GeometryError(
            f"ring radii must satisfy 0 < r_in < r_out cos(pi/n), got {r_in}, {r_out}, n={n}"
        )
    half = r_out * np.sin(np.pi / n)  # half chord of the outer n-gon
    r_face = r_out * np.cos(np.pi / n)  # distance of the outer faces from the axis
    depth = r_face - r_in
    r_mid = 0.5 * (r_in + r_face)
    out = []
    for k in range(n):
        a = 2 * np.pi * k / n
        xyz = (center[0] + r_mid * np.cos(a), center[1] + r_mid * np.sin(a), center[2])
        out.append(Solid("box", (depth, 2 * half, thickness), xyz, (0.0, 0.0, float(a))))
    return out
