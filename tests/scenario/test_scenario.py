"""Scenario YAML: shipped files load, seeds propagate, and every bad input is a typed
error naming the field and what was expected (issue 2, section 7)."""

import textwrap

import pytest

from diagrams.pile import PILE_TYPES
from diagrams.scenario import (
    Scenario,
    ScenarioError,
    available_scenarios,
    load_scenario,
    load_scenario_text,
)

BOX_SDF = """<?xml version="1.0"?><sdf version="1.7"><model name="m"><link name="l">
<inertial><mass>0.2</mass><inertia><ixx>1e-4</ixx><iyy>1e-4</iyy><izz>1e-4</izz>
<ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia></inertial>
<collision name="c"><geometry><box><size>{x} 0.03 0.03</size></box></geometry></collision>
</link></model></sdf>"""


def test_shipped_scenarios():
    names = available_scenarios()
    assert {"default", "unknown_objects"} <= set(names)
    default = load_scenario()
    assert (default.mode, default.grasp) == ("known", "inner")
    assert default.pile.pile_type == "piston_rods"
    assert default.known_part == "piston_rod"
    unknown = load_scenario("unknown_objects")
    assert (unknown.mode, unknown.grasp, unknown.pile.pile_type) == ("unknown", "outer", "mix")
    per_type = {load_scenario(f"pile_{t}").pile.pile_type for t in PILE_TYPES}
    assert per_type == set(PILE_TYPES)
    for name in names:
        assert isinstance(load_scenario(name), Scenario)


def test_random_seed_seeds_the_pile_and_derives_component_seeds():
    s = load_scenario_text("random_seed: 42\npile: {pile_type: toys, n_parts: 3}\n")
    assert s.pile.random_seed == 42 and s.pile.n_parts == 3
    t = load_scenario_text("random_seed: 43\n")
    assert s.seed_for("kinect") == load_scenario_text("random_seed: 42\n").seed_for("kinect")
    assert s.seed_for("kinect") != s.seed_for("estimator")
    assert s.seed_for("kinect") != t.seed_for("kinect")


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        ("pile: {pile_type: gravel}", r"pile\.pile_type must be one of .*'gravel'"),
        ("pile: {n_parts: -2}", r"pile\.n_parts must be >= 1, got -2"),
        ("pile: {n_parts: six}", r"pile\.n_parts must be of type int, got 'six'"),
        ("pile: {n_parts: 2.5}", r"pile\.n_parts must be of type int"),
        ("pile: {drop_height: high}", r"pile\.drop_height must be of type float"),
        ("pile: {n_partz: 3}", r"unknown key 'pile\.n_partz'; expected one of \[.*'n_parts'"),
        ("cycle: 3", r"unknown key 'cycle'; expected one of"),
        ("cycles: ten", r"cycles must be of type int, got 'ten'"),
        ("cycles: 0", r"cycles must be >= 1"),
        ("rearrangements: -1", r"rearrangements must be >= 0, got -1"),
        ("rearrangements: two", r"rearrangements must be of type int"),
        ("mode: guess", r"mode must be one of \('known', 'unknown'\)"),
        ("grasp: pinch", r"grasp must be one of"),
        ("known_part: sprocket", r"known_part must be one of .*'sprocket'"),
        ("pile: 3", r"pile must be a mapping"),
        ("pile: {random_seed: 3}", r"pile\.random_seed is set from the top-level random_seed"),
        ("mode: [known", r"expected valid YAML"),
        ("kinect: {noise: {axiall: true}}", r"unknown key 'kinect\.noise\.axiall'"),
        ("kinect: {n_average: many}", r"kinect\.n_average must be of type int"),
        ("kinect: {n_average: 0}", r"kinect: .*n_average"),
        ("kinect: {random_seed: 1}", r"kinect\.random_seed is set from the top-level"),
        ("- 1\n- 2", r"must be a mapping"),
    ],
)
def test_bad_values_name_the_field(text, pattern):
    with pytest.raises(ScenarioError, match=pattern):
        load_scenario_text(text, "test.yaml")


def test_cell_options_mirror_the_scenario():
    from diagrams.scenario import cell_options

    s = load_scenario("unknown_objects")
    options = cell_options(s)
    assert options.pile == s.pile and options.kinect == s.kinect
    assert (options.mode, options.cycles, options.estimation) == ("unknown", s.cycles, False)
    assert options.random_seed == s.random_seed and options.user_parts_dir is None
    assert options.rearrangements == s.rearrangements
    options.validate()


def test_missing_scenario_and_file():
    with pytest.raises(ScenarioError, match=r"'nope': expected one of \[.*'default'"):
        load_scenario("nope")
    with pytest.raises(ScenarioError, match=r"missing\.yaml: expected an existing YAML file"):
        load_scenario("/tmp/definitely/missing.yaml")


def _write(tmp_path, text):
    path = tmp_path / "s.yaml"
    path.write_text(textwrap.dedent(text))
    return path


def test_user_parts_dir_relative_to_the_yaml(tmp_path):
    parts = tmp_path / "my_parts"
    parts.mkdir()
    (parts / "cube.sdf").write_text(BOX_SDF.format(x=0.03))
    path = _write(tmp_path, "user_parts_dir: my_parts\nmode: unknown\ngrasp: outer\n"
                            "pile: {pile_type: mix}\n")
    s = load_scenario(path)
    assert s.user_parts_path == parts.resolve()


def test_missing_user_parts_and_bad_part_files(tmp_path):
    path = _write(tmp_path, "user_parts_dir: nowhere\n")
    with pytest.raises(ScenarioError, match=r"user_parts_dir .*nowhere: expected an existing dir"):
        load_scenario(path)
    parts = tmp_path / "p"
    parts.mkdir()
    (parts / "wedge.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\n")
    path = _write(tmp_path, "user_parts_dir: p\n")
    with pytest.raises(ScenarioError, match=r"wedge\.obj: a mesh part needs a sidecar wedge\.yaml"):
        load_scenario(path)
    (parts / "wedge.obj").unlink()
    (parts / "broken.urdf").write_text("<robot name='x'><link name='a'>")
    with pytest.raises(ScenarioError, match=r"broken\.urdf: expected a valid SDF/URDF"):
        load_scenario(path)


def test_a_user_part_that_cannot_fit_the_bin(tmp_path):
    parts = tmp_path / "p"
    parts.mkdir()
    (parts / "beam.sdf").write_text(BOX_SDF.format(x=0.40))  # 0.40 m > 0.28 m interior
    path = _write(tmp_path, "user_parts_dir: p\npile: {pile_type: mix}\n")
    with pytest.raises(ScenarioError, match=r"'beam'.*cannot fit the bin"):
        load_scenario(path)
    # A pile type that does not draw user parts is unaffected.
    path = _write(tmp_path, "user_parts_dir: p\npile: {pile_type: toys}\n")
    assert load_scenario(path).pile.pile_type == "toys"
