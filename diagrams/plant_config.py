"""The MultibodyPlant configuration and contact parameters every cell model uses.

The contact model was chosen by measurement (``models/parts/README.md``, reproduced by
``python -m diagrams.pile --compare-contact``): with point contact a box resting on a
box face gets one contact point at a time and chatters (about 1 rad/s) with every
discrete approximation (SAP, lagged, similar), so a pile never reaches 1 mm/s;
hydroelastic contact (compliant parts, rigid bins) with SAP at 2 ms settles.  Geometry
without hydroelastic properties (e.g. a gripper model that declares none) falls back to
point contact.
"""

from __future__ import annotations

from dataclasses import dataclass

from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddRigidHydroelasticProperties,
    ProximityProperties,
)
from pydrake.multibody.plant import (
    CoulombFriction,
    MultibodyPlantConfig,
)

CELL_TIME_STEP = 0.002  # the cell's control cycle and plant step [s] (paper: 2 ms)
CONTACT_MODEL = "hydroelastic_with_fallback"  # chosen by measurement, see models/parts/README.md
DISCRETE_CONTACT_APPROXIMATION = "sap"  # chosen by measurement, see models/parts/README.md


HYDROELASTIC_KINDS = ("compliant", "rigid", "none")


@dataclass(frozen=True)
class ContactParameters:
    """Compliant point-contact parameters of one surface (all values (assumed)).

    Drake combines the parameters of the two touching geometries (stiffnesses in series,
    friction by the harmonic-mean-like rule ``2 mu1 mu2 / (mu1 + mu2)``).
    """

    mu_static: float = 0.5  # Coulomb static friction coefficient [-]
    mu_dynamic: float = 0.5  # Coulomb dynamic friction coefficient [-]
    point_stiffness: float = 2.0e5  # point-contact penetration stiffness [N/m]
    hunt_crossley_dissipation: float = 20.0  # used by TAMSI/"lagged"/"similar" [s/m]
    relaxation_time: float = 0.004  # linear dissipation used by SAP, ~2 time steps [s]
    # Hydroelastic: "compliant" (with the modulus below), "rigid" or "none" (point only).
    hydroelastic: str = "compliant"
    # [Pa] (assumed), for "compliant".  1e7 diverged (NaN) in 5 of 12 six-part metal/mix piles
    # (thin plates and 4 mm legs); 3e6 and 1e6 settled 16 of 16 (models/parts/README.md).
    hydroelastic_modulus: float = 3.0e6

    def __post_init__(self) -> None:
        for name in ("mu_static", "mu_dynamic", "point_stiffness", "relaxation_time"):
            value = getattr(self, name)
            if not value > 0.0:
                raise ContactParameterError(f"ContactParameters.{name} must be > 0, got {value}")
        if self.hunt_crossley_dissipation < 0.0:
            raise ContactParameterError(
                "ContactParameters.hunt_crossley_dissipation must be >= 0 [s/m], got "
                f"{self.hunt_crossley_dissipation}"
            )
        if self.hydroelastic not in HYDROELASTIC_KINDS:
            raise ContactParameterError(
                f"ContactParameters.hydroelastic must be one of {HYDROELASTIC_KINDS}, got "
                f"{self.hydroelastic!r}"
            )
        if not self.hydroelastic_modulus > 0.0:
            raise ContactParameterError(
                "ContactParameters.hydroelastic_modulus must be > 0 [Pa], got "
                f"{self.hydroelastic_modulus}"
            )
        if self.mu_dynamic > self.mu_static:
            raise ContactParameterError(
                f"ContactParameters.mu_dynamic ({self.mu_dynamic}) must be <= mu_static "
                f"({self.mu_static})"
            )


class ContactParameterError(ValueError):
    """A contact parameter is out of its physical range."""


PART_CONTACT = ContactParameters()  # parts (steel, aluminium, ABS, beech) [assumed]
BIN_CONTACT = ContactParameters(mu_static=0.6, mu_dynamic=0.6, hydroelastic="rigid")  # bins


