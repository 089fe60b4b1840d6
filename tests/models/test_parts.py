"""Part library: mass properties against closed forms, Drake and the loaded plant."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.geometry import Box, Cylinder, Mesh, QueryObject
from pydrake.math import RollPitchYaw, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.multibody.tree import CalcSpatialInertia, SpatialInertia
from pydrake.systems.framework import DiagramBuilder

from models.parts import PART_LIBRARY, PartFileError, load_user_parts
from models.parts.generate import obj_path, part_obj, part_sdf, visual_mesh
from models.parts.inertia import GeometryError, Solid, composite_mass_properties
from models.parts.library import all_designs
from models.parts.mesh import signed_volume
from models.specs import DENSITY, GRIPPER, PISTON_ROD

ROD = PART_LIBRARY["piston_rod"]


def test_piston_rod_mass_and_com_closed_form():
    s = PISTON_ROD
    t, rho = s.ring_thickness, s.density
    R, r = s.big_end_od / 2, s.small_end_od / 2
    m_big = rho * t * math.pi * (R**2 - (s.big_end_bore / 2) ** 2)
    m_small = rho * t * math.pi * (r**2 - (s.small_end_bore / 2) ** 2)
    L = s.center_distance - R - r
    m_shank = rho * L * s.shank_width * s.shank_thickness
    m = m_big + m_small + m_shank
    assert ROD.mass == pytest.approx(m, rel=1e-12)
    assert ROD.mass == pytest.approx(0.39, abs=0.01)  # SPEC: "about 0.39 kg"
    x_cm = (m_small * s.center_distance + m_shank * (R + L / 2)) / m
    np.testing.assert_allclose(ROD.p_OBcm, [x_cm, 0, 0], atol=1e-12)
    # I_zz about the COM by the parallel-axis theorem from the components' closed forms.
    rb, rs = s.big_end_bore / 2, s.small_end_bore / 2
    izz = (
        m_big * (R**2 + rb**2) / 2 + m_big * x_cm**2
        + m_small * (r**2 + rs**2) / 2 + m_small * (s.center_distance - x_cm) ** 2
        + m_shank * (L**2 + s.shank_width**2) / 12 + m_shank * (R + L / 2 - x_cm) ** 2
    )
    assert ROD.I_BBcm_O[2, 2] == pytest.approx(izz, rel=1e-12)
    # Symmetric about the x-z and x-y planes: no products of inertia.
    assert np.all(np.abs(ROD.I_BBcm_O - np.diag(np.diag(ROD.I_BBcm_O))) < 1e-15)
    np.testing.assert_allclose(ROD.f_Q, [m, *np.sort(np.diag(ROD.I_BBcm_O))], rtol=1e-12)


def test_annulus_and_box_closed_forms():
    nut = PART_LIBRARY["nut_steel"]
    r_in, r_out, h = 0.008, 0.015, 0.012
    m = DENSITY["steel"] * math.pi * (r_out**2 - r_in**2) * h
    assert nut.mass == pytest.approx(m, rel=1e-12)
    ixx = m * (3 * (r_out**2 + r_in**2) + h**2) / 12
    np.testing.assert_allclose(np.diag(nut.I_BBcm_O), [ixx, ixx, m * (r_out**2 + r_in**2) / 2])
    block = PART_LIBRARY["block_abs"]
    a = 0.03
    m = DENSITY["abs"] * a**3
    np.testing.assert_allclose(block.I_BBcm_O, np.eye(3) * m * a * a / 6, rtol=1e-12)


def _drake_composite(design, density) -> SpatialInertia:
    M = SpatialInertia.Zero()
    for s in design.mass_solids:
        shape = Box(*s.dims) if s.kind == "box" else Cylinder(*s.dims)
        M_S = CalcSpatialInertia(shape, density)
        R = RotationMatrix(RollPitchYaw(s.rpy))
        M_O = M_S.ReExpress(R).Shift(-np.array(s.xyz))
        if s.sign < 0:
            M_O = SpatialInertia(
                -M_O.get_mass(), M_O.get_com(), M_O.get_unit_inertia(), skip_validity_check=True
            )
        M += M_O
    return M


@pytest.mark.parametrize("design", all_designs(), ids=lambda d: d.name)
def test_mass_properties_match_drake_and_loaded_plant(design, same_text):
    spec = PART_LIBRARY[design.name]
    M = _drake_composite(design, spec.density)
    assert M.get_mass() == pytest.approx(spec.mass, rel=1e-9)
    np.testing.assert_allclose(M.get_com(), spec.p_OBcm, atol=1e-12)
    I_cm = M.Shift(M.get_com()).CalcRotationalInertia().CopyToFullMatrix3()
    np.testing.assert_allclose(I_cm, spec.I_BBcm_O, rtol=1e-7, atol=1e-13)
    # The committed SDF is the generator's output and loads with the same inertia.
    assert same_text(spec.sdf.read_text(), part_sdf(design))
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, 0.0)
    (instance,) = Parser(plant).AddModels(str(spec.sdf))
    body = plant.GetBodyByName(design.name, instance)
    M_file = body.default_spatial_inertia()
    assert M_file.get_mass() == pytest.approx(spec.mass, rel=1e-9)
    np.testing.assert_allclose(M_file.get_com(), spec.p_OBcm, atol=1e-9)
    I_file = M_file.Shift(M_file.get_com()).CalcRotationalInertia().CopyToFullMatrix3()
    np.testing.assert_allclose(I_file, spec.I_BBcm_O, rtol=1e-7, atol=1e-12)


def _signed_distances(spec, p_WQ):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    (instance,) = Parser(plant).AddModels(str(spec.sdf))
    plant.WeldFrames(plant.world_frame(), plant.GetBodyByName(spec.name, instance).body_frame())
    plant.Finalize()
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    sg_context = scene_graph.GetMyContextFromRoot(context)
    query: QueryObject = scene_graph.get_query_output_port().Eval(sg_context)
    return [d.distance for d in query.ComputeSignedDistanceToPoint(p_WQ)]


def test_piston_rod_bores_are_open():
    # The bore centre lies outside every collision solid, at the bore radius.
    d_big = _signed_distances(ROD, np.zeros(3))
    assert min(d_big) == pytest.approx(PISTON_ROD.big_end_bore / 2, abs=1e-9)
    d_small = _signed_distances(ROD, np.array([PISTON_ROD.center_distance, 0, 0]))
    assert min(d_small) == pytest.approx(PISTON_ROD.small_end_bore / 2, abs=1e-9)
    # Closed gripper jaws (2 x 12 mm + 5 mm) fit into the big-end bore for inner grasps.
    assert 2 * GRIPPER.jaw_size[0] + GRIPPER.opening_min < PISTON_ROD.big_end_bore


def test_unknown_parts_cover_materials_and_fit_the_gripper():
    unknown = [s for s in PART_LIBRARY.values() if s.category != "piston_rod"]
    assert len(unknown) >= 8
    assert {s.material for s in unknown} == {"steel", "aluminium", "abs", "beech"}
    for s in unknown:
        lo, hi = s.aabb_O
        widths = hi - lo
        ok = (widths >= GRIPPER.opening_min) & (widths <= GRIPPER.opening_max)
        assert ok.any(), f"{s.name}: no graspable width in {widths}"
        assert s.f_Q[1] <= s.f_Q[2] <= s.f_Q[3]


def test_solid_errors_name_the_field():
    with pytest.raises(GeometryError, match="kind"):
        Solid("sphere", (0.01,))
    with pytest.raises(GeometryError, match="dims"):
        Solid("box", (0.01, -0.02, 0.03))
    with pytest.raises(GeometryError, match="density"):
        composite_mass_properties([Solid("box", (1, 1, 1))], 0.0)


CUBE_OBJ = """v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1
f 1 4 3\nf 1 3 2\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7
f 4 1 5\nf 4 5 8
"""

BOX_SDF = """<?xml version="1.0"?><sdf version="1.7"><model name="m"><link name="l">
{inertial}<collision name="c"><pose>0.01 0 0 0 0 0</pose><geometry><box>
<size>0.04 0.02 0.01</size></box></geometry></collision></link></model></sdf>"""
INERTIAL = """<inertial><pose>0.01 0 0 0 0 0</pose><mass>0.5</mass><inertia><ixx>2e-5</ixx>
<iyy>7e-5</iyy><izz>8e-5</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia></inertial>"""


def test_user_mesh_part_inertia_from_closed_mesh(tmp_path):
    a = 0.03
    # A unit cube scaled to a: only vertex coordinates change.
    lines = [
        ln if not ln.startswith("v ") else "v " + " ".join(
            str(float(x) and a) for x in ln.split()[1:]
        )
        for ln in CUBE_OBJ.splitlines()
    ]
    (tmp_path / "cube.obj").write_text("\n".join(lines) + "\n")
    (tmp_path / "cube.yaml").write_text("density: 700  # kg/m^3\n")
    (spec,) = load_user_parts(tmp_path)
    m = 700 * a**3
    assert spec.category == "user"
    assert spec.mass == pytest.approx(m, rel=1e-9)
    np.testing.assert_allclose(spec.p_OBcm, [a / 2] * 3, atol=1e-12)
    np.testing.assert_allclose(spec.f_Q, [m] + [m * a * a / 6] * 3, rtol=1e-9)
    np.testing.assert_allclose(spec.aabb_O[1] - spec.aabb_O[0], [a] * 3, atol=1e-12)


def test_user_sdf_parts_inertia_from_file_or_geometry(tmp_path):
    (tmp_path / "given.sdf").write_text(BOX_SDF.format(inertial=INERTIAL))
    (tmp_path / "computed.sdf").write_text(BOX_SDF.format(inertial=""))
    (tmp_path / "computed.yaml").write_text("density: 1000\nmaterial: pom\n")
    computed, given = load_user_parts(tmp_path)
    np.testing.assert_allclose(given.f_Q, [0.5, 2e-5, 7e-5, 8e-5])
    m = 1000 * 0.04 * 0.02 * 0.01
    assert computed.mass == pytest.approx(m)
    np.testing.assert_allclose(computed.p_OBcm, [0.01, 0, 0], atol=1e-12)
    expected = m * np.array([0.02**2 + 0.01**2, 0.04**2 + 0.01**2, 0.04**2 + 0.02**2]) / 12
    np.testing.assert_allclose(computed.f_Q[1:], np.sort(expected), rtol=1e-9)
    assert computed.material == "pom"


def test_user_part_errors_name_the_file(tmp_path):
    with pytest.raises(PartFileError, match="expected an existing directory"):
        load_user_parts(tmp_path / "nope")
    with pytest.raises(PartFileError, match="at least one"):
        load_user_parts(tmp_path)
    (tmp_path / "lonely.obj").write_text(CUBE_OBJ)
    with pytest.raises(PartFileError, match=r"lonely\.obj.*lonely\.yaml.*density"):
        load_user_parts(tmp_path)
    (tmp_path / "lonely.yaml").write_text("density: -3\n")
    with pytest.raises(PartFileError, match=r"lonely\.yaml.*density must be > 0"):
        load_user_parts(tmp_path)
    (tmp_path / "lonely.yaml").write_text("densty: 700\n")
    with pytest.raises(PartFileError, match=r"lonely\.yaml"):
        load_user_parts(tmp_path)
    (tmp_path / "lonely.yaml").unlink()
    (tmp_path / "lonely.obj").unlink()
    (tmp_path / "broken.sdf").write_text("<sdf version='1.7'><model name='x'><link")
    with pytest.raises(PartFileError, match=r"broken\.sdf.*valid SDF/URDF"):
        load_user_parts(tmp_path)
    (tmp_path / "broken.sdf").write_text(BOX_SDF.format(inertial="").replace("collision", "visual"))
    with pytest.raises(PartFileError, match=r"broken\.sdf.*collision geometry"):
        load_user_parts(tmp_path)


@pytest.mark.parametrize("design", [d for d in all_designs() if d.visual_obj], ids=lambda d: d.name)
def test_round_parts_have_round_closed_visual_meshes(design, same_text):
    spec = PART_LIBRARY[design.name]
    obj = obj_path(design.name)
    assert same_text(obj.read_text(), part_obj(design))
    V, F = visual_mesh(design)
    # 48-gon rings: the inscribed polygon loses at most 1 - sin(2 pi/48)/(2 pi/48) = 0.29 %.
    assert signed_volume(V, F) * spec.density == pytest.approx(spec.mass, rel=3e-3)
    M = CalcSpatialInertia(Mesh(str(obj)), spec.density)
    assert M.get_mass() == pytest.approx(spec.mass, rel=3e-3)
    np.testing.assert_allclose(M.get_com(), spec.p_OBcm, atol=2e-4)


def test_open_or_inside_out_meshes_are_rejected(tmp_path):
    (tmp_path / "sheet.obj").write_text("v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n")
    (tmp_path / "sheet.yaml").write_text("density: 700\n")
    with pytest.raises(PartFileError, match=r"sheet\.obj: expected a closed"):
        load_user_parts(tmp_path)
    (tmp_path / "sheet.obj").unlink()
    (tmp_path / "sheet.yaml").unlink()
    flipped = "\n".join(
        " ".join([ln.split()[0], ln.split()[1], ln.split()[3], ln.split()[2]])
        if ln.startswith("f ") else ln
        for ln in CUBE_OBJ.splitlines()
    )
    (tmp_path / "inside_out.obj").write_text(flipped + "\n")
    (tmp_path / "inside_out.yaml").write_text("density: 700\n")
    with pytest.raises(PartFileError, match=r"inside_out\.obj: expected a closed.*volume"):
        load_user_parts(tmp_path)
