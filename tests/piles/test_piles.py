"""Seeded piles (paper Fig. 8): they settle inside the bin, deterministically, and the
settle time and real-time factor are reported."""

import dataclasses
import itertools

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

import diagrams.pile as pile_module
from diagrams.pile import (
    PILE_TYPES,
    PileConfig,
    PileError,
    PileNotSettled,
    add_parts,
    compose_parts,
    generate_pile,
)
from models.bins import bin_interior_bounds
from models.bins.placement import BinFitError, drop_poses, part_fits_bin
from models.parts import PART_LIBRARY, spec_from_design
from models.parts.inertia import Solid
from models.parts.library import PartDesign

LO, HI = bin_interior_bounds()
N_FAST = 6


def hull_W(pile):
    return [X.multiply(s.hull_points_O.T).T for X, s in zip(pile.X_WO, pile.specs)]


@pytest.fixture(scope="module", params=PILE_TYPES)
def settled(request):
    config = PileConfig(pile_type=request.param, n_parts=N_FAST, random_seed=3)
    return generate_pile(config, use_cache=False)


def test_pile_settles_inside_the_bin(settled, record_property):
    pile = settled
    c = pile.config
    assert len(pile.X_WO) == len(pile.specs) == len(pile.part_names) == c.n_parts
    assert pile.max_speed < c.speed_threshold
    assert 0 < pile.settle_time <= c.settle_time_budget
    # Compliant contact (E = 3 MPa): a rod resting on a ring edge penetrates about 1 mm.
    tol = 2e-3
    for name, spec, X, pts in zip(pile.part_names, pile.specs, pile.X_WO, hull_W(pile)):
        p_WBcm = X.multiply(spec.p_OBcm)
        assert np.all(p_WBcm >= LO) and np.all(p_WBcm <= HI), (name, p_WBcm)
        assert pts[:, 2].min() > LO[2] - tol, f"{name} below the floor"
        assert np.all(pts[:, :2] > LO[:2] - tol) and np.all(pts[:, :2] < HI[:2] + tol), name
    penetration = LO[2] - min(pts[:, 2].min() for pts in hull_W(pile))
    record_property("floor_penetration_mm", float(1e3 * penetration))
    record_property("settle_time_s", float(pile.settle_time))
    record_property("real_time_factor", float(pile.real_time_factor))
    print(
        f"\n{c.pile_type}: {c.n_parts} parts settled in {pile.settle_time:.1f} s simulated, "
        f"{pile.wall_time:.1f} s wall, real-time factor {pile.real_time_factor:.2f}, "
        f"max speed {pile.max_speed:.1e} m/s, floor penetration {1e3 * penetration:.2f} mm"
    )


def test_pile_types_draw_from_their_categories():
    rng = np.random.default_rng(0)
    expected = {
        "piston_rods": {"piston_rod"},
        "mixed_metal": {"metal"},
        "toys": {"plastic", "wood"},
        "mix": {"piston_rod", "metal", "plastic", "wood"},
    }
    for pile_type, categories in expected.items():
        names = compose_parts(pile_type, 200, PART_LIBRARY, rng)
        assert {PART_LIBRARY[n].category for n in names} == categories
    assert set(compose_parts("mixed_metal", 200, PART_LIBRARY, rng)) == {
        n for n, s in PART_LIBRARY.items() if s.category == "metal"
    }


def test_same_config_same_poses_other_seed_other_poses():
    config = PileConfig(pile_type="toys", n_parts=4, random_seed=11)
    a = generate_pile(config, use_cache=False)
    b = generate_pile(config, use_cache=False)
    c = generate_pile(dataclasses.replace(config, random_seed=12), use_cache=False)
    for Xa, Xb in zip(a.X_WO, b.X_WO):
        np.testing.assert_array_equal(Xa.GetAsMatrix4(), Xb.GetAsMatrix4())
    assert a.settle_time == b.settle_time
    assert not all(
        np.allclose(Xa.translation(), Xc.translation(), atol=1e-3) for Xa, Xc in zip(a.X_WO, c.X_WO)
    )


