"""Fault LeafSystems: FixValue inputs, Eval outputs, seeded schedules and typed errors."""

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.sensors import ImageDepth32F

from models.specs import FT_SENSOR, GRIPPER, KINECT, RX60
from systems.faults import (
    DepthSpikes,
    FaultConfig,
    FaultConfigError,
    FaultTypeError,
    FrameDropper,
    FtSpikes,
    PlanSabotage,
    sabotage_pose,
)
from systems.faults.plan_sabotage import Sabotage
from systems.planner.types import BestPose, GraspPose, PlanStatus

W, H = 64, 48


def depth_image(seed=0, invalid_fraction=0.1):
    rng = np.random.default_rng(seed)
    d = rng.uniform(0.9, 1.1, size=(H, W)).astype(np.float32)
    d[rng.random((H, W)) < invalid_fraction] = np.nan
    img = ImageDepth32F(W, H)
    img.mutable_data[:, :, 0] = d
    return img, d


def eval_depth(system, image, t):
    ctx = system.CreateDefaultContext()
    ctx.SetTime(t)
    system.depth_input.FixValue(ctx, image)
    out = system.depth_output.Eval(ctx)
    return np.array(out.data[:, :, 0]), bool(system.faulted_output.Eval(ctx)[0])


def frame_times(n):
    return (np.arange(n) + 0.5) / KINECT.rate_hz


def test_frame_dropper_all_or_nothing():
    image, d = depth_image()
    out, hit = eval_depth(FrameDropper(1.0, 3), image, 0.4)
    assert hit and np.all(np.isnan(out))  # a lost frame is invalid data, not zeros
    out, hit = eval_depth(FrameDropper(0.0, 3), image, 0.4)
    assert not hit
    np.testing.assert_array_equal(np.isnan(out), np.isnan(d))
    np.testing.assert_array_equal(out[~np.isnan(d)], d[~np.isnan(d)])


def test_frame_dropper_rate_and_replay():
    rate, n = 0.3, 3000
    a, b, c = FrameDropper(rate, 7), FrameDropper(rate, 7), FrameDropper(rate, 8)
    ha = np.array([a.faulted(t)[0] for t in frame_times(n)])
    hb = np.array([b.faulted(t)[0] for t in frame_times(n)])
    hc = np.array([c.faulted(t)[0] for t in frame_times(n)])
    np.testing.assert_array_equal(ha, hb)  # the same seed replays the same schedule
    assert not np.array_equal(ha, hc)
    sigma = np.sqrt(rate * (1 - rate) / n)
    assert abs(ha.mean() - rate) < 4 * sigma
    # one decision per frame: every instant inside a frame agrees with its centre
    t0 = 10.5 / KINECT.rate_hz
    offsets = np.linspace(-0.49, 0.49, 9) / KINECT.rate_hz
    assert len({a.faulted(t0 + dt)[0] for dt in offsets}) == 1


def test_depth_spikes_hit_valid_pixels_only():
    fraction, magnitude = 0.05, 0.3
    image, d = depth_image(1)
    out, hit = eval_depth(DepthSpikes(1.0, fraction, magnitude, 2), image, 1.0)
    valid = ~np.isnan(d)
    assert hit
    np.testing.assert_array_equal(np.isnan(out), ~valid)  # invalid stays invalid
    changed = valid & (out != d)
    assert changed.sum() == round(fraction * valid.sum())
    assert np.max(np.abs(out - d)[valid]) <= magnitude + 1e-6


def test_ft_spikes_magnitude_and_rate():
    force, torque = 80.0, 4.0
    s = FtSpikes(1.0, force, torque, 5)
    ctx = s.CreateDefaultContext()
    w = np.array([1.0, -2.0, 9.0, 0.1, 0.2, -0.3])
    s.wrench_input.FixValue(ctx, w)
    ctx.SetTime(0.0101)
    dw = s.wrench_output.Eval(ctx) - w
    assert np.linalg.norm(dw[:3]) == pytest.approx(force)  # layout [f; tau]
    assert np.linalg.norm(dw[3:]) == pytest.approx(torque)
    assert s.faulted_output.Eval(ctx)[0] == 1.0
    rate, n = 0.01, 20000
    sparse = FtSpikes(rate, force, torque, 5)
    t = (np.arange(n) + 0.5) / FT_SENSOR.rate_hz
    hits = np.array([np.any(sparse.spike_at(ti)) for ti in t])
    assert abs(hits.mean() - rate) < 4 * np.sqrt(rate * (1 - rate) / n)
    clean = FtSpikes(0.0, force, torque, 5)
    ctx = clean.CreateDefaultContext()
    clean.wrench_input.FixValue(ctx, w)
    np.testing.assert_array_equal(clean.wrench_output.Eval(ctx), w)


def best_pose(seq=3):
    X = RigidTransform([0.45, 0.1, 0.08])
    X_grasp = RigidTransform([0.45, 0.1, 0.06])
    pose = GraspPose(u=320.0, v=240.0, phi=0.2, z=1.0, d_a=0.03, approach_depth=0.02,
                     score=0.01, width=0.03, p_CG=np.array([0.0, 0.0, 1.0]), X_WG=X,
                     X_WG_grasp=X_grasp)
    return BestPose(PlanStatus.FOUND, pose, seq, 0.018, 0.01, 0.008)


