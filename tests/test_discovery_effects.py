"""The catalogue: which effects attach to the reference systems, and where."""

from benchtwin.discovery.catalogue import all_effects, catalogue
from benchtwin.discovery.subject import make_subject
from benchtwin.discovery.systems import profile_for
from benchtwin.examples import cooling_loop, engine_coastdown

REQUIRED = {"thermostat", "radiator_fouling", "pump_wear", "pipe_heat_loss",
            "stribeck_friction", "coulomb_friction"}


def subject(module, name):
    cols = cooling_loop.COLUMNS if module is cooling_loop else engine_coastdown.COLUMNS
    return make_subject(module, name, cols, profile=profile_for(name, module))


def test_catalogue_holds_the_required_effects():
    assert REQUIRED <= {e.id for e in all_effects()}


def test_cooling_effects_attach_to_the_right_parts():
    found = {e.id: a for e, a in catalogue(subject(cooling_loop, "cooling_loop"))}
    assert {"thermostat", "radiator_fouling", "pump_wear", "pipe_heat_loss"} <= set(found)
    assert "jacket.port_b" in found["thermostat"].where
    assert found["radiator_fouling"].components == ["radiator"]
    assert found["pump_wear"].components == ["pump"]
    assert set(found["pipe_heat_loss"].components) == {"hot_hose", "return_hose"}
    assert "coulomb_friction" not in found  # no crankshaft in a cooling loop


def test_engine_effects_attach_at_the_crankshaft():
    found = {e.id: a for e, a in catalogue(subject(engine_coastdown, "engine_coastdown"))}
    assert {"coulomb_friction", "stribeck_friction", "windage"} <= set(found)
    assert "crankshaft" in found["stribeck_friction"].where
    assert "thermostat" not in found


def test_columns_map_onto_model_variables():
    s = subject(cooling_loop, "cooling_loop")
    assert {c.column: c.path for c in s.outputs} == {
        "T_engine_out_K": "jacket.T", "T_radiator_out_K": "radiator.T",
        "T_pump_in_K": "return_hose.T", "flow_m3_s": "pump.V_flow"}
    assert {c.column for c in s.inputs} == {"heat_W", "pump_speed_rpm", "air_mass_flow_kg_s"}
