"""``PartSpec``: what every module needs to know about one part, and the part errors."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

CATEGORIES = ("piston_rod", "metal", "plastic", "wood", "user")


class PartError(ValueError):
    """A part specification is invalid (names the quantity and its expected form)."""


class PartFileError(PartError):
    """A user part file or directory is missing, unreadable or invalid (names the file)."""


@dataclass(frozen=True, eq=False)
class PartSpec:
    """One rigid part.  Object frame O = the body frame of the part's single link.

    ``hull_points_O`` are points whose convex hull contains the collision geometry; they
    give conservative bounds for placing parts and for the "fits the bin" check.
    """

    name: str  # unique library name, also the SDF model and link name
    category: str  # one of CATEGORIES
    material: str  # "steel", "aluminium", "abs", "beech" or free text for user parts
    density: float  # [kg/m^3]
    mass: float  # [kg]
    p_OBcm: np.ndarray  # centre of mass in O [m], shape (3,)
    I_BBcm_O: np.ndarray  # inertia about the COM, expressed in O [kg m^2], (3, 3)
    f_Q: np.ndarray  # [m, I1, I2, I3], principal moments ascending [kg, kg m^2]
    sdf: Path  # model file (SDF or URDF) with one link
    hull_points_O: np.ndarray  # (N, 3) [m]

    def __post_init__(self) -> None:
        if self.category not in CATEGORIES:
            raise PartError(
                f"PartSpec.category of {self.name!r} must be one of {CATEGORIES}, "
                f"got {self.category!r}"
            )
        if not self.mass > 0:
            raise PartError(f"PartSpec.mass of {self.name!r} must be > 0 [kg], got {self.mass}")
        eig = np.linalg.eigvalsh(self.I_BBcm_O)
        if eig[0] <= 0 or eig[2] > eig[0] + eig[1] + 1e-12 * max(eig[2], 1e-30):
            raise PartError(
                f"PartSpec.I_BBcm_O of {self.name!r} must be positive definite and satisfy "
                f"the triangle inequality, got principal moments {eig}"
            )

    @property
    def aabb_O(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned bounds of the collision geometry in O [m]."""
        return self.hull_points_O.min(axis=0), self.hull_points_O.max(axis=0)

    @property
    def bounding_radius(self) -> float:
        """Largest distance of the collision geometry from the COM [m]."""
        return float(np.max(np.linalg.norm(self.hull_points_O - self.p_OBcm, axis=1)))
