"""Designs of the library parts: the piston rod and the unknown objects (SPEC section 6).

Each design lists its mass model (signed solids, holes subtracted, exact) and its
collision model (solids only; rings as box segments so that bores stay open).  All
dimensions of the unknown parts are (assumed); every part has at least one graspable
width within the gripper's 5..65 mm opening.
"""

from __future__ import annotations

from dataclasses import dataclass

from models.parts.inertia import Solid, ring_segments
from models.specs import PISTON_ROD, PistonRodSpec

# Box segments per ring of the rod's collision model: the bores stay open (inscribed
# radius = bore radius), the outline is the n-gon inscribed in the OD (short of it by
# r (1 - cos(pi/n)) at the flats).  Fewer pieces = faster hydroelastic contact.
RING_SEGMENTS_BIG = 10
RING_SEGMENTS_SMALL = 8


@dataclass(frozen=True)
class PartDesign:
    name: str
    category: str  # see models.parts.spec.CATEGORIES
    material: str  # key of models.specs.DENSITY
    mass_solids: tuple[Solid, ...]
    collision_solids: tuple[Solid, ...]
    visual_obj: bool = False  # visual = an OBJ mesh of the mass model (true round rings)


def _plain(name, category, material, *solids) -> PartDesign:
    return PartDesign(name, category, material, tuple(solids), tuple(solids))


def _annulus(r_in, r_out, t, center=(0.0, 0.0, 0.0)) -> tuple[Solid, Solid]:
    return Solid("cylinder", (r_out, t), center), Solid("cylinder", (r_in, t), center, sign=-1)


def piston_rod_design(spec: PistonRodSpec = PISTON_ROD) -> PartDesign:
    """O at the big-end bore centre, mid-thickness; x towards the small end; z = bore axes.

    The I-shank is a box from the big end's outer circle to the small end's outer circle.
    """
    R, r = spec.big_end_od / 2, spec.small_end_od / 2
    t, D = spec.ring_thickness, spec.center_distance
    length = D - R - r
    shank = Solid("box", (length, spec.shank_width, spec.shank_thickness), (R + length / 2, 0, 0))
    mass = (
        *_annulus(spec.big_end_bore / 2, R, t),
        *_annulus(spec.small_end_bore / 2, r, t, (D, 0.0, 0.0)),
        shank,
    )
    collision = (
        *ring_segments(spec.big_end_bore / 2, R, t, n=RING_SEGMENTS_BIG),
        *ring_segments(spec.small_end_bore / 2, r, t, (D, 0.0, 0.0), n=RING_SEGMENTS_SMALL),
        shank,
    )
    return PartDesign("piston_rod", "piston_rod", "steel", mass, collision, visual_obj=True)


def unknown_designs() -> list[PartDesign]:
    """Mixed metal parts and toys (all dimensions (assumed)) [m]."""
    nut_in, nut_out, nut_t = 0.008, 0.015, 0.012
    ring_in, ring_out, ring_t = 0.012, 0.025, 0.015
    return [
        # L-angle: a horizontal and a vertical leg, 4 mm steel.
        _plain(
            "angle_steel", "metal", "steel",
            Solid("box", (0.040, 0.030, 0.004), (0.0, 0.0, 0.002)),
            Solid("box", (0.004, 0.030, 0.036), (-0.018, 0.0, 0.022)),
        ),
        # U-bracket: base and two flanges, 4 mm aluminium.
        _plain(
            "bracket_aluminium", "metal", "aluminium",
            Solid("box", (0.050, 0.030, 0.004), (0.0, 0.0, 0.002)),
            Solid("box", (0.004, 0.030, 0.026), (0.023, 0.0, 0.017)),
            Solid("box", (0.004, 0.030, 0.026), (-0.023, 0.0, 0.017)),
        ),
        # M10 bolt: head below z = 0, shaft along +z.
        _plain(
            "bolt_steel", "metal", "steel",
            Solid("cylinder", (0.0085, 0.007), (0.0, 0.0, -0.0035)),
            Solid("cylinder", (0.005, 0.045), (0.0, 0.0, 0.0225)),
        ),
        # Round nut with an open bore.
        PartDesign(
            "nut_steel", "metal", "steel",
            _annulus(nut_in, nut_out, nut_t),
            tuple(ring_segments(nut_in, nut_out, nut_t, n=8)),
            visual_obj=True,
        ),
        _plain("plate_aluminium", "metal", "aluminium", Solid("box", (0.060, 0.040, 0.006))),
        # Stepped short shaft along z.
        _plain(
            "shaft_steel", "metal", "steel",
            Solid("cylinder", (0.012, 0.050), (0.0, 0.0, 0.025)),
            Solid("cylinder", (0.008, 0.025), (0.0, 0.0, 0.0625)),
        ),
        _plain("block_abs", "plastic", "abs", Solid("box", (0.030, 0.030, 0.030))),
        _plain("brick_abs", "plastic", "abs", Solid("box", (0.048, 0.024, 0.019))),
        # Stacking ring (inner grasps possible).
        PartDesign(
            "ring_abs", "plastic", "abs",
            _annulus(ring_in, ring_out, ring_t),
            tuple(ring_segments(ring_in, ring_out, ring_t, n=12)),
            visual_obj=True,
        ),
        _plain("cylinder_beech", "wood", "beech", Solid("cylinder", (0.015, 0.040))),
        _plain("block_beech", "wood", "beech", Solid("box", (0.040, 0.040, 0.040))),
        # Arch: a beam on two legs.
        _plain(
            "arch_beech", "wood", "beech",
            Solid("box", (0.060, 0.030, 0.012), (0.0, 0.0, 0.026)),
            Solid("box", (0.015, 0.030, 0.020), (0.0225, 0.0, 0.010)),
            Solid("box", (0.015, 0.030, 0.020), (-0.0225, 0.0, 0.010)),
        ),
    ]


def all_designs() -> list[PartDesign]:
    return [piston_rod_design(), *unknown_designs()]