def test_cache_in_memory_and_on_disk(tmp_path, monkeypatch):
    monkeypatch.setattr(pile_module, "CACHE_DIR", tmp_path)
    monkeypatch.setattr(pile_module, "_MEMORY", {})
    config = PileConfig(pile_type="toys", n_parts=3, random_seed=5)
    first = generate_pile(config)
    assert not first.from_cache and len(list(tmp_path.glob("*.npz"))) == 1
    assert generate_pile(config) is first  # memory
    pile_module._MEMORY.clear()
    again = generate_pile(config)  # disk
    assert again.from_cache and again.part_names == first.part_names
    for X1, X2 in zip(first.X_WO, again.X_WO):
        np.testing.assert_allclose(X1.GetAsMatrix4(), X2.GetAsMatrix4(), atol=1e-15)
    other = generate_pile(dataclasses.replace(config, random_seed=6))
    assert not other.from_cache and len(list(tmp_path.glob("*.npz"))) == 2


def test_a_pile_without_time_to_settle_reports_instead_of_hanging():
    config = PileConfig(pile_type="piston_rods", n_parts=2, settle_time_budget=0.1)
    with pytest.raises(PileNotSettled, match="settle_time_budget=0.1") as info:
        generate_pile(config, use_cache=False)
    report = info.value.report
    assert not report.settled and report.max_speed > config.speed_threshold
    assert report.sim_time == pytest.approx(0.1)
    assert report.slowest_to_settle.startswith("part_0")


def _outside_first(monkeypatch, times: int):
    """drop_poses that put the first part 0.3 m beside the bin for its first ``times``
    calls (a part thrown over a wall), then the real poses."""
    real = pile_module.drop_poses
    calls = []

    def fake(specs, bounds, drop_height, rng, **kw):
        poses = real(specs, bounds, drop_height, rng, **kw)
        calls.append(rng)
        if len(calls) <= times:
            X = poses[0].GetAsMatrix4()
            X[0, 3] = LO[0] - 0.3
            poses[0] = type(poses[0])(X)
        return poses

    monkeypatch.setattr(pile_module, "drop_poses", fake)
    return calls


def test_a_part_that_falls_out_of_the_bin_is_dropped_again(monkeypatch):
    config = PileConfig(pile_type="toys", n_parts=2, random_seed=4)
    calls = _outside_first(monkeypatch, times=1)
    pile = generate_pile(config, use_cache=False)
    assert pile.redrops == 1 and len(calls) == 2
    for name, spec, X in zip(pile.part_names, pile.specs, pile.X_WO):
        p = X.multiply(spec.p_OBcm)
        assert np.all(p >= LO - 2e-3) and np.all(p <= HI), (name, p)
    # the new drop is seeded by (seed, wave, attempt): the same pile again
    calls.clear()
    again = generate_pile(config, use_cache=False)
    for X1, X2 in zip(pile.X_WO, again.X_WO):
        np.testing.assert_allclose(X1.GetAsMatrix4(), X2.GetAsMatrix4(), atol=1e-12)


def test_a_pile_that_keeps_losing_parts_names_the_part(monkeypatch):
    config = PileConfig(pile_type="toys", n_parts=2, random_seed=4, max_redrops=1)
    _outside_first(monkeypatch, times=10)
    with pytest.raises(PileNotSettled, match=r"last of 2 drops\): part part_00_\w+ fell out"):
        generate_pile(config, use_cache=False)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"pile_type": "gravel"}, "pile_type"),
        ({"n_parts": -3}, "n_parts"),
        ({"n_parts": 0}, "n_parts"),
        ({"n_parts": 2.5}, "n_parts"),
        ({"drop_height": -0.1}, "drop_height"),
        ({"settle_time_budget": 0.0}, "settle_time_budget"),
        ({"speed_threshold": -1.0}, "speed_threshold"),
        ({"parts_per_wave": 0}, "parts_per_wave"),
        ({"max_redrops": -1}, "max_redrops"),
    ],
)
def test_bad_pile_config_names_the_field(change, field):
    config = dataclasses.replace(PileConfig(), **change)
    with pytest.raises(PileError, match=rf"pile\.{field}"):
        generate_pile(config)