def combined_friction(mu_a: float, mu_b: float) -> float:
    """The Coulomb coefficient Drake gives a contact between surfaces of coefficients ``mu_a``
    and ``mu_b``: ``2 mu_a mu_b / (mu_a + mu_b)`` (e.g. a 0.8 jaw pad on a 0.5 part: 0.615)."""
    if not (mu_a > 0.0 and mu_b > 0.0):
        raise ContactParameterError(
            f"friction coefficients must be > 0, got {mu_a} and {mu_b}")
    return 2.0 * mu_a * mu_b / (mu_a + mu_b)


def cell_plant_config(time_step: float = CELL_TIME_STEP) -> MultibodyPlantConfig:
    """The plant configuration of the cell (and of the pile settling plant).

    Args:
        time_step: discrete plant period [s], > 0 (the paper's control cycle is 2 ms).
    """
    if not time_step > 0.0:
        raise ContactParameterError(f"time_step must be > 0 [s], got {time_step}")
    return MultibodyPlantConfig(
        time_step=time_step,
        contact_model=CONTACT_MODEL,
        discrete_contact_approximation=DISCRETE_CONTACT_APPROXIMATION,
        # Stiction tolerance only matters for TAMSI; penetration_allowance is unused
        # because every geometry carries its own point stiffness.
        stiction_tolerance=1.0e-4,
    )


def proximity_properties(
    params: ContactParameters = PART_CONTACT, resolution_hint: float = 0.005
) -> ProximityProperties:
    """Drake ``ProximityProperties`` for geometry registered from code.

    Args:
        resolution_hint: hydroelastic mesh edge length for curved compliant shapes [m].
    """
    props = ProximityProperties()
    if params.hydroelastic == "compliant":
        AddCompliantHydroelasticProperties(resolution_hint, params.hydroelastic_modulus, props)
    elif params.hydroelastic == "rigid":
        AddRigidHydroelasticProperties(resolution_hint, props)
    props.AddProperty(
        "material", "coulomb_friction", CoulombFriction(params.mu_static, params.mu_dynamic)
    )
    props.AddProperty("material", "point_contact_stiffness", params.point_stiffness)
    props.AddProperty("material", "hunt_crossley_dissipation", params.hunt_crossley_dissipation)
    props.AddProperty("material", "relaxation_time", params.relaxation_time)
    return props


def sdf_proximity_xml(
    params: ContactParameters = PART_CONTACT, indent: str = "  ", resolution_hint: float = 0.005
) -> str:
    """The ``<drake:proximity_properties>`` element for a generated SDF collision.

    Args:
        resolution_hint: hydroelastic mesh edge length for curved compliant shapes [m].
    """
    i1, i2 = indent, indent * 2
    hydro = ""
    if params.hydroelastic == "compliant":
        hydro = (
            f"{i2}<drake:compliant_hydroelastic/>\n"
            f"{i2}<drake:hydroelastic_modulus>{params.hydroelastic_modulus:.6g}"
            "</drake:hydroelastic_modulus>\n"
            f"{i2}<drake:mesh_resolution_hint>{resolution_hint:.6g}</drake:mesh_resolution_hint>\n"
        )
    elif params.hydroelastic == "rigid":
        hydro = f"{i2}<drake:rigid_hydroelastic/>\n"
    return (
        f"{i1}<drake:proximity_properties>\n"
        f"{hydro}"
        f"{i2}<drake:mu_static>{params.mu_static:.6g}</drake:mu_static>\n"
        f"{i2}<drake:mu_dynamic>{params.mu_dynamic:.6g}</drake:mu_dynamic>\n"
        f"{i2}<drake:point_contact_stiffness>{params.point_stiffness:.6g}"
        "</drake:point_contact_stiffness>\n"
        f"{i2}<drake:hunt_crossley_dissipation>{params.hunt_crossley_dissipation:.6g}"
        "</drake:hunt_crossley_dissipation>\n"
        f"{i2}<drake:relaxation_time>{params.relaxation_time:.6g}</drake:relaxation_time>\n"
        f"{i1}</drake:proximity_properties>\n"
    )


