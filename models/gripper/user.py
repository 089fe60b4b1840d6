"""A user's gripper: a YAML file of ``GripperSpec`` fields (``models/specs.py``).

``BINCELL_GRIPPER=FILE`` in the environment makes it the process's ``models.specs.GRIPPER``
(applied by ``models/__init__.py`` before any module reads it), so that the plant's gripper
model (generated from the spec by ``models.gripper.generate.gripper_sdf``), the planner's
kernel and footprints, the pneumatic model, the IK's tool frame and the inertial chain's
gripper subtraction all use the same gripper.  ``python -m diagrams.cell --gripper FILE``
and ``python -m diagrams.campaign --gripper FILE`` set it (``diagrams.user_gripper``).
Fields missing from the file keep the cell's values; ``models/gripper/examples/`` has one.
"""

from __future__ import annotations

import dataclasses
import math
import os
from pathlib import Path

from models.specs import GripperSpec

GRIPPER_ENV = "BINCELL_GRIPPER"
UNITS = {"palm_mass": "kg", "jaw_mass": "kg, each jaw", "opening_max": "m",
         "grip_force": "N per jaw", "stroke_time": "s", "epsilon_p": "m",
         "epsilon_p_inner": "m", "friction": "Coulomb coefficient"}


class GripperSpecError(ValueError):
    """A user's gripper specification is invalid (the message names the field)."""


def _number(value) -> bool:
    return (not isinstance(value, bool) and isinstance(value, (int, float))
            and math.isfinite(value))


def validated_gripper(data: dict, where: str = "gripper") -> GripperSpec:
    """A GripperSpec from a mapping of (some of) its fields, each checked for its form."""
    fields = {f.name for f in dataclasses.fields(GripperSpec)}
    unknown = sorted(set(data) - fields)
    if unknown:
        raise GripperSpecError(f"{where}: unknown field(s) {unknown}; expected some of "
                               f"{sorted(fields)}")
    values = dict(data)
    for name in ("palm_size", "jaw_size"):
        if name in values:
            value = values[name]
            ok = isinstance(value, (list, tuple)) and len(value) == 3 and all(
                _number(x) and x > 0.0 for x in value)
            if not ok:
                raise GripperSpecError(f"{where}: {name} must be three sizes x, y, z > 0 [m], "
                                       f"got {value!r}")
            values[name] = tuple(float(x) for x in value)
    for name, unit in UNITS.items():
        if name in values:
            if not (_number(values[name]) and values[name] > 0.0):
                raise GripperSpecError(f"{where}: {name} must be a number > 0 ({unit}), "
                                       f"got {values[name]!r}")
            values[name] = float(values[name])
    spec = GripperSpec(**values)
    if not (_number(spec.opening_min) and 0.0 <= spec.opening_min < spec.opening_max):
        raise GripperSpecError(f"{where}: opening_min must be a number in [0, opening_max = "
                               f"{spec.opening_max}) [m], got {spec.opening_min!r}")
    for name in ("epsilon_p", "epsilon_p_inner"):
        if getattr(spec, name) >= spec.jaw_size[2]:
            raise GripperSpecError(f"{where}: {name} ({getattr(spec, name)} m) must be below "
                                   f"the jaw length jaw_size[2] = {spec.jaw_size[2]} m")
    return spec


def load_gripper_spec(path) -> GripperSpec:
    """The GripperSpec of a YAML file (a mapping of GripperSpec fields)."""
    import yaml  # noqa: PLC0415

    path = Path(path)
    if not path.is_file():
        raise GripperSpecError(f"gripper file {str(path)!r} does not exist (expected a YAML "
                               "mapping of GripperSpec fields)")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        raise GripperSpecError(f"gripper file {str(path)!r} is not valid YAML: {error}") \
            from error
    if not isinstance(data, dict):
        raise GripperSpecError(f"gripper file {str(path)!r} must hold a mapping of GripperSpec "
                               f"fields, got {type(data).__name__}")
    return validated_gripper(data, f"gripper file {str(path)!r}")


def gripper_from_environment() -> GripperSpec | None:
    """The gripper named by ``BINCELL_GRIPPER``, None if the variable is unset or empty."""
    path = os.environ.get(GRIPPER_ENV, "")
    return load_gripper_spec(path) if path else None
