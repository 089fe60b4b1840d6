"""The part library (``PART_LIBRARY``) and user parts (``load_user_parts``).

See README.md in this directory for the parts, their mass properties and the contact
model measurements.
"""

from __future__ import annotations

import numpy as np

from models.parts.generate import sdf_path
from models.parts.inertia import composite_mass_properties, principal_features
from models.parts.library import PartDesign, all_designs
from models.parts.spec import CATEGORIES, PartError, PartFileError, PartSpec
from models.parts.user import load_user_parts
from models.specs import DENSITY


def spec_from_design(design: PartDesign) -> PartSpec:
    """The PartSpec of a library design (mass model composite, holes subtracted)."""
    density = DENSITY[design.material]
    mp = composite_mass_properties(list(design.mass_solids), density)
    hull = np.vstack([s.hull_points_O() for s in design.collision_solids])
    return PartSpec(
        name=design.name,
        category=design.category,
        material=design.material,
        density=density,
        mass=mp.mass,
        p_OBcm=mp.p_OBcm,
        I_BBcm_O=mp.I_BBcm_O,
        f_Q=principal_features(mp.mass, mp.I_BBcm_O),
        sdf=sdf_path(design.name),
        hull_points_O=hull,
    )


PART_LIBRARY: dict[str, PartSpec] = {d.name: spec_from_design(d) for d in all_designs()}

__all__ = [
    "CATEGORIES",
    "PART_LIBRARY",
    "PartError",
    "PartFileError",
    "PartSpec",
    "load_user_parts",
    "spec_from_design",
]
