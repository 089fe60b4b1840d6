"""``python -m diagrams.plan_grasp`` on .npy (metres) and 16-bit PNG (millimetres) images."""

import json
import math

import cv2
import numpy as np
import pytest

from diagrams.plan_grasp import main
from systems.planner.synthetic import Box, Ring, render
from tests.planner.helpers import Z_FLOOR, bin_walls

BOX = Box(0.03, 0.02, 0.03, 0.06, 0.5, Z_FLOOR - 0.04, Z_FLOOR)


@pytest.fixture
def scene(tmp_path, intrinsics, X_WC):
    depth = render(bin_walls() + [BOX, Ring(-0.06, -0.03, 0.028, 0.02, Z_FLOOR - 0.02, Z_FLOOR)],
                   intrinsics, Z_FLOOR)
    depth[:5] = np.nan
    np.save(tmp_path / "depth.npy", depth[:, :, None])  # H x W x 1 accepted
    png = np.nan_to_num(depth * 1000.0, nan=0.0).round().astype(np.uint16)
    cv2.imwrite(str(tmp_path / "depth.png"), png)
    camera = {"fx": intrinsics.fx, "fy": intrinsics.fy, "cx": intrinsics.cx,
              "cy": intrinsics.cy, "width": intrinsics.width, "height": intrinsics.height,
              "X_WC": X_WC.GetAsMatrix4().tolist()}
    (tmp_path / "camera.json").write_text(json.dumps(camera))
    (tmp_path / "pose.json").write_text(json.dumps({"X_WC": camera["X_WC"]}))
    return tmp_path


def test_npy_with_camera_json_and_bin_roi(scene, capsys):
    out = scene / "out"
    assert main([str(scene / "depth.npy"), "--camera", str(scene / "camera.json"),
                 "--bin-roi", "--max-poses", "3", "--out", str(out)]) == 0
    data = json.loads((out / "poses.json").read_text())
    assert data["status"] == "found" and data["poses"]
    best = data["poses"][0]
    for key in ("u", "v", "phi", "d_a", "score", "X_WG"):
        assert key in best
    assert best["d_a"] == pytest.approx(0.04, abs=1e-3)
    assert abs(math.remainder(best["phi"] - BOX.yaw, math.pi)) < math.radians(3)
    assert np.asarray(best["X_WG"]).shape == (4, 4)
    scores = [p["score"] for p in data["poses"]]
    assert scores == sorted(scores, reverse=True)
    assert (out / "fig2.png").stat().st_size > 10_000 and (out / "fig3.png").stat().st_size > 5_000
    assert json.loads(capsys.readouterr().out.strip().splitlines()[-1])["status"] == "found"


def test_png_millimetres_with_flags_inner_and_roi(scene, intrinsics):
    out = scene / "out_png"
    argv = [str(scene / "depth.png"), "--fx", str(intrinsics.fx), "--fy", str(intrinsics.fy),
            "--cx", str(intrinsics.cx), "--cy", str(intrinsics.cy), "--inner",
            "--roi", "250", "190", "390", "290", "--camera-pose", str(scene / "pose.json"),
            "--out", str(out)]
    assert main(argv) == 0
    data = json.loads((out / "poses.json").read_text())
    assert data["mode"] == "inner" and data["status"] == "found"
    best = data["poses"][0]
    u_ring = intrinsics.fx * -0.06 / (Z_FLOOR - 0.02) + intrinsics.cx
    v_ring = intrinsics.fy * -0.03 / (Z_FLOOR - 0.02) + intrinsics.cy
    assert math.hypot(best["u"] - u_ring, best["v"] - v_ring) < 2.0
    assert best["d_a"] == pytest.approx(0.02, abs=2e-3)  # 1 mm PNG steps
    assert "X_WG" in best


def test_bad_file_is_reported(tmp_path):
    np.save(tmp_path / "bad.npy", np.ones((4, 4), np.int32))
    with pytest.raises(SystemExit):
        main([str(tmp_path / "bad.npy"), "--fx", "1", "--fy", "1", "--cx", "1", "--cy", "1",
              "--out", str(tmp_path)])