def _big_box_spec(size):
    design = PartDesign("slab", "user", "beech", (Solid("box", size),), (Solid("box", size),))
    return spec_from_design(design)


def test_parts_too_big_for_the_bin_are_rejected():
    assert part_fits_bin(PART_LIBRARY["piston_rod"], (LO, HI))
    assert part_fits_bin(_big_box_spec((0.25, 0.2, 0.02)), (LO, HI))
    slab = _big_box_spec((0.30, 0.05, 0.02))  # longer than the 0.28 m interior
    assert not part_fits_bin(slab, (LO, HI))
    with pytest.raises(BinFitError, match="'slab'.*cannot fit the bin"):
        drop_poses([slab], (LO, HI), 0.02, np.random.default_rng(0))


def test_drop_poses_do_not_overlap_and_lie_above_the_bin():
    rng = np.random.default_rng(7)
    specs = [PART_LIBRARY[n] for n in compose_parts("mix", 20, PART_LIBRARY, rng)]
    poses = drop_poses(specs, (LO, HI), 0.02, rng)
    boxes = []
    for X, s in zip(poses, specs):
        pts = X.multiply(s.hull_points_O.T).T
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        assert np.all(lo[:2] >= LO[:2] - 1e-9) and np.all(hi[:2] <= HI[:2] + 1e-9)
        assert lo[2] >= LO[2] + 0.02 - 1e-9
        boxes.append((lo, hi))
    for (lo1, hi1), (lo2, hi2) in itertools.combinations(boxes, 2):
        assert np.any(hi1 <= lo2 + 1e-9) or np.any(hi2 <= lo1 + 1e-9)


def test_drop_poses_start_above_parts_already_in_the_bin():
    rng = np.random.default_rng(8)
    specs = [PART_LIBRARY["block_beech"]] * 6
    top = LO[2] + 0.05
    occupied = [(np.array([LO[0], LO[1], LO[2]]), np.array([HI[0], HI[1], top]))]
    for X, s in zip(drop_poses(specs, (LO, HI), 0.01, rng, occupied=occupied), specs):
        assert X.multiply(s.hull_points_O.T)[2].min() >= top + 0.01 - 1e-9


def test_waves_pour_onto_settled_parts():
    config = PileConfig(pile_type="toys", n_parts=6, random_seed=2, parts_per_wave=3)
    pile = generate_pile(config, use_cache=False)
    assert pile.max_speed < config.speed_threshold and len(pile.X_WO) == 6
    for spec, X in zip(pile.specs, pile.X_WO):
        p = X.multiply(spec.p_OBcm)
        assert np.all(p >= LO) and np.all(p <= HI)


def test_add_parts_gives_unique_instance_names_and_free_bodies():
    plant = MultibodyPlant(0.0)
    names = ["piston_rod", "nut_steel", "piston_rod"]
    instances = add_parts(plant, Parser(plant), names, PART_LIBRARY)
    plant.Finalize()
    assert [plant.GetModelInstanceName(m) for m in instances] == [
        "part_00_piston_rod", "part_01_nut_steel", "part_02_piston_rod",
    ]
    for m in instances:
        (body,) = [plant.get_body(i) for i in plant.GetBodyIndices(m)]
        assert body.is_floating_base_body()
    with pytest.raises(PileError, match="'bogus'"):
        add_parts(MultibodyPlant(0.0), Parser(MultibodyPlant(0.0)), ["bogus"], PART_LIBRARY)


@pytest.mark.slow
@pytest.mark.parametrize("pile_type", PILE_TYPES)
def test_twenty_part_piles_settle(pile_type):
    config = PileConfig(pile_type=pile_type, n_parts=20, random_seed=1, settle_time_budget=15)
    pile = generate_pile(config, use_cache=False)
    assert pile.max_speed < config.speed_threshold
    for pts in hull_W(pile):
        assert pts[:, 2].min() > LO[2] - 2e-3
    print(f"\n{pile_type} x20: {pile.settle_time:.1f} s sim, RTF {pile.real_time_factor:.3f}")
