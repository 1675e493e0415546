"""EPANET networks that have no steady state or a wrong part: refused, naming file, line and part.

A junction with a demand that closed links cut off from every reservoir and
tank has no steady state; EPANET solves it through its closed-link
resistance (a head millions of metres below the rest) and warns that the
node is disconnected, at the statuses its status checks settled on. So the
refusal is made on those final statuses, not on the file's. Cut-off
junctions without demand keep EPANET's heads (``test_epanet``, isolated.inp).
"""

import warnings

import pytest

from benchtwin.cli import main
from benchtwin.errors import DataFileError, NegativePressureWarning
from benchtwin.io.epanet import build_network, solve_steady
from benchtwin.io.epanet_parser import read_inp

#: J2 (line 3) hangs off J1 by pipe P2 only
CUT_OFF = """[JUNCTIONS]
 J1 10 1.0
 J2 12 {demand}
[RESERVOIRS]
 R1 50
[PIPES]
 P1 R1 J1 100 200 100
 P2 {p2}
{extra}[OPTIONS]
 Units LPS
[END]
"""
CLOSED_P2 = "J1 J2 150 150 100 0 CLOSED"

#: PU1 on line 6, its curve C1 from line 8
PUMP = """[JUNCTIONS]
 J1 10 1.0
[RESERVOIRS]
 R1 5
[PUMPS]
 PU1 R1 J1 {pump}
[CURVES]
{curve}[END]
"""
RISING = " C1 0 10\n C1 5 20\n C1 10 30\n C1 20 40\n"


