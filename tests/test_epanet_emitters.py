"""Emitters (flow ``q = C p^gamma`` out of a junction): the part, the importer, against EPANET.

EPANET 2.2 (run through wntr, as in ``test_epanet``) models an emitter as a
fictitious pipe to a reservoir at the junction's elevation with head loss
``C^-n q |q|^(n-1)``, ``n = 1 / gamma``; the law is odd, so a junction under
negative pressure draws water in. Tolerances are those of ``test_epanet``.
"""

import os
import re

import pytest

from benchtwin.io.epanet_parser import read_inp
from benchtwin.io.epanet_units import FT, PSI_PER_FT

wntr = pytest.importorskip("wntr")

from test_epanet import NETWORKS, assert_matches_epanet, assert_status_rules_hold, epanet_run  # noqa: E402


def emitted_by_epanet(path, workdir, result):
    """EPANET's emitter outflows (m3/s): its junction outflow less our demand there."""
    _, res = epanet_run(path, workdir)
    outflow = res.node["demand"].iloc[0]
    nodes = result.model.system.nodes
    return {j: outflow[j] - nodes[j].parameters["demand"].value for j in result.emitter_flows}


def test_net3_with_emitters_matches_epanet(tmp_path):
    # Net3 (GPM, psi) with five emitters and exponent 0.6: C in gpm / psi^0.6
    text = open(os.path.join(NETWORKS, "Net3.inp")).read()
    text = re.sub(r"\[EMITTERS\][^\[]*",
                  "[EMITTERS]\n 15 2.0\n 35 5.5\n 121 1.2\n 203 0.8\n 275 3.0\n\n", text)
    text = re.sub(r"(?im)^\s*emitter exponent.*$", "", text)
    text = text.replace("[OPTIONS]", "[OPTIONS]\n Emitter Exponent 0.6")
    path = tmp_path / "net3_emitters.inp"
    path.write_text(text)
    result, heads, _ = assert_matches_epanet(path, tmp_path)
    assert_status_rules_hold(result)
    theirs = emitted_by_epanet(path, tmp_path, result)
    inp = result.model.inp
    for j, q in result.emitter_flows.items():
        assert q == pytest.approx(theirs[j], rel=1e-3, abs=1e-5)
        # the part's law in the file's units: gpm = C psi^0.6
        p_psi = (result.heads[j] - inp.junctions[j].elevation) / FT * PSI_PER_FT
        C = {"15": 2.0, "35": 5.5, "121": 1.2, "203": 0.8, "275": 3.0}[j]
        # (to the rounding of |Q| near zero: (n - 1)/2 (1e-6 m3/s / Q)^2 relative, < 1e-6)
        assert q / inp.units.flow == pytest.approx(C * p_psi ** 0.6, rel=1e-6)


def _emitter_net(tmp_path, gamma=0.5):
    text = f"""[TITLE]
an emitter under negative pressure (J2 above the grade line) and one under positive
[JUNCTIONS]
 J1 50 1
 J2 95 0
 J3 20 2
[RESERVOIRS]
 R1 90
[PIPES]
 P1 R1 J1 500 200 110
 P2 J1 J2 300 150 110
 P3 J1 J3 400 150 110
[EMITTERS]
 J2 0.8
 J3 1.5
[OPTIONS]
 Units LPS
 Headloss H-W
 Emitter Exponent {gamma}
[END]
"""
    path = tmp_path / "emitters.inp"
    path.write_text(text)
    return path


@pytest.mark.parametrize("gamma", [0.5, 1.0, 1.5])
def test_emitter_backflow_and_exponent_match_epanet(gamma, tmp_path):
    path = _emitter_net(tmp_path, gamma)
    result, _, flows = assert_matches_epanet(path, tmp_path)
    q = result.emitter_flows
    assert q["J2"] < 0 < q["J3"]  # EPANET 2.2: water drawn in where the pressure is negative
    theirs = emitted_by_epanet(path, tmp_path, result)
    for j in q:
        assert q[j] == pytest.approx(theirs[j], rel=1e-3, abs=1e-5)
    # SI file: L/s = C m^gamma (L/s through EPANET's 28.317 per cfs), odd in the pressure
    # head; mass balance at J2 and J3
    inp = result.model.inp
    for j, C in (("J2", 0.8), ("J3", 1.5)):
        p = result.heads[j] - inp.junctions[j].elevation
        assert q[j] / inp.units.flow == pytest.approx(C * abs(p) ** gamma * (1 if p > 0 else -1),
                                              rel=1e-6)  # |Q| rounded below 1e-6 m3/s
    assert result.flows["P2"] == pytest.approx(q["J2"], abs=1e-12)
    assert result.flows["P3"] == pytest.approx(q["J3"] + 2 * inp.units.flow, abs=1e-12)


def test_emitter_coefficient_is_converted_to_si(tmp_path):
    path = _emitter_net(tmp_path, 0.5)
    inp = read_inp(path)
    # L/s per m^0.5 -> m3/s per m^0.5, through EPANET's 28.317 L/s per cfs
    assert inp.emitters["J3"][0] == pytest.approx(1.5 * FT ** 3 / 28.317, rel=1e-12)
    assert inp.emitters["J3"][1] == 15  # its line


def test_emitter_exponent_must_be_positive(tmp_path):
    from benchtwin.errors import DataFileError
    path = _emitter_net(tmp_path, 0)
    with pytest.raises(DataFileError, match="emitter exponent must be > 0"):
        read_inp(path)


def test_emitter_part_in_a_hand_built_network():
    # a reservoir, a pipe and a junction with an emitter, without any .inp file
    import benchtwin
    from benchtwin.components import Component, connect
    from benchtwin.library.hydraulic import Emitter, Junction, Pipe, Reservoir
    from benchtwin.library.hydraulic.losses import hazen_williams

    class Net(Component):
        def __init__(self):
            super().__init__("net")
            self.r = Reservoir("r", head=40.0, z=0.0)
            self.j = Junction("j", z=0.0)
            self.pipe = Pipe("pipe", length=800.0, diameter=0.15, roughness=120.0)
            self.em = Emitter("em", coefficient=2e-3, exponent=0.5)
            connect(self.r.port, self.pipe.port_a)
            connect(self.pipe.port_b, self.j.port)
            connect(self.em.port, self.j.port)

    ss = benchtwin.steady_state(Net())
    Q, H = ss["em.m_flow"] / 998.2, ss["j.H"]
    assert Q == pytest.approx(2e-3 * H ** 0.5, rel=1e-8)                      # the emitter law
    assert 40.0 - H == pytest.approx(float(hazen_williams(Q, 800.0, 0.15, 120.0)), rel=1e-6)
