"""The bin and the drop bin: welded box bins generated from ``LAYOUT`` (see generate.py)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex

from models.bins.generate import (
    BIN_SDF,
    DROP_BIN_SDF,
    BinGeometry,
    bin_geometry,
    bin_sdf,
    drop_bin_geometry,
)
from models.specs import LAYOUT, CellLayout


@dataclass(frozen=True)
class BinModels:
    """Model instances of the welded bins and the interior boxes used for checks."""

    bin: ModelInstanceIndex
    drop_bin: ModelInstanceIndex
    bin_interior: tuple[np.ndarray, np.ndarray]  # (lo, hi) in W [m]
    drop_bin_interior: tuple[np.ndarray, np.ndarray]  # (lo, hi) in W [m]


def _interior(g: BinGeometry) -> tuple[np.ndarray, np.ndarray]:
    cx, cy = g.center_xy
    ix, iy = g.inner_size
    lo = np.array([cx - ix / 2, cy - iy / 2, g.floor_top_z])
    hi = np.array([cx + ix / 2, cy + iy / 2, g.floor_top_z + g.wall_height])
    return lo, hi


def bin_interior_bounds(layout: CellLayout = LAYOUT) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned interior box of the bin: (lo, hi) corners in W [m], z from the
    floor's top face to the wall tops."""
    return _interior(bin_geometry(layout))


def drop_bin_interior_bounds(layout: CellLayout = LAYOUT) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned interior box of the drop bin: (lo, hi) corners in W [m]."""
    return _interior(drop_bin_geometry(layout))


# a part's frame origin this far outside a bin's interior still counts as in the bin (a long
# part's origin may lie at its end, next to a wall) [m]
INSIDE_MARGIN = 0.01


def inside_box(p_W: np.ndarray, bounds: tuple[np.ndarray, np.ndarray], margin: float = 0.0):
    """True where the points ``p_W`` (3,) or (N, 3) lie inside ``bounds`` grown by
    ``margin`` [m]."""
    lo, hi = bounds
    p = np.atleast_2d(p_W)
    ok = np.all((p >= lo - margin) & (p <= hi + margin), axis=1)
    return ok if np.ndim(p_W) == 2 else bool(ok[0])


def _add_one(plant: MultibodyPlant, parser: Parser, g: BinGeometry, default_file, is_default):
    if is_default:
        (instance,) = parser.AddModels(str(default_file))
    else:
        (instance,) = parser.AddModelsFromString(bin_sdf(g), "sdf")
    body = plant.GetBodyByName(g.name, instance)
    X_WB = RigidTransform([g.center_xy[0], g.center_xy[1], 0.0])
    plant.WeldFrames(plant.world_frame(), body.body_frame(), X_WB)
    return instance


def add_bins(plant: MultibodyPlant, parser: Parser, layout: CellLayout = LAYOUT) -> BinModels:
    """Add the bin and the drop bin, welded to the world, to ``plant`` (not finalized).

    With the default ``LAYOUT`` the committed SDF files are parsed; another layout is
    generated on the fly.
    """
    is_default = layout == LAYOUT
    bin_instance = _add_one(plant, parser, bin_geometry(layout), BIN_SDF, is_default)
    drop_instance = _add_one(plant, parser, drop_bin_geometry(layout), DROP_BIN_SDF, is_default)
    return BinModels(
        bin=bin_instance,
        drop_bin=drop_instance,
        bin_interior=bin_interior_bounds(layout),
        drop_bin_interior=drop_bin_interior_bounds(layout),
    )


__all__ = [
    "BinModels",
    "add_bins",
    "bin_interior_bounds",
    "drop_bin_interior_bounds",
    "inside_box",
]
