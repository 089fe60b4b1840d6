"""Generate ``models/rx60/rx60.sdf`` from ``models.specs.RX60``.

Run ``python -m models.rx60.generate`` to rewrite the file; ``tests/models/test_rx60.py``
checks that the committed file equals a fresh generation.

Kinematics (specs.py frame conventions): every link frame is parallel to the world at
q = 0 and sits on its joint axis: link1 at the shoulder (0, 0, d1), J1 about +z;
link2 at the shoulder too, J2 about +y; link3 at the elbow (0, d3, d1 + a2), J3 about +y;
link4 on the forearm axis ``J4_OFFSET`` above the elbow, J4 about +z; link5 at the wrist
centre (0, d3, d1 + a2 + d4), J5 about +y; link6 at the flange (d6 beyond the wrist
centre), J6 about +z. Frame "flange" = link6 frame (z = tool direction).

Inertia (assumed): each link's mass (RX60.link_masses, index 0 = base) is spread as a
solid cylinder of the dimensions in ``LINK_BODY`` about the link axis; COM at the centre
of that cylinder. This gives plausible magnitudes (not the manufacturer's data).
"""

from __future__ import annotations

import sys
from pathlib import Path

from models.rx60.sdf_xml import (
    collision,
    cylinder_inertia,
    document,
    fmt,
    inertial,
    pose,
    vec,
    visual,
)
from models.specs import RX60, RX60Spec

SDF_PATH = Path(__file__).resolve().parent / "rx60.sdf"
J4_OFFSET = 0.12  # (assumed) J4 location along the forearm above the elbow [m]
JOINT_DAMPING = 0.1  # (assumed) viscous joint damping [N m s/rad]
LINK_FRICTION = 0.5  # (assumed) Coulomb friction of the arm covers [-]
GREY = (0.82, 0.82, 0.79, 1.0)  # Staubli light grey covers
YELLOW = (0.96, 0.76, 0.12, 1.0)  # Staubli yellow
DARK = (0.25, 0.25, 0.27, 1.0)  # flange / motor caps

# Inertial body per link: (radius, length, axis, COM along the axis from the link frame).
LINK_BODY = {
    "base": (0.11, 0.20, "z", (0.0, 0.0, 0.10)),
    "link1": (0.09, 0.20, "z", (0.0, 0.0, -0.05)),
    "link2": (0.06, 0.29, "z", (0.0, -0.03, 0.145)),
    "link3": (0.055, 0.16, "z", (0.0, 0.0, 0.04)),
    "link4": (0.045, 0.15, "z", (0.0, 0.0, 0.08)),
    "link5": (0.045, 0.09, "y", (0.0, 0.0, 0.0)),
    "link6": (0.03, 0.012, "z", (0.0, 0.0, -0.006)),
}


def _link(name: str, mass: float, parent: str | None, xyz, geometry: list[str]) -> str:
    r, length, axis, com = LINK_BODY[name]
    rel = parent if parent else None
    return (
        f'<link name="{name}">{pose(xyz, relative_to=rel)}'
        f"{inertial(mass, com, cylinder_inertia(mass, r, length, axis))}"
        + "".join(geometry)
        + "</link>"
    )


def _joint(spec: RX60Spec, i: int, parent: str, child: str, axis: str) -> str:
    return (
        f'<joint name="J{i + 1}" type="revolute"><parent>{parent}</parent>'
        f"<child>{child}</child><axis><xyz>{axis}</xyz><limit>"
        f"<lower>{fmt(spec.q_lower[i])}</lower><upper>{fmt(spec.q_upper[i])}</upper>"
        f"<effort>{fmt(spec.effort_max[i])}</effort><velocity>{fmt(spec.v_max[i])}</velocity>"
        f"</limit><dynamics><damping>{fmt(JOINT_DAMPING)}</damping></dynamics></axis>"
        f"<drake:rotor_inertia>{fmt(spec.armature[i])}</drake:rotor_inertia>"
        f"<drake:gear_ratio>1</drake:gear_ratio></joint>"
    )


