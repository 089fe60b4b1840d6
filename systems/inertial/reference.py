"""Known inertial parameters: the gripper's (Eq. 4) and the piston rod's (f_Q of Eq. 7).

Until the robot developer's ``gripper_spatial_inertia_S(opening)`` and the parts
developer's ``PartSpec.f_Q`` exist, both are computed here from ``models.specs``:
  * gripper: the palm box (top face on S) and two jaw boxes hanging below it, the inner
    jaw faces ``opening`` apart along x;
  * piston rod: two annuli (big and small end, ``ring_thickness`` thick) joined by a
    rectangular shank between the outer ring edges, uniform density.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

import numpy as np

from models.specs import GRIPPER, PISTON_ROD, GripperSpec, PistonRodSpec
from systems.inertial.data_matrix import phi_from_parts


class OpeningRangeError(ValueError):
    """A jaw opening outside [GRIPPER.opening_min, GRIPPER.opening_max] (m)."""


def _box_central_inertia(m: float, size) -> np.ndarray:
    x, y, z = size
    return m / 12.0 * np.diag([y * y + z * z, x * x + z * z, x * x + y * y])


def gripper_bodies_S(opening: float, gripper: GripperSpec = GRIPPER):
    """[(mass, p_S_centre, size)] of the palm and the two jaws at ``opening`` [m]."""
    if not gripper.opening_min - 1e-9 <= opening <= gripper.opening_max + 1e-9:
        raise OpeningRangeError(
            f"opening must lie in [{gripper.opening_min}, {gripper.opening_max}] m, "
            f"got {opening!r}"
        )
    px, py, pz = gripper.palm_size
    jx, jy, jz = gripper.jaw_size
    x_jaw = 0.5 * opening + 0.5 * jx
    return [
        (gripper.palm_mass, np.array([0.0, 0.0, 0.5 * pz]), gripper.palm_size),
        (gripper.jaw_mass, np.array([x_jaw, 0.0, pz + 0.5 * jz]), gripper.jaw_size),
        (gripper.jaw_mass, np.array([-x_jaw, 0.0, pz + 0.5 * jz]), gripper.jaw_size),
    ]


def _own_gripper_phi_S(opening: float, gripper: GripperSpec = GRIPPER) -> np.ndarray:
    return sum(
        phi_from_parts(m, p, _box_central_inertia(m, size))
        for m, p, size in gripper_bodies_S(opening, gripper)
    )


def gripper_phi_S(opening: float, gripper: GripperSpec = GRIPPER) -> np.ndarray:
    """phi of the gripper (palm + jaws, tool side of S) at a jaw opening [m]."""
    for module in ("models.gripper.inertia", "models.gripper", "diagrams.robot_plant"):
        try:
            fn = importlib.import_module(module).gripper_spatial_inertia_S
        except (ImportError, AttributeError):
            continue
        from systems.inertial.data_matrix import phi_from_spatial_inertia

        return phi_from_spatial_inertia(fn(opening))
    return _own_gripper_phi_S(opening, gripper)


@dataclass(frozen=True)
class RodMassProperties:
    mass: float  # [kg]
    p_OC: np.ndarray  # COM in the object frame O [m]
    I_C_O: np.ndarray  # 3x3 inertia about the COM, in O [kg m^2]


def _annulus(rho, r_out, r_in, t, x0):
    m = rho * np.pi * (r_out**2 - r_in**2) * t
    izz = 0.5 * m * (r_out**2 + r_in**2)
    ixx = m * (3.0 * (r_out**2 + r_in**2) + t * t) / 12.0
    return m, np.array([x0, 0.0, 0.0]), np.diag([ixx, ixx, izz])


def rod_parts(rod: PistonRodSpec = PISTON_ROD):
    """[(mass, p_O_centre, I_about_centre_O)] of big ring, small ring and shank."""
    rb, rs = 0.5 * rod.big_end_od, 0.5 * rod.small_end_od
    shank_len = rod.center_distance - rb - rs
    m_sh = rod.density * shank_len * rod.shank_width * rod.shank_thickness
    size = (shank_len, rod.shank_width, rod.shank_thickness)
    return [
        _annulus(rod.density, rb, 0.5 * rod.big_end_bore, rod.ring_thickness, 0.0),
        _annulus(rod.density, rs, 0.5 * rod.small_end_bore, rod.ring_thickness,
                 rod.center_distance),
        (m_sh, np.array([rb + 0.5 * shank_len, 0.0, 0.0]), _box_central_inertia(m_sh, size)),
    ]


def rod_mass_properties(rod: PistonRodSpec = PISTON_ROD) -> RodMassProperties:
    parts = rod_parts(rod)
    m = sum(p[0] for p in parts)
    c = sum(p[0] * p[1] for p in parts) / m
    I = np.zeros((3, 3))
    for mi, pi, Ii in parts:
        d = pi - c
        I += Ii + mi * (d @ d * np.eye(3) - np.outer(d, d))
    return RodMassProperties(m, c, I)


def rod_f_Q(rod: PistonRodSpec = PISTON_ROD) -> np.ndarray:
    """Reference features f_Q = [m, I1, I2, I3] (ascending principal moments)."""
    try:
        from models.parts import PART_LIBRARY  # the parts developer's (from the same specs)

        if rod == PISTON_ROD:
            return np.asarray(PART_LIBRARY["piston_rod"].f_Q, dtype=float)
    except (ImportError, KeyError, AttributeError):
        pass
    mp = rod_mass_properties(rod)
    return np.concatenate([[mp.mass], np.sort(np.linalg.eigvalsh(mp.I_C_O))])


def rod_solid_points(rod: PistonRodSpec = PISTON_ROD, spacing: float = 0.002) -> np.ndarray:
    """Points filling the rod's solid on a grid of ``spacing`` [m], in O, (N, 3)."""
    rb, rs = 0.5 * rod.big_end_od, 0.5 * rod.small_end_od
    def sym(half):  # grid symmetric about 0 (keeps the rod's symmetries exact)
        n = int(np.floor(half / spacing + 1e-9))
        return spacing * np.arange(-n, n + 1)

    xs = spacing * np.arange(-int(rb / spacing), int((rod.center_distance + rs) / spacing) + 1)
    ys = sym(rb)
    zs = sym(0.5 * rod.ring_thickness)
    X, Y, Z = np.meshgrid(xs, ys, zs, indexing="ij")
    P = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
    r_big = np.hypot(P[:, 0], P[:, 1])
    r_small = np.hypot(P[:, 0] - rod.center_distance, P[:, 1])
    big = (r_big <= rb) & (r_big >= 0.5 * rod.big_end_bore)
    small = (r_small <= rs) & (r_small >= 0.5 * rod.small_end_bore)
    shank = ((P[:, 0] > rb - spacing) & (P[:, 0] < rod.center_distance - rs + spacing)
             & (np.abs(P[:, 1]) <= 0.5 * rod.shank_width)
             & (np.abs(P[:, 2]) <= 0.5 * rod.shank_thickness)
             & (r_big >= 0.5 * rod.big_end_bore) & (r_small >= 0.5 * rod.small_end_bore))
    return P[big | small | shank]