def write(tmp_path, text, name="net.inp"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def cut_off(tmp_path, demand="2.0", p2=CLOSED_P2, extra=""):
    return write(tmp_path, CUT_OFF.format(demand=demand, p2=p2, extra=extra))


def refusal(path):
    with pytest.raises(DataFileError) as err:
        solve_steady(path)
    assert err.value.path == path
    return err.value, str(err.value)


# -- demands cut off by closed links ----------------------------------------------------------

def test_demand_cut_off_by_a_closed_pipe_is_refused(tmp_path):
    path = cut_off(tmp_path)
    err, msg = refusal(path)
    assert err.line == 3 and msg.startswith(f"[BT401] {path}:3: ")
    assert "junction J2 (demand 2 LPS) is cut off from every reservoir and tank by closed " \
           "link P2:" in msg and "no steady state" in msg
    assert err.hint == "open P2, or remove the demand at J2"


@pytest.mark.parametrize("text, words", [
    (CUT_OFF.format(demand="2.0", p2=CLOSED_P2, extra=""), "J2"),
    (PUMP.format(pump="HEAD C1", curve=RISING), "PU1"),
], ids=["cut-off demand", "rising pump curve"])
def test_cli_exits_with_status_2_and_writes_no_output(tmp_path, capsys, text, words):
    path, out = write(tmp_path, text), tmp_path / "out.json"
    assert main(["steady", path, "--json", str(out)]) == 2
    assert not out.exists()
    err = capsys.readouterr().err
    assert f"{path}:" in err and words in err


def test_cut_off_junction_without_demand_keeps_epanets_head(tmp_path):
    # as isolated.inp in test_epanet: the head across the closed pipe, no flow
    result = solve_steady(cut_off(tmp_path, demand="0"))
    assert result.solution.isolated == ["J2"]
    assert result.heads["J2"] == pytest.approx(result.heads["J1"], abs=1e-9)
    assert result.flows["P2"] == 0.0 and result.statuses["P2"] == "closed"


def test_demand_counts_at_the_time_solved(tmp_path):
    # pattern 1 is 0 in the first hour and 1 in the second: no demand at t = 0
    path = cut_off(tmp_path, demand="2.0 1", extra="[PATTERNS]\n 1 0 1\n")
    assert solve_steady(path).solution.isolated == ["J2"]
    with pytest.raises(DataFileError, match="J2 .demand 2 LPS. is cut off"):
        solve_steady(path, t=3600.0)


def test_check_valve_the_status_checks_close_cuts_off_a_demand(tmp_path):
    # P2 is open in the file; it would carry J2's demand backwards, so it closes
    err, msg = refusal(cut_off(tmp_path, p2="J2 J1 150 150 100 0 CV"))
    assert err.line == 3
    assert "J2 (demand 2 LPS) is cut off from every reservoir and tank by closed link " \
           "P2 (closed by the status checks)" in msg
    assert err.hint == "feed J2 by another path (P2 closes in the solution), or remove the " \
                       "demand at J2"


def test_pressure_control_opening_the_closed_pipe_supplies_the_demand(tmp_path):
    # P2 is closed in the file but opens once J1's pressure is known: a check
    # on the file's statuses would refuse a network EPANET solves without warning
    result = solve_steady(cut_off(tmp_path, extra="[CONTROLS]\n LINK P2 OPEN IF NODE J1 ABOVE 20\n"))
    assert result.statuses["P2"] == "open" and result.solution.isolated == []
    assert result.flows["P2"] == pytest.approx(2e-3, rel=1e-4)
    assert 49.9 < result.heads["J2"] < result.heads["J1"]


def test_empty_tank_cuts_off_a_demand(tmp_path):
    # T1 starts at its minimum level: the pipe that would drain it closes
    text = CUT_OFF.format(demand="2.0", p2="T1 J2 150 150 100", extra="") \
        .replace("[PIPES]", "[TANKS]\n T1 10 0 0 5 10\n[PIPES]")
    err, msg = refusal(write(tmp_path, text))
    assert err.line == 3 and "closed link P2 (closed at a tank's level limit)" in msg


def test_emitter_supplies_a_cut_off_demand(tmp_path):
    # the emitter joins J2 to the atmosphere at its elevation: it draws the
    # 2 L/s in at q = 0.5 p^0.5 L/s, p = -16 m (EPANET: head -3.9992 m)
    with pytest.warns(NegativePressureWarning, match=r"J2 \(-16 m\)"):  # as EPANET warns
        result = solve_steady(cut_off(tmp_path, extra="[EMITTERS]\n J2 0.5\n"))
    assert result.heads["J2"] == pytest.approx(12.0 - 16.0, abs=2e-3)
    assert result.emitter_flows["J2"] == pytest.approx(-2e-3, rel=1e-3)


def test_every_cut_off_group_with_a_demand_is_named(tmp_path):
    # J2 behind P2; J3 (an inflow) and J4 (no demand) behind P3 and P4
    extra = "\n".join([" P3 J1 J3 100 150 100 0 CLOSED", " P4 J4 J1 100 150 100 0 CLOSED",
                       " P5 J3 J4 100 150 100", ""])
    text = CUT_OFF.format(demand="2.0", p2=CLOSED_P2, extra=extra) \
        .replace("[RESERVOIRS]", " J3 5 -1.5\n J4 5 0\n[RESERVOIRS]")
    path = write(tmp_path, text)
    err, msg = refusal(path)
    assert err.line == 3
    assert "junction J2 (demand 2 LPS) is cut off from every reservoir and tank by closed " \
           "link P2; junction J3 (demand -1.5 LPS) is cut off from every reservoir and tank " \
           "by closed links P3, P4:" in msg
    assert "J4 (demand" not in msg
    assert err.hint == "open P2, P3, P4, or remove the demand at J2, J3"


# -- pump curves ----------------------------------------------------------------------------

@pytest.mark.parametrize("pump, curve, where", [
    ("HEAD C1", RISING, "head curve C1 (line 8): a pump curve's head must fall"),
    ("HEAD C1", " C1 0 10\n C1 5 20\n C1 10 30\n",
     "head curve C1 (line 8): pump curve points must have falling head"),
    ("10 20 5 30 10", "", "its inline head curve: pump curve points must have falling head"),
], ids=["piecewise", "three points", "inline"])
def test_pump_curve_not_falling_names_file_line_pump_and_curve(tmp_path, pump, curve, where):
    path = write(tmp_path, PUMP.format(pump=pump, curve=curve))
    inp = read_inp(path)
    for call in (build_network, solve_steady):
        with pytest.raises(DataFileError) as err:
            call(inp)
        msg = str(err.value)
        assert err.value.path == path and err.value.line == 6
        assert msg.startswith(f"[BT401] {path}:6: pump PU1: {where}")
        assert "EPANET error 227" in msg and msg.count("fix:") == 1


# -- demands the supply cannot lift -------------------------------------------------------------

#: 400 L/s through 150 mm pipes: J1 and J2 end far below their elevations; J3 has no demand
OVERDRAWN = """[JUNCTIONS]
 J1 10 1.0
 J2 12 {demand}
 J3 11 0
[RESERVOIRS]
 R1 50
[PIPES]
 P1 R1 J1 100 200 100
 P2 J1 J2 150 150 100
 P3 J2 J3 150 150 100
[OPTIONS]
 Units LPS
[END]
"""


def test_junctions_with_a_demand_below_their_elevation_are_warned_of(tmp_path):
    path = write(tmp_path, OVERDRAWN.format(demand="400"))
    with pytest.warns(NegativePressureWarning) as record:
        result = solve_steady(path)
    msg = str(record[0].message)
    # EPANET's rule (head below elevation, demand above zero), lowest pressure first, in m
    p1, p2 = result.heads["J1"] - 10.0, result.heads["J2"] - 12.0
    assert p2 < p1 < 0.0
    assert f"at 2 junctions with a demand: J2 ({p2:.4g} m), J1 ({p1:.4g} m);" in msg
    assert result.heads["J3"] < 11.0 and "J3" not in msg  # no demand: EPANET does not warn
    assert msg.startswith(path)


def test_a_network_that_supplies_its_demands_is_not_warned_of(tmp_path):
    path = write(tmp_path, OVERDRAWN.format(demand="4"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = solve_steady(path)
    assert min(result.heads[j] - z for j, z in (("J1", 10), ("J2", 12), ("J3", 11))) > 0.0


def test_the_command_line_prints_the_warning_on_one_line_and_succeeds(tmp_path, capsys):
    path, out = write(tmp_path, OVERDRAWN.format(demand="400")), tmp_path / "out.json"
    assert main(["steady", path, "--json", str(out)]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("benchtwin steady: warning: " + path)
    assert out.exists()