def rx60_sdf(spec: RX60Spec = RX60) -> str:
    """The RX60 SDFormat text for ``spec`` (deterministic)."""
    d1, a2, d3, d4, d6 = spec.d1, spec.a2, spec.d3, spec.d4, spec.d6
    m = spec.link_masses
    y_axis = (1.5707963267948966, 0.0, 0.0)  # rotates a z-cylinder onto the y axis
    mu = LINK_FRICTION
    links = [
        _link("base", m[0], None, (0, 0, 0), [
            visual("base_v", "cylinder", (0.11, 0.20), (0, 0, 0.10), rgba=GREY),
            visual("base_plate_v", "cylinder", (0.13, 0.02), (0, 0, 0.01), rgba=DARK),
            collision("base_c", "cylinder", (0.11, 0.20), (0, 0, 0.10), mu=mu),
        ]),
        _link("link1", m[1], "base", (0, 0, d1), [
            visual("column_v", "cylinder", (0.085, d1 - 0.20), (0, 0, -(d1 - 0.20) / 2),
                   rgba=YELLOW),
            visual("shoulder_v", "cylinder", (0.09, 0.17), (0, 0, 0), y_axis, rgba=YELLOW),
            collision("link1_c", "cylinder", (0.09, d1 - 0.20 + 0.09),
                      (0, 0, -(d1 - 0.20 - 0.09) / 2), mu=mu),
        ]),
        _link("link2", m[2], "link1", (0, 0, 0), [
            visual("upper_arm_v", "capsule", (0.06, a2), (0, -0.03, a2 / 2), rgba=YELLOW),
            visual("shoulder_cap_v", "cylinder", (0.07, 0.02), (0, -0.095, 0), y_axis,
                   rgba=DARK),
            collision("link2_c", "capsule", (0.06, a2), (0, -0.03, a2 / 2), mu=mu),
        ]),
        _link("link3", m[3], "link2", (0, d3, a2), [
            visual("elbow_v", "cylinder", (0.065, 0.12), (0, 0, 0), y_axis, rgba=YELLOW),
            visual("forearm_root_v", "cylinder", (0.055, J4_OFFSET), (0, 0, J4_OFFSET / 2),
                   rgba=GREY),
            collision("link3_c", "capsule", (0.055, J4_OFFSET), (0, 0, J4_OFFSET / 2), mu=mu),
        ]),
        _link("link4", m[4], "link3", (0, 0, J4_OFFSET), [
            visual("forearm_v", "capsule", (0.045, d4 - J4_OFFSET - 0.05),
                   (0, 0, (d4 - J4_OFFSET - 0.05) / 2), rgba=YELLOW),
            collision("link4_c", "capsule", (0.045, d4 - J4_OFFSET - 0.05),
                      (0, 0, (d4 - J4_OFFSET - 0.05) / 2), mu=mu),
        ]),
        _link("link5", m[5], "link4", (0, 0, d4 - J4_OFFSET), [
            visual("wrist_v", "capsule", (0.042, 0.05), (0, 0, 0), y_axis, rgba=GREY),
            visual("wrist_neck_v", "cylinder", (0.032, d6 - 0.012), (0, 0, (d6 - 0.012) / 2),
                   rgba=GREY),
            collision("link5_c", "sphere", 0.045, (0, 0, 0), mu=mu),
        ]),
        _link("link6", m[6], "link5", (0, 0, d6), [
            visual("flange_v", "cylinder", (0.03, 0.012), (0, 0, -0.006), rgba=DARK),
        ]),
    ]
    names = ["base", "link1", "link2", "link3", "link4", "link5", "link6"]
    axes = ["0 0 1", "0 1 0", "0 1 0", "0 0 1", "0 1 0", "0 0 1"]
    joints = [_joint(spec, i, names[i], names[i + 1], axes[i]) for i in range(6)]
    frames = [f'<frame name="flange" attached_to="link6">{pose(relative_to="link6")}</frame>']
    comment = (
        "Staubli RX60, generated by models/rx60/generate.py from models/specs.py RX60 "
        f"(d1 a2 d3 d4 d6 = {vec((d1, a2, d3, d4, d6))} m). Do not edit by hand."
    )
    return document("rx60", links + joints + frames, comment)


def main() -> int:
    SDF_PATH.write_text(rx60_sdf())
    print(f"wrote {SDF_PATH}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