# --- Measurement: python -m diagrams.plant_config [--quick] -------------------------------

CONTACT_OPTIONS = {  # name: (contact_model, discrete_contact_approximation)
    "hydroelastic+sap": ("hydroelastic_with_fallback", "sap"),
    "hydroelastic+lagged": ("hydroelastic_with_fallback", "lagged"),
    "point+sap": ("point", "sap"),
    "point+lagged": ("point", "lagged"),
    "point+similar": ("point", "similar"),
}


def _option_config(option: str, time_step: float = CELL_TIME_STEP) -> MultibodyPlantConfig:
    config = cell_plant_config(time_step)
    config.contact_model, config.discrete_contact_approximation = CONTACT_OPTIONS[option]
    return config


def measure_stack(option: str, n_blocks: int = 3, duration: float = 2.0) -> dict:
    """A column of beech cubes set face to face on the bin floor: sinking of the top
    block after ``duration`` [mm], the final max speed [m/s] and the real-time factor."""
    import numpy as np
    from pydrake.math import RigidTransform

    from diagrams.pile import PileConfig, settle
    from models.bins import bin_interior_bounds
    from models.parts import PART_LIBRARY

    block = PART_LIBRARY["block_beech"]
    a = float(block.aabb_O[1][2] - block.aabb_O[0][2])
    lo, hi = bin_interior_bounds()
    c = (lo + hi) / 2
    X0 = [RigidTransform([c[0], c[1], lo[2] + a / 2 + k * a]) for k in range(n_blocks)]
    config = PileConfig(n_parts=n_blocks, settle_time_budget=duration, check_period=duration)
    X, report = settle([block] * n_blocks, X0, config, _option_config(option))
    sink = X0[-1].translation()[2] - X[-1].translation()[2]
    tilt = max(float(np.arccos(np.clip(Xk.rotation().matrix()[2, 2], -1, 1))) for Xk in X)
    return {
        "sink_mm": 1e3 * sink,
        "max_tilt_deg": np.degrees(tilt),
        "max_speed": report.max_speed,
        "rtf": report.real_time_factor,
    }


def measure_pile(option: str, pile_type: str, n_parts: int, seed: int = 0) -> dict:
    """Drop and settle one pile: settled?, settle time, max speed, deepest floor
    penetration of any hull point [mm], real-time factor."""
    import numpy as np

    from diagrams.pile import PileConfig, available_specs, compose_parts, settle
    from models.bins import bin_interior_bounds
    from models.bins.placement import drop_poses

    config = PileConfig(pile_type=pile_type, n_parts=n_parts, random_seed=seed)
    specs_by_name = available_specs()
    rng = np.random.default_rng(seed)
    specs = [specs_by_name[n] for n in compose_parts(pile_type, n_parts, specs_by_name, rng)]
    lo, hi = bin_interior_bounds()
    X0 = drop_poses(specs, (lo, hi), config.drop_height, rng)
    X, report = settle(specs, X0, config, _option_config(option))
    lowest = min(float((Xk.multiply(s.hull_points_O.T)[2]).min()) for Xk, s in zip(X, specs))
    return {
        "settled": report.settled,
        "t_settle": report.sim_time,
        "max_speed": report.max_speed,
        "floor_penetration_mm": 1e3 * (lo[2] - lowest),
        "rtf": report.real_time_factor,
    }


def main() -> None:
    import json
    import sys

    quick = "--quick" in sys.argv
    options = ["hydroelastic+sap", "point+sap", "point+lagged"] if quick else list(CONTACT_OPTIONS)
    results = {}
    for option in options:
        results[option] = {
            "stack_3_cubes": measure_stack(option),
            "pile_6_piston_rods": measure_pile(option, "piston_rods", 6),
            "pile_6_toys": measure_pile(option, "toys", 6),
        }
        print(option, json.dumps(results[option]), flush=True)
    print(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
