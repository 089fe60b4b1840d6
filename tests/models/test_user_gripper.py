"""A user's gripper (``--gripper FILE.yaml`` / ``BINCELL_GRIPPER``): the file is validated
with errors naming the field, and a process started with it builds the plant's gripper,
the planner's footprints and the pneumatic model from that spec."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from diagrams.station import CellOptions, CellOptionsError, check_inner_grasp_fits
from models.gripper.user import GRIPPER_ENV, GripperSpecError, load_gripper_spec
from models.specs import GripperSpec

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "models" / "gripper" / "examples" / "long_jaws.yaml"


def test_example_loads_and_keeps_the_other_defaults():
    spec = load_gripper_spec(EXAMPLE)
    assert spec.jaw_size == (0.012, 0.014, 0.080)
    assert spec.opening_max == 0.080 and spec.grip_force == 80.0
    assert spec.palm_size == GripperSpec().palm_size  # not in the file
    assert spec.p_SG[2] == pytest.approx(0.080 + 0.080)


@pytest.mark.parametrize("text, words", [
    ("jaw_lenght: 0.08\n", ["unknown field", "jaw_lenght"]),
    ("grip_force: -5\n", ["grip_force", "> 0", "N per jaw"]),
    ("jaw_size: [0.01, 0.02]\n", ["jaw_size", "three sizes"]),
    ("opening_min: 0.07\n", ["opening_min", "opening_max"]),
    ("epsilon_p: 0.07\n", ["epsilon_p", "jaw length"]),
    ("- 1\n- 2\n", ["mapping"]),
    ("jaw_size: [0.01, 0.02\n", ["not valid YAML"]),
    ("friction: true\n", ["friction", "> 0"]),
])
def test_bad_files_name_the_quantity(tmp_path, text, words):
    path = tmp_path / "g.yaml"
    path.write_text(text)
    with pytest.raises(GripperSpecError) as info:
        load_gripper_spec(path)
    for word in words:
        assert word in str(info.value)


def test_missing_file(tmp_path):
    with pytest.raises(GripperSpecError, match="does not exist"):
        load_gripper_spec(tmp_path / "nope.yaml")


def test_inner_grasp_needs_jaws_that_fit_the_bore():
    check_inner_grasp_fits(GripperSpec())  # the cell's gripper fits the 36 mm bore
    check_inner_grasp_fits(load_gripper_spec(EXAMPLE))
    with pytest.raises(CellOptionsError, match="do not fit the rod's 36 mm big-end bore"):
        check_inner_grasp_fits(GripperSpec(jaw_size=(0.016, 0.024, 0.06)))
    with pytest.raises(CellOptionsError, match="do not reach"):
        check_inner_grasp_fits(GripperSpec(jaw_size=(0.005, 0.014, 0.06), opening_max=0.02))
    CellOptions(mode="unknown").validate()  # outer grasps: no bore to fit


PROBE = """
import json
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from diagrams.robot_plant import add_robot
from models.specs import GRIPPER
from systems.gripper.pneumatic_model import PneumaticParams
from systems.planner.types import PlannerParams
plant = MultibodyPlant(0.002)
robot = add_robot(plant, Parser(plant))
plant.Finalize()
ctx = plant.CreateDefaultContext()
jaw = plant.GetBodyByName("jaw_left")
shape = plant.GetCollisionGeometriesForBody(jaw)
X_SG = robot.gripper_frame.CalcPose(ctx, robot.sensor_frame)
print(json.dumps({"upper": robot.jaw_joints[0].position_upper_limits().tolist(),
                  "mass": jaw.default_mass(), "p_SG": X_SG.translation().tolist(),
                  "force": PneumaticParams().grip_force,
                  "epsilon_p": PlannerParams().epsilon_p, "spec_jaw": GRIPPER.jaw_size}))
"""


def _probe(env_gripper: str | None) -> dict:
    env = {k: v for k, v in os.environ.items() if k != GRIPPER_ENV}
    if env_gripper:
        env[GRIPPER_ENV] = env_gripper
    out = subprocess.run([sys.executable, "-c", PROBE], cwd=ROOT, env=env, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def test_a_process_with_the_gripper_builds_it_everywhere(tmp_path):
    spec = GripperSpec(jaw_size=(0.010, 0.014, 0.075), jaw_mass=0.07, opening_max=0.070,
                       grip_force=45.0, epsilon_p=0.012)
    path = tmp_path / "mine.yaml"
    path.write_text("jaw_size: [0.010, 0.014, 0.075]\njaw_mass: 0.07\nopening_max: 0.070\n"
                    "grip_force: 45.0\nepsilon_p: 0.012\n")
    default, mine = _probe(None), _probe(str(path))
    assert default["upper"] == [pytest.approx(GripperSpec().opening_max / 2)]
    assert mine["upper"] == [pytest.approx(spec.opening_max / 2)]  # the jaw joint's stroke
    assert mine["mass"] == pytest.approx(spec.jaw_mass)
    assert mine["p_SG"] == pytest.approx([0.0, 0.0, spec.palm_size[2] + spec.jaw_size[2]])
    assert mine["force"] == pytest.approx(45.0)  # the pneumatic model's stalled force
    assert mine["epsilon_p"] == pytest.approx(0.012)  # the planner's threshold on d_a
    assert default["p_SG"][2] == pytest.approx(0.14)


def test_cell_cli_rejects_a_bad_gripper_file(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("opening_max: 0\n")
    run = subprocess.run([sys.executable, "-m", "diagrams.cell", "--gripper", str(bad),
                          "--out", str(tmp_path / "out")], cwd=ROOT, capture_output=True,
                         text=True, env={k: v for k, v in os.environ.items()
                                         if k != GRIPPER_ENV})
    assert run.returncode == 2
    assert "opening_max must be a number > 0" in run.stderr
    assert not (tmp_path / "out" / "summary.json").exists()


def test_a_campaign_resumes_only_with_its_gripper(tmp_path):
    import dataclasses

    from diagrams.campaign import CONFIG_FILE, run_campaign
    from diagrams.campaign_trial import CampaignError, TrialSettings

    settings = TrialSettings(n_parts=1, max_time=1.0)
    config = {"experiment": "unknown-objects", "settings": settings.__dict__,
              "gripper": dataclasses.asdict(GripperSpec())}
    other = dict(config, gripper=dataclasses.asdict(GripperSpec(grip_force=90.0)))
    (tmp_path / CONFIG_FILE).write_text(json.dumps(other))
    with pytest.raises(CampaignError, match="another gripper"):
        run_campaign("unknown-objects", [0], settings, tmp_path, workers=1, resume=True,
                     progress=False, config=config)
