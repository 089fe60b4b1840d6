"""python -m diagrams.capture: argument errors, the park pose, and a small capture."""

import json

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.framework import DiagramBuilder

from diagrams.capture import (
    PARK_Q,
    CaptureError,
    capture,
    main,
    parse_args,
    resolve_pile_type,
)
from diagrams.kinect import add_kinect
from models.specs import LAYOUT


@pytest.mark.parametrize("alias, pile", [("rods", "piston_rods"), ("metal", "mixed_metal"),
                                         ("toys", "toys"), ("mix", "mix"), ("mixed", "mix"),
                                         ("mixed_metal", "mixed_metal")])
def test_pile_aliases(alias, pile):
    assert resolve_pile_type(alias) == pile


@pytest.mark.parametrize("argv, message", [
    (["--pile", "gears", "--out", "x"], "--pile must be one of"),
    (["--parts", "0", "--out", "x"], "--parts must be >= 1"),
    (["--seed", "-2", "--out", "x"], "--seed must be >= 0"),
    (["--parts", "many", "--out", "x"], "invalid int value"),
    (["--pile", "mix"], "--out"),
])
def test_bad_arguments_exit_with_a_message(argv, message, capsys):
    with pytest.raises(SystemExit) as e:
        parse_args(argv)
    assert e.value.code == 2
    assert message in capsys.readouterr().err
    with pytest.raises(CaptureError):
        resolve_pile_type("gears")


def test_out_must_not_be_a_file(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("")
    with pytest.raises(SystemExit):
        parse_args(["--out", str(f)])
    assert "--out must be a directory" in capsys.readouterr().err


def _raw_depth(with_robot: bool) -> np.ndarray:
    from diagrams.plant_config import cell_plant_config
    from diagrams.robot_plant import add_robot
    from models.bins import add_bins

    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(cell_plant_config(), builder)
    parser = Parser(plant)
    robot = add_robot(plant, parser) if with_robot else None
    add_bins(plant, parser)
    plant.Finalize()
    chain = add_kinect(builder, plant, scene_graph)
    context = builder.Build().CreateDefaultContext()
    if robot is not None:
        plant.SetPositions(plant.GetMyMutableContextFromRoot(context), robot.rx60,
                           np.array(PARK_Q))
    return np.array(chain.depth_raw.Eval(chain.sensor.GetMyContextFromRoot(context))
                    .data[:, :, 0]), chain


def test_parked_robot_hides_neither_the_bin_nor_the_markers():
    with_robot, chain = _raw_depth(True)
    without, _ = _raw_depth(False)
    changed = ~np.isclose(with_robot, without, equal_nan=True)
    assert changed.any()  # the robot is in the image (its base) ...
    k, X_WC = chain.intrinsics, chain.X_WC_value
    (x, y), (sx, sy) = LAYOUT.bin_center_xy, LAYOUT.bin_inner_size
    corners = [[x + a * sx / 2, y + b * sy / 2, LAYOUT.bin_floor_top_z + LAYOUT.bin_wall_height]
               for a in (-1, 1) for b in (-1, 1)]
    uv = k.project_world(X_WC, np.array(corners + list(LAYOUT.markers)))
    u0, v0 = np.floor(uv[:, :2].min(axis=0)).astype(int) - 10
    u1, v1 = np.ceil(uv[:, :2].max(axis=0)).astype(int) + 10
    assert not changed[max(v0, 0):v1, max(u0, 0):u1].any()  # ... but not over the work area


def test_small_capture_writes_every_file(tmp_path):
    summary = capture("piston_rods", 2, 3, tmp_path)
    depth = np.load(tmp_path / "depth.npy")
    assert depth.dtype == np.float32 and depth.shape == (480, 640)
    assert not (depth == 0).any() and not np.isinf(depth).any()
    assert 0.5 < np.isfinite(depth).mean() <= 1.0
    camera = json.loads((tmp_path / "camera.json").read_text())
    assert camera["fx"] == 580.0 and camera["cx"] == 319.5 and camera["width"] == 640
    assert np.allclose(np.array(camera["X_WC"])[:3, 3], LAYOUT.p_WC)
    assert camera["marker_fit"]["status"] == "bias_and_scale"
    assert max(abs(r) for r in camera["marker_fit"]["residuals"]) < 1e-3
    parts = json.loads((tmp_path / "parts.json").read_text())
    assert [p["model"] for p in parts] == ["piston_rod", "piston_rod"]
    (x, y), (sx, sy) = LAYOUT.bin_center_xy, LAYOUT.bin_inner_size
    for p in parts:  # the parts lie in the bin
        X = np.array(p["X_WO"])
        assert abs(X[0, 3] - x) < sx / 2 and abs(X[1, 3] - y) < sy / 2
        assert LAYOUT.bin_floor_top_z < X[2, 3] < LAYOUT.bin_floor_top_z + LAYOUT.bin_wall_height
    # ... and they show in the image: bin pixels clearly above the bin floor
    corners = np.array([[x - sx / 2, y + sy / 2, 0.0], [x + sx / 2, y - sy / 2, 0.0]])
    (u0, v0, _), (u1, v1, _) = [chain_pixel(camera, c) for c in corners]
    roi = depth[int(v0) + 5:int(v1) - 5, int(u0) + 5:int(u1) - 5]
    z_floor = LAYOUT.p_WC[2] - LAYOUT.bin_floor_top_z
    assert np.nanmedian(roi) == pytest.approx(z_floor, abs=0.003)  # mostly floor
    assert (roi < z_floor - 0.008).sum() > 500  # two rods of ~0.0035 m^2 top area
    html = (tmp_path / "scene.html").read_text()
    assert html.startswith("<!DOCTYPE html>") or "<html" in html[:200]
    assert summary["n_parts"] == 2
    assert (tmp_path / "depth.png").stat().st_size > 1000


def chain_pixel(camera: dict, p_W: np.ndarray):
    X_WC = np.array(camera["X_WC"])
    p_C = X_WC[:3, :3].T @ (p_W - X_WC[:3, 3])
    return (camera["fx"] * p_C[0] / p_C[2] + camera["cx"],
            camera["fy"] * p_C[1] / p_C[2] + camera["cy"], p_C[2])


def test_main_prints_a_json_summary(tmp_path, capsys):
    assert main(["--pile", "rods", "--parts", "2", "--seed", "3", "--out",
                 str(tmp_path)]) == 0
    assert json.loads(capsys.readouterr().out.strip().splitlines()[-1])["pile_type"] \
        == "piston_rods"


def test_a_pile_that_cannot_be_made_is_a_clear_error(tmp_path, capsys, monkeypatch):
    import diagrams.pile as pile

    def refuse(config, *args, **kwargs):
        raise pile.PileError(f"pile.n_parts={config.n_parts} parts do not fit the bin")

    monkeypatch.setattr(pile, "generate_pile", refuse)
    assert main(["--pile", "rods", "--parts", "500", "--out", str(tmp_path)]) == 1
    assert "error: pile.n_parts=500" in capsys.readouterr().err
