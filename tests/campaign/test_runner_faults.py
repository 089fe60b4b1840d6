"""Runner faults on a real cell: a part knocked out of the bin lands on the floor and is
reported lost where it lies; a part that slips during transfer leaves the jaws."""

import numpy as np
from pydrake.systems.analysis import Simulator

from diagrams.cell_run import account_for_parts, retire_floor_parts
from diagrams.pile import PileConfig, part_body
from diagrams.station import CellOptions, build_cell
from models.bins import bin_interior_bounds, inside_box
from systems.faults import FaultConfig, apply_runner_faults, knock_out_part, slip_part
from systems.faults.runner import FLOOR_DROP_HEIGHT, held_part
from systems.supervisor.state import Phase


def make_cell(n_parts, seed=2, mode="unknown", pile_type="toys"):
    cell = build_cell(CellOptions(pile=PileConfig(pile_type=pile_type, n_parts=n_parts,
                                                  random_seed=seed), mode=mode,
                                  estimation=False, random_seed=seed))
    sim = Simulator(cell.diagram)
    ctx = sim.get_mutable_context()
    cell.sleeper.sleep_all(ctx)
    sim.Initialize()
    return cell, sim, ctx


def advance(cell, sim, ctx, duration, until=None):
    period = cell.options.sleep.period
    t_end = ctx.get_time() + duration
    while ctx.get_time() < t_end - 1e-9:
        sim.AdvanceTo(min(ctx.get_time() + period, t_end))
        cell.sleeper.update(ctx)
        if until is not None and until():
            return True
    return False


def test_knock_out_lands_on_the_floor_and_is_reported_lost():
    cell, sim, ctx = make_cell(2)
    pc = cell.plant.GetMyContextFromRoot(ctx)
    event = knock_out_part(cell, ctx, np.random.default_rng(0))
    assert event["fault"] == "knock_out"
    assert not inside_box(np.array(event["p_W"]), bin_interior_bounds(), 0.01)
    m = cell.plant.GetModelInstanceByName(event["part"])
    advance(cell, sim, ctx, 0.8)
    p = cell.plant.EvalBodyPoseInWorld(pc, part_body(cell.plant, m)).translation()
    # it fell from FLOOR_DROP_HEIGHT and rests on the floor (top at z = 0), still outside
    assert 0.0 < p[2] < FLOOR_DROP_HEIGHT
    assert np.linalg.norm(p[:2] - event["p_W"][:2]) < 0.05
    acc = account_for_parts(cell, pc, set())
    assert [item["part"] for item in acc["lost"]] == [event["part"]]
    np.testing.assert_allclose(acc["lost"][0]["where"], p, atol=2e-3)
    assert len(acc["bin"]) + len(acc["lost"]) == acc["total"] == 2


def test_runner_faults_off_or_idle_do_nothing():
    cell, sim, ctx = make_cell(1)
    rng = np.random.default_rng(0)
    assert apply_runner_faults(cell, ctx, 0.0, None, rng) == []
    # slip is only drawn while transferring, and nothing is held at the start
    assert apply_runner_faults(cell, ctx, 0.0, FaultConfig(names=["slip"],
                                                           rates={"slip": 1e6}), rng) == []
    assert slip_part(cell, ctx) is None


def test_slip_during_transfer_leaves_the_jaws():
    cell, sim, ctx = make_cell(1, seed=0, pile_type="piston_rods")
    pc = cell.plant.GetMyContextFromRoot(ctx)
    sup_ctx = cell.supervisor.GetMyContextFromRoot(ctx)
    config = FaultConfig(names=["slip"], rates={"slip": 1e6}, random_seed=0)  # at once
    rng = np.random.default_rng(0)

    def transferring():  # carried high enough that the slip's drop stays above the floor
        return cell.supervisor.get_state(sup_ctx).phase is Phase.TRANSFER \
            and held_part(cell, pc) is not None \
            and cell.robot.gripper_frame.CalcPoseInWorld(pc).translation()[2] > 0.2

    assert advance(cell, sim, ctx, 10.0, until=transferring)
    m = held_part(cell, pc)
    p0 = cell.plant.EvalBodyPoseInWorld(pc, part_body(cell.plant, m)).translation()
    d0 = np.linalg.norm(p0 - cell.robot.gripper_frame.CalcPoseInWorld(pc).translation())
    events = apply_runner_faults(cell, ctx, ctx.get_time(), config, rng)
    assert [e["fault"] for e in events] == ["slip"]
    advance(cell, sim, ctx, 0.5)
    assert cell.plant.GetModelInstanceByName(events[0]["part"]) == m
    p = cell.plant.EvalBodyPoseInWorld(pc, part_body(cell.plant, m)).translation()
    p_WG = cell.robot.gripper_frame.CalcPoseInWorld(pc).translation()
    assert np.linalg.norm(p - p_WG) > d0 + 0.05  # no longer carried along
    assert p[2] < p0[2] - 0.05  # it fell (onto whatever lay below: floor, bin or pile)
    acc = account_for_parts(cell, pc, set())
    assert acc["gripper"] == [] and acc["total"] == 1


def test_a_part_on_the_floor_is_locked_where_it_lies_and_reported_lost():
    """``retire_floor_parts``: a part knocked onto the floor is locked where it lies (a
    discrete plant's explicit gyroscopic terms let a part spinning on the floor gain speed
    without bound: unknown-objects seed 15 went to NaN), logged with its place, and stays
    "lost" there; the part in the bin is left alone."""
    cell, sim, ctx = make_cell(2)
    pc = cell.plant.GetMyContextFromRoot(ctx)
    event = knock_out_part(cell, ctx, np.random.default_rng(0))
    advance(cell, sim, ctx, 0.8)
    assert retire_floor_parts(cell, ctx, 0.8, floor := []) == floor
    assert [e["part"] for e in floor] == [event["part"]]
    body = part_body(cell.plant, cell.plant.GetModelInstanceByName(event["part"]))
    p0 = cell.plant.EvalBodyPoseInWorld(pc, body).translation()
    np.testing.assert_allclose(floor[0]["where"], p0, atol=1e-3)
    assert retire_floor_parts(cell, ctx, 0.9, floor) == []  # logged once
    cell.sleeper.wake(ctx, [body.model_instance()])  # retired parts are never woken
    advance(cell, sim, ctx, 0.5)
    np.testing.assert_allclose(cell.plant.EvalBodyPoseInWorld(pc, body).translation(), p0,
                               atol=1e-9)
    assert np.allclose(cell.plant.EvalBodySpatialVelocityInWorld(pc, body).get_coeffs(), 0.0)
    acc = account_for_parts(cell, pc, set())
    assert [item["part"] for item in acc["lost"]] == [event["part"]]
    assert len(acc["bin"]) == 1