def arm_reach():
    """Shoulder to jaw tips, fully stretched: an upper bound of the RX60's reach [m]."""
    return RX60.a2 + RX60.d3 + RX60.d4 + RX60.d6 + FT_SENSOR.thickness \
        + GRIPPER.palm_size[2] + GRIPPER.jaw_size[2]


def eval_plan(system, best):
    ctx = system.CreateDefaultContext()
    system.best_pose_input.FixValue(ctx, AbstractValue.Make(best))
    return system.best_pose_output.Eval(ctx), system.sabotage_output.Eval(ctx)[0]


def test_plan_sabotage_no_candidate_and_unreachable():
    out, kind = eval_plan(PlanSabotage(1.0, 0.0), best_pose())
    assert out.status is PlanStatus.NO_CANDIDATE and out.pose is None and kind == 1
    out, kind = eval_plan(PlanSabotage(0.0, 1.0, (2.0, 0.0, 0.0)), best_pose())
    assert out.status is PlanStatus.FOUND and kind == 2
    p_shoulder = np.array([0.0, 0.0, RX60.d1])
    for X in (out.pose.X_WG, out.pose.X_WG_grasp):
        assert np.linalg.norm(X.translation() - p_shoulder) > arm_reach()
    np.testing.assert_allclose(out.pose.X_WG.translation(),
                               best_pose().pose.X_WG.translation() + [2.0, 0.0, 0.0])
    out, kind = eval_plan(PlanSabotage(0.0, 0.0), best_pose())
    assert kind == 0 and out.status is PlanStatus.FOUND and out.message == ""
    np.testing.assert_array_equal(out.pose.X_WG.GetAsMatrix4(),
                                  best_pose().pose.X_WG.GetAsMatrix4())


def test_plan_sabotage_leaves_unanswered_and_empty_plans():
    s = PlanSabotage(1.0, 0.0)
    assert s.decide(0) is Sabotage.NONE  # no request yet
    empty = BestPose(PlanStatus.NO_CANDIDATE, None, 4, 0.02, 0.01, 0.01)
    out, kind = eval_plan(s, empty)
    assert kind == 0 and out.status is PlanStatus.NO_CANDIDATE and out.message == ""


def test_plan_sabotage_per_request_schedule():
    s = PlanSabotage(0.2, 0.3, random_seed=11)
    kinds = [s.decide(k) for k in range(1, 4001)]
    assert kinds == [PlanSabotage(0.2, 0.3, random_seed=11).decide(k) for k in range(1, 4001)]
    n = len(kinds)
    for kind, p in ((Sabotage.NO_CANDIDATE, 0.2), (Sabotage.UNREACHABLE, 0.3)):
        assert abs(kinds.count(kind) / n - p) < 4 * np.sqrt(p * (1 - p) / n)


def test_typed_errors():
    with pytest.raises(FaultConfigError, match="probability"):
        FrameDropper(1.5)
    with pytest.raises(FaultConfigError, match="magnitude"):
        DepthSpikes(0.5, 0.01, 0.0)
    with pytest.raises(FaultConfigError, match="force"):
        FtSpikes(0.1, -1.0, 1.0)
    with pytest.raises(FaultConfigError, match="sum to <= 1"):
        PlanSabotage(0.6, 0.6)
    with pytest.raises(FaultConfigError, match="offset_W"):
        PlanSabotage(0.1, 0.1, (1.0, 2.0))
    with pytest.raises(FaultTypeError, match="BestPose"):
        sabotage_pose("pose", Sabotage.NO_CANDIDATE, np.zeros(3))
    with pytest.raises(FaultConfigError, match="fault name"):
        FaultConfig(names=["gremlins"])
    with pytest.raises(FaultConfigError, match="probability"):
        FaultConfig(names=["dropped_frames"], rates={"dropped_frames": 2.0})
    with pytest.raises(FaultConfigError, match=">= 0"):
        FaultConfig(names=["slip"], rates={"slip": -1.0})
    with pytest.raises(FaultConfigError, match="must be a number"):
        FaultConfig.parse("slip=often")
    with pytest.raises(FaultTypeError, match="list of str"):
        FaultConfig(names="slip")


def test_config_parse_and_rates():
    c = FaultConfig.parse("dropped_frames, slip=0.3", random_seed=4)
    assert c.names == ["dropped_frames", "slip"] and c.random_seed == 4
    assert c.rate("slip") == 0.3
    assert 0 < c.rate("dropped_frames") <= 1  # the documented default
    assert c.rate("ft_spikes") == 0.0  # not enabled


def test_config_loads_from_yaml():
    from pydrake.common.yaml import yaml_load_typed

    c = yaml_load_typed(schema=FaultConfig, data="names: [ft_spikes, knock_out]\n"
                        "rates: {ft_spikes: 0.05}\nrandom_seed: 9\n")
    c.validate()
    assert c.rate("ft_spikes") == 0.05 and c.enabled("knock_out") and c.random_seed == 9
