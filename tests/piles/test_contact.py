"""The contact model choice, by measurement: a stack of cubes keeps its height with the
chosen hydroelastic + SAP model and sinks with point contact + the lagged approximation."""

import dataclasses

import pytest

from diagrams.plant_config import (
    BIN_CONTACT,
    PART_CONTACT,
    ContactParameterError,
    ContactParameters,
    cell_plant_config,
    measure_stack,
    sdf_proximity_xml,
)


def test_cell_plant_config():
    config = cell_plant_config()
    assert config.time_step == 0.002
    assert (config.contact_model, config.discrete_contact_approximation) == (
        "hydroelastic_with_fallback",
        "sap",
    )
    assert cell_plant_config(0.001).time_step == 0.001
    with pytest.raises(ContactParameterError, match="time_step must be > 0"):
        cell_plant_config(0.0)


def test_chosen_model_keeps_a_stack_the_lagged_point_model_sinks():
    chosen = measure_stack("hydroelastic+sap", duration=1.0)
    # Three 40 mm beech cubes (45 g each): hydroelastic strain ~ p / E is micrometres.
    assert chosen["sink_mm"] < 0.1 and chosen["max_tilt_deg"] < 0.5
    assert chosen["max_speed"] < 1e-3
    rejected = measure_stack("point+lagged", duration=1.0)
    assert rejected["sink_mm"] > 5.0  # the Hunt-Crossley stack sinks (issue 2)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"mu_static": 0.0}, "mu_static"),
        ({"point_stiffness": -1.0}, "point_stiffness"),
        ({"hunt_crossley_dissipation": -1.0}, "hunt_crossley_dissipation"),
        ({"mu_dynamic": 0.9}, "mu_dynamic"),
        ({"hydroelastic": "soft"}, "hydroelastic"),
        ({"hydroelastic_modulus": 0.0}, "hydroelastic_modulus"),
    ],
)
def test_contact_parameter_errors_name_the_field(change, field):
    with pytest.raises(ContactParameterError, match=rf"ContactParameters\.{field}"):
        dataclasses.replace(ContactParameters(), **change)


def test_sdf_properties_follow_the_parameters():
    part = sdf_proximity_xml(PART_CONTACT)
    assert "<drake:compliant_hydroelastic/>" in part
    assert f"{PART_CONTACT.hydroelastic_modulus:.6g}</drake:hydroelastic_modulus>" in part
    assert "<drake:rigid_hydroelastic/>" in sdf_proximity_xml(BIN_CONTACT)
    none = sdf_proximity_xml(dataclasses.replace(PART_CONTACT, hydroelastic="none"))
    assert "hydroelastic" not in none.replace("hunt_crossley", "")
