"""EPANET import: reading .inp files, and steady heads and flows against EPANET itself.

The reference is EPANET 2.2 run through wntr (a test-only dependency) with
``duration = 0``, ``accuracy = 1e-8`` and ``trials = 1000``. EPANET clamps
the accuracy to 1e-5 (relative flow change), after which its Newton
iterates move heads by far less than 1e-4 m; its binary results are
single precision (about 1e-5 m on 100 m heads). So heads must agree within
0.01 m and flows within 0.1 % (or 1e-5 m3/s for flows near zero).
"""

import json
import math
import os
import random
import re

import numpy as np
import pytest

from benchtwin.errors import DataFileError
from benchtwin.io.epanet import build_network, solve_steady, steady_json
from benchtwin.io.epanet_parser import read_inp
from benchtwin.io.epanet_units import CFS, FT, PER_CFS

wntr = pytest.importorskip("wntr")
#: the generated grids' FCVs often cannot reach their settings: EPANET warns, and so do we
#: (compared in assert_matches_epanet); not repeated in the summary
pytestmark = pytest.mark.filterwarnings("ignore::benchtwin.errors.HydraulicWarning")

DATA = os.path.join(os.path.dirname(__file__), "data")
NETWORKS = os.path.join(os.path.dirname(wntr.__file__), "library", "networks")
HEAD_TOL = 0.01      # m
FLOW_REL, FLOW_ABS = 1e-3, 1e-5  # -, m3/s


def epanet_run(path, workdir):
    """EPANET's results at t = 0, through wntr (with the network model wntr read)."""
    wn = wntr.network.WaterNetworkModel(str(path))
    wn.options.time.duration = 0
    wn.options.hydraulic.accuracy = 1e-8
    wn.options.hydraulic.trials = 1000
    res = wntr.sim.EpanetSimulator(wn).run_sim(file_prefix=os.path.join(str(workdir), "ref"))
    return wn, res


def epanet_reference(path, workdir):
    """Heads (m) and flows (m3/s) at t = 0 from EPANET, through wntr."""
    _, res = epanet_run(path, workdir)
    return res.node["head"].iloc[0].to_dict(), res.link["flowrate"].iloc[0].to_dict()


#: our status names as EPANET's results give them (wntr: 0 closed, 1 open, 2 active)
EPANET_STATUS = {"closed": 0, "closed (no head)": 0, "closed (tank limit)": 0, "open": 1,
                 "active": 2, "open (below setting)": 1}


def assert_matches_epanet(path, workdir, cut_off_tol=None):
    """Our steady state against EPANET's: heads, flows, the status of every link, and the
    pumps, valves and negative pressures EPANET's report warns of.

    ``cut_off_tol`` (m), if given, is the head tolerance at nodes no flow
    reaches (``solution.isolated``), where EPANET's head is not converged.
    """
    import warnings

    from benchtwin.errors import HydraulicWarning, NegativePressureWarning
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always", HydraulicWarning)
        result = solve_steady(path)
    _, res = epanet_run(path, workdir)
    # what EPANET warns of (its report), we warn of: the same pumps and valves by ID, and
    # negative pressures or not
    said = [ln for ln in (workdir / "ref.rpt").read_text().splitlines() if "WARNING" in ln]
    theirs = {m.group(1) for ln in said
              if (m := re.search(r"WARNING: (?:Pump|FCV|PRV|PSV) (\S+)", ln))}
    ours = {lid for w in record for lid in getattr(w.message, "links", [])}
    assert ours == theirs, (said, [str(w.message) for w in record])
    assert any("Negative pressures" in ln for ln in said) == \
        any(w.category is NegativePressureWarning for w in record), said
    for w in record:  # what the caller would have seen
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    heads = res.node["head"].iloc[0].to_dict()
    flows = res.link["flowrate"].iloc[0].to_dict()
    status = res.link["status"].iloc[0].to_dict()
    assert set(result.heads) == set(heads) and set(result.flows) == set(flows)
    cut = set(result.solution.isolated) if cut_off_tol is not None else set()
    dh = {n: abs(result.heads[n] - h) for n, h in heads.items() if n not in cut}
    worst = max(dh, key=dh.get)
    assert dh[worst] < HEAD_TOL, f"head at {worst}: {result.heads[worst]} vs EPANET {heads[worst]}"
    for n in cut:
        assert abs(result.heads[n] - heads[n]) < cut_off_tol, n
    bad = {k: (result.flows[k], q) for k, q in flows.items()
           if abs(result.flows[k] - q) > max(FLOW_REL * abs(q), FLOW_ABS)}
    assert not bad, f"{len(bad)} flows differ from EPANET's, e.g. {list(bad.items())[:3]}"
    other = {k: (s, status[k]) for k, s in result.statuses.items()
             if EPANET_STATUS[s] != status[k]}
    assert not other, f"statuses differ from EPANET's (ours, EPANET's): {other}"
    return result, heads, flows


def assert_status_rules_hold(result):
    """Every link's EPANET rule, applied to the solution we report, keeps its status."""
    solver, sol = result.solver, result.solution
    H = np.array([sol.heads[n] for n in solver.node_ids])
    Q = np.array([sol.flows[ln.id] for ln in solver.links])
    p = sol.p.copy()
    assert not solver.update_statuses(H, Q, p, valves=True, final=True)
    assert not solver.update_statuses(H, Q, p, valves=False)
    # a valve reported active holds its setting exactly
    for k, ln in enumerate(solver.links):
        comp = ln.component
        if result.statuses[ln.id] == "active" and hasattr(comp, "active_law"):
            setting = p[solver.setting_p[k]]
            a, b = solver.node_pos[ln.node_a], solver.node_pos[ln.node_b]
            kind = type(comp).__name__
            if kind == "PRV":
                assert H[b] - solver.z_node[b] == pytest.approx(setting, abs=1e-8)
            elif kind == "PSV":
                assert H[a] - solver.z_node[a] == pytest.approx(setting, abs=1e-8)
            elif kind == "FCV":
                assert Q[k] == pytest.approx(setting, rel=1e-9)


# -- what EPANET warns of ----------------------------------------------------------------

#: networks whose steady state EPANET warns of, and the link or node it names
WARNED = {
    # lifting 40 m with a pump of 26.7 m shutoff head
    "xhead": ("[JUNCTIONS]\n J1 0 1.0\n[RESERVOIRS]\n R1 10\n R2 50\n[PIPES]\n"
              " P1 J1 R2 500 200 100\n[PUMPS]\n PU1 R1 J1 HEAD C1\n[CURVES]\n C1 10 20\n",
              "Pump PU1 closed because cannot deliver head", "pump PU1 is closed"),
    # a 100 m drop drives 58 L/s through a pump whose curve ends at 20 L/s
    "xflow": ("[JUNCTIONS]\n J1 0 0\n[RESERVOIRS]\n R1 100\n R2 0\n[PIPES]\n"
              " P1 J1 R2 100 300 130\n[PUMPS]\n PU1 R1 J1 HEAD C1\n[CURVES]\n C1 10 10\n",
              "Pump PU1 open but exceeds maximum flow", "pump PU1 exceeds its maximum flow"),
    # 1 m of head cannot push the FCV's 100 L/s through two 100 mm pipes
    "xfcv": ("[JUNCTIONS]\n J1 0 0\n J2 0 0\n[RESERVOIRS]\n R1 20\n R2 19\n[PIPES]\n"
             " P1 R1 J1 100 100 130\n P2 J2 R2 100 100 130\n[VALVES]\n V1 J1 J2 100 FCV 100 0\n",
             "FCV V1 open but cannot deliver flow", "FCV V1 is open but cannot deliver"),
    # 400 L/s through 150 mm pipes: J1 and J2 end below their elevations
    "negative": ("[JUNCTIONS]\n J1 10 1.0\n J2 12 400\n[RESERVOIRS]\n R1 50\n[PIPES]\n"
                 " P1 R1 J1 100 200 100\n P2 J1 J2 150 150 100\n",
                 "Negative pressures", "negative pressure at 2 junctions"),
}


@pytest.mark.parametrize("name", sorted(WARNED))
def test_what_epanet_warns_of_is_warned_of(name, tmp_path):
    from benchtwin.errors import HydraulicWarning
    text, epanet_says, we_say = WARNED[name]
    path = tmp_path / f"{name}.inp"
    path.write_text(text + "[OPTIONS]\n Units LPS\n[END]\n")
    with pytest.warns(HydraulicWarning) as record:
        assert_matches_epanet(path, tmp_path)  # the same heads, flows and statuses
    ours = [str(w.message) for w in record if issubclass(w.category, HydraulicWarning)]
    report = (tmp_path / "ref.rpt").read_text()
    assert f"WARNING: {epanet_says}" in report
    assert len(ours) == 1 and we_say in ours[0], ours


# -- EPANET's example networks ----------------------------------------------------------

@pytest.mark.parametrize("name", ["Net1", "Net2", "Net3", "ky4",
                                  pytest.param("Net6", marks=pytest.mark.slow)])
def test_example_networks_match_epanet(name, tmp_path):
    import warnings

    from benchtwin.errors import HydraulicWarning
    with warnings.catch_warnings():
        warnings.simplefilter("error", HydraulicWarning)  # EPANET warns of none of them
        result, heads, _ = assert_matches_epanet(os.path.join(NETWORKS, name + ".inp"),
                                                 tmp_path)
    assert "WARNING" not in (tmp_path / "ref.rpt").read_text()
    assert result.solution.residual < 1e-8
    assert_status_rules_hold(result)


def test_ky10_follows_epanet_through_its_prvs(tmp_path):
    # constant-power pumps feed PRVs: after EPANET's first trial RV-4 carries the
    # flow its lower node lacked at the first flows (hydcoeffs.c:prvcoeff), which
    # runs back, so it closes and stays closed; Pump-11 then pumps into a dead end
    # and sits on its blocked branch. Newton in the compiled unknowns keeps RV-4
    # active (116 m off at O-Pump-11): only EPANET's trial steps reach its statuses.
    # Behind closed RV-4 and blocked Pump-11 no flow reaches I-RV-4 and O-Pump-11:
    # their head is the mean of the heads across those links (EPANET's 1e8 ft/cfs
    # on both), which EPANET solves in a matrix with a condition number near 1e15
    # (1e7 cfs/ft inside the dead end, 1e-8 to it) and reports with a head error of
    # 25 ft on Pump-11; stopping after 8 rather than 10 trials moves it by 0.1 m.
    path = os.path.join(NETWORKS, "ky10.inp")
    result, heads, _ = assert_matches_epanet(path, tmp_path, cut_off_tol=0.1)
    st = result.statuses
    assert st["~@RV-4"] == "closed" and st["~@RV-1"] == "closed" and st["~@RV-5"] == "active"
    assert result.solution.isolated == ["I-RV-4", "O-Pump-11"]
    mean = 0.5 * (result.heads["I-Pump-11"] + result.heads["O-RV-4"])
    assert result.heads["O-Pump-11"] == pytest.approx(mean, abs=1e-6)
    assert abs(result.flows["~@Pump-11"]) < 1e-12 and abs(result.flows["~@RV-4"]) < 1e-12
    assert result.solution.residual < 1e-8
    assert_status_rules_hold(result)


def test_net3_closed_pump_carries_no_flow(tmp_path):
    # Net3 closes pump 10 in [STATUS]: a status decision, so exactly zero flow
    result = solve_steady(os.path.join(NETWORKS, "Net3.inp"))
    # (zero up to Newton's last step: the closed law Q = 0 is linear)
    assert result.statuses["10"] == "closed" and abs(result.flows["10"]) < 1e-14
    assert result.statuses["335"] == "open" and result.flows["335"] > 0.1


def test_mass_is_conserved_at_every_junction():
    inp = read_inp(os.path.join(NETWORKS, "Net3.inp"))
    result = solve_steady(inp)
    model = result.model
    net_in = {n: 0.0 for n in inp.junctions}
    for lid, (a, b) in model.system.link_ends.items():
        q = result.flows[lid]
        if a in net_in:
            net_in[a] -= q
        if b in net_in:
            net_in[b] += q
    for nid in inp.junctions:
        demand = model.system.nodes[nid].parameters["demand"].value
        assert net_in[nid] == pytest.approx(demand, abs=1e-10)


# -- generated networks ---------------------------------------------------------------------

def write_grid_inp(path, nx, ny, units="LPS", headloss="H-W", seed=1, valves=True):
    """A looped grid of ``nx * ny`` junctions with two reservoirs, a pump, a tank and valves.

    Values are drawn (seeded) in SI and written in the file's ``units``.
    """
    rng = random.Random(seed)
    si = units in ("LPS", "LPM", "MLD", "CMH", "CMD")
    L = 1.0 if si else 1.0 / FT                      # file length per m
    D = 1000.0 if si else 1000.0 / 25.4              # file diameter per m
    Qf = PER_CFS[units] / CFS                        # file flow per m3/s
    P = 1.0 if si else 0.4333 / FT                   # file pressure per m of head
    rough = {"H-W": lambda: rng.uniform(90, 140),
             "D-W": lambda: rng.uniform(0.05, 1.5) * (1.0 if si else 1 / FT),  # mm or millifeet
             "C-M": lambda: rng.uniform(0.010, 0.015)}[headloss]
    J = [f"J{i}_{j}" for i in range(nx) for j in range(ny)]
    lines = ["[TITLE]", f"generated grid {nx}x{ny} ({units}, {headloss})", "", "[JUNCTIONS]"]
    for name in J:
        lines.append(f" {name} {rng.uniform(0, 30) * L:.10g} {rng.uniform(0, 0.6e-3) * Qf:.10g} "
                     f"{rng.choice(['1', '2'])}")
    zone = [f"Z{k}" for k in range(4)] if valves else []
    for name in zone:
        lines.append(f" {name} {rng.uniform(0, 10) * L:.10g} {0.5e-3 * Qf:.10g}")
    if valves:
        lines += [f" PS_in {5 * L:.10g} 0", f" PS_out {5 * L:.10g} 0", f" FC_in {5 * L:.10g} 0",
                  f" FC_out {5 * L:.10g} {1e-3 * Qf:.10g}", f" G_in {5 * L:.10g} 0",
                  f" G_out {5 * L:.10g} {0.5e-3 * Qf:.10g}"]
    lines += [f" PU_in {38 * L:.10g} 0", f" PU_out {38 * L:.10g} 0"]
    lines += ["", "[RESERVOIRS]", f" R1 {110 * L:.10g}", f" R2 {40 * L:.10g}", "",
              "[TANKS]", f" T1 {60 * L:.10g} {12 * L:.10g} {1 * L:.10g} {25 * L:.10g} {15 * L:.10g} 0",
              "", "[PIPES]"]
    pid = 0

    def pipe(a, b, d=None, status=""):
        nonlocal pid
        pid += 1
        d = d or rng.choice([0.1, 0.15, 0.2, 0.25, 0.3])
        lines.append(f" P{pid} {a} {b} {rng.uniform(50, 300) * L:.10g} {d * D:.10g} "
                     f"{rough():.10g} {rng.choice([0, 0, 0.5, 2.0])} {status}")
        return f"P{pid}"

    for i in range(nx):
        for j in range(ny):
            if i + 1 < nx and (j == 0 or rng.random() < 0.85):
                pipe(f"J{i}_{j}", f"J{i + 1}_{j}")
            if j + 1 < ny:
                pipe(f"J{i}_{j}", f"J{i}_{j + 1}")
    pipe("R1", "J0_0", d=0.6)
    pipe("R1", f"J{nx // 2}_0", d=0.5)
    pipe("T1", f"J{nx // 2}_{ny // 2}", d=0.3)
    pipe("J0_1", "J1_2", d=0.1, status="CV")
    pipe("J1_1", "J2_2", d=0.1, status="CLOSED")
    pipe("PU_out", f"J{nx - 1}_{ny - 1}", d=0.4)
    if valves:
        prev = "Z0"
        for name in zone[1:]:
            pipe(prev, name, d=0.15)
            prev = name
        pipe(f"J{nx - 1}_0", "PS_in", d=0.2)
        pipe("PS_out", "R2", d=0.2)  # drains to the low reservoir: the PSV holds PS_in
        pipe(f"J0_{ny - 1}", "FC_in", d=0.2)
        pipe("G_in", f"J1_{ny - 1}", d=0.2)
    pipe("R2", f"J{nx - 1}_0", d=0.15, status="CV")  # would run backwards: stays closed
    lines.append(f" P_in R2 PU_in {10 * L:.10g} {0.4 * D:.10g} {rough():.10g}")
    power = 15.0 if si else 15.0 / 0.7457  # kW or hp
    lines += ["", "[PUMPS]", " PU1 PU_in PU_out HEAD C1", " PU2 PU_in PU_out HEAD C3 SPEED 0.9",
              f" PU3 PU_in PU_out POWER {power:.10g}", " PU4 PU_in PU_out HEAD C4", "",
              "[VALVES]"]
    if valves:
        lines += [f" V_PRV J{nx // 3}_{ny // 3} Z0 {0.15 * D:.10g} PRV {30 * P:.10g} 0",
                  f" V_PSV PS_in PS_out {0.2 * D:.10g} PSV {88 * P:.10g} 0",
                  f" V_FCV FC_in FC_out {0.2 * D:.10g} FCV {2e-3 * Qf:.10g} 0",
                  f" V_TCV FC_out G_in {0.2 * D:.10g} TCV 8 0",
                  f" V_GPV G_in G_out {0.2 * D:.10g} GPV C2 0"]
    lines += ["", "[CURVES]", f" C1 {0.06 * Qf:.10g} {70 * L:.10g}",
              *[f" C3 {q * Qf:.10g} {h * L:.10g}" for q, h in
                ((0.0, 85.0), (0.02, 80.0), (0.05, 66.0), (0.08, 40.0))],
              *[f" C4 {q * Qf:.10g} {h * L:.10g}" for q, h in
                ((0.0, 75.0), (0.03, 65.0), (0.06, 30.0))],
              " C2 0 0", f" C2 {2e-3 * Qf:.10g} {1.5 * L:.10g}", f" C2 {10e-3 * Qf:.10g} {9 * L:.10g}",
              "", "[PATTERNS]", " 1 0.8 1.2 1.0", " 2 1.4 0.6", "",
              "[OPTIONS]", f" Units {units}", f" Headloss {headloss}", "", "[TIMES]",
              " Duration 0", " Pattern Timestep 1:00", " Pattern Start 1:00", "", "[END]"]
    text = "\n".join(lines)
    with open(path, "w") as fh:
        fh.write(text)
    return path


@pytest.mark.parametrize("units, headloss", [
    ("LPS", "H-W"), ("CMH", "D-W"), ("MGD", "C-M"), ("GPM", "D-W"), ("CFS", "H-W"),
    ("AFD", "H-W"), ("IMGD", "C-M"), ("LPM", "D-W"), ("MLD", "H-W"), ("CMD", "C-M")])
def test_generated_network_matches_epanet_in_every_unit_system(units, headloss, tmp_path):
    path = write_grid_inp(tmp_path / f"grid_{units}.inp", 7, 6, units, headloss, seed=3)
    result, _, _ = assert_matches_epanet(path, tmp_path)
    assert_status_rules_hold(result)
    st = result.statuses
    assert st["V_PRV"] == "active"
    # an active PRV holds its downstream pressure head, an active FCV its flow
    z0 = result.model.inp.junctions["Z0"].elevation
    assert result.heads["Z0"] - z0 == pytest.approx(result.model.inp.valves["V_PRV"].setting,
                                                    abs=1e-9)
    ps = result.model.inp.junctions["PS_in"].elevation
    assert st["V_PSV"] == "active" and result.heads["PS_in"] - ps == pytest.approx(
        result.model.inp.valves["V_PSV"].setting, abs=1e-9)
    if st["V_FCV"] == "active":
        assert result.flows["V_FCV"] == pytest.approx(result.model.inp.valves["V_FCV"].setting,
                                                      rel=1e-9)


def test_tank_limit_timer_and_pressure_controls_match_epanet(tmp_path):
    # T1 starts full: the pipe that would fill it closes; P3 closes by a timer at
    # t = 0, P6 by a pressure control on J2 once the network is solved
    result, _, _ = assert_matches_epanet(os.path.join(DATA, "controls.inp"), tmp_path)
    assert result.statuses["P2"] == "closed (tank limit)"
    assert result.statuses["P3"] == "closed" and result.statuses["P6"] == "closed"
    # a PRV fixed open by [STATUS] reduces nothing, although J7 is above its setting
    assert result.statuses["V2"] == "open"
    assert result.heads["J7"] - 5.0 > 50.0
    # the pressure breaker valve takes its setting, 3 m, as head loss
    assert result.heads["J5"] - result.heads["J6"] == pytest.approx(3.0, abs=1e-9)


def test_nodes_cut_off_by_closed_pipes(tmp_path):
    # no open path joins J3-J4 or J5 to the reservoir: their head is EPANET's
    # limit, the mean head across the closed pipes around them
    result, _, _ = assert_matches_epanet(os.path.join(DATA, "isolated.inp"), tmp_path)
    assert result.solution.isolated == ["J3", "J4", "J5"]
    assert result.heads["J5"] == pytest.approx(result.heads["J1"], abs=1e-12)
    assert result.heads["J3"] == pytest.approx(result.heads["J2"], abs=1e-12)
    assert all(abs(result.flows[k]) < 1e-12 for k in ("P3", "P4", "P5", "P6", "P7"))


def test_generic_steady_solver_agrees_at_the_settled_statuses():
    # two solvers on one compiled system: benchtwin's generic steady state
    # (CasADi Newton, dense start at the parts' start values) and the network solver
    from benchtwin.io.epanet import compile_network
    from benchtwin.solver.steady import steady_state
    result = solve_steady(os.path.join(NETWORKS, "Net3.inp"))
    csys = compile_network(result.model)
    ss = steady_state(csys, result.solution.p, np.zeros(0))
    net = result.model.system
    for nid, comp in net.nodes.items():
        assert ss[f"{comp.path}.H"] == pytest.approx(result.heads[nid], abs=1e-8)
    for lid, comp in net.links.items():
        assert ss[f"{comp.path}.m_flow"] / comp.fluid.rho == pytest.approx(
            result.flows[lid], abs=1e-10)


def test_benchtwin_does_not_import_wntr():
    import subprocess
    import sys
    code = "import sys, benchtwin.io.epanet; sys.exit('wntr' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


def test_unit_systems_give_one_answer(tmp_path):
    # the same seeded network in GPM/ft and in LPS/m: one answer in SI, up to
    # the rounding of EPANET's flow factors (448.831 gpm and 28.317 L/s per cfs)
    a = solve_steady(write_grid_inp(tmp_path / "a.inp", 5, 5, "GPM", "H-W", seed=7))
    b = solve_steady(write_grid_inp(tmp_path / "b.inp", 5, 5, "LPS", "H-W", seed=7))
    for n in a.heads:
        assert a.heads[n] == pytest.approx(b.heads[n], abs=2e-3)
    for k in a.flows:
        assert a.flows[k] == pytest.approx(b.flows[k], rel=1e-3, abs=1e-7)


@pytest.mark.slow
def test_large_generated_network_matches_epanet(tmp_path):
    """A few thousand junctions: build and solve times are printed (pytest -s)."""
    path = write_grid_inp(tmp_path / "large.inp", 60, 50, "LPS", "H-W", seed=11)
    result, heads, _ = assert_matches_epanet(path, tmp_path)
    assert len(heads) > 3000
    t = result.timings
    print(f"\nlarge network: {len(heads)} nodes, {len(result.flows)} links; "
          + ", ".join(f"{k} {v:.2f} s" for k, v in t.items()))


# -- analytic checks (no EPANET) -----------------------------------------------------------

def _two_reservoirs(tmp_path, extra=""):
    text = f"""[TITLE]
two reservoirs and one pipe
[RESERVOIRS]
 R1 100
 R2 80
[PIPES]
 P1 R1 R2 1000 300 100 0 {extra}
[OPTIONS]
 Units LPS
 Headloss H-W
[END]
"""
    path = tmp_path / "two.inp"
    path.write_text(text)
    return path


def test_hazen_williams_flow_between_two_reservoirs(tmp_path):
    # h = 10.667 L C^-1.852 d^-4.871 Q^1.852 (EPANET's 4.727 in ft-cfs: 10.6668)
    result = solve_steady(_two_reservoirs(tmp_path))
    Q = (20.0 / (10.6668 * 1000.0 / (100.0 ** 1.852 * 0.3 ** 4.871))) ** (1 / 1.852)
    assert result.flows["P1"] == pytest.approx(Q, rel=1e-4)


def test_check_valve_stops_reverse_flow(tmp_path):
    result = solve_steady(_two_reservoirs(tmp_path, "CV").parent / "two.inp")
    assert result.flows["P1"] > 0  # forward: open
    path = tmp_path / "rev.inp"
    path.write_text((tmp_path / "two.inp").read_text().replace("P1 R1 R2", "P1 R2 R1"))
    result = solve_steady(path)
    assert result.statuses["P1"] == "closed" and abs(result.flows["P1"]) < 1e-14


def test_steady_json_writes_heads_and_flows(tmp_path):
    out = tmp_path / "out" / "net1.json"
    result = steady_json(os.path.join(NETWORKS, "Net1.inp"), out)
    data = json.loads(out.read_text())
    assert set(data) == {"heads", "flows"}
    assert data["heads"]["2"] == pytest.approx(result.heads["2"])
    # Net1's tank 2: elevation 850 ft + level 120 ft
    assert data["heads"]["2"] == pytest.approx(970 * FT, abs=1e-9)
    assert all(math.isfinite(v) for v in data["flows"].values())


def test_reader_converts_to_si():
    inp = read_inp(os.path.join(NETWORKS, "Net1.inp"))
    assert inp.units.flow_units == "GPM"
    j = inp.junctions["10"]
    assert j.elevation == pytest.approx(710 * FT)
    assert j.demands[0][0] == pytest.approx(0.0)
    assert inp.junctions["11"].demands[0][0] == pytest.approx(150 / 448.831 * CFS)
    assert inp.pipes["10"].diameter == pytest.approx(18 * 0.0254)
    assert inp.tanks["2"].init_level == pytest.approx(120 * FT)
    model = build_network(inp)
    assert model.system.nodes["11"].parameters["demand"].value == pytest.approx(
        150 / 448.831 * CFS * inp.pattern_value("1", 0.0))


# -- malformed files ------------------------------------------------------------------------

@pytest.mark.parametrize("name, line, words", [
    ("bad_section.inp", 7, "unknown section"),
    ("bad_fields.inp", 7, "expected at least 6 fields"),
    ("bad_number.inp", 2, "elevation must be a number"),
    ("bad_node.inp", 7, "unknown node 'J9'"),
    ("bad_curve.inp", 6, "unknown head curve 'C9'"),
    ("bad_pattern.inp", 2, "unknown pattern 'P7'"),
    ("bad_duplicate.inp", 5, "already used"),
    ("bad_option.inp", 8, "unknown flow units"),
    ("bad_value.inp", 6, "length must be > 0"),
])
def test_malformed_file_names_file_line_and_fault(name, line, words):
    path = os.path.join(DATA, name)
    with pytest.raises(DataFileError) as err:
        read_inp(path)
    assert err.value.line == line and err.value.path == path
    msg = str(err.value)
    assert words in msg and f"{name}:{line}" in msg


def test_missing_file_is_a_data_file_error(tmp_path):
    with pytest.raises(DataFileError, match="cannot read"):
        read_inp(tmp_path / "nope.inp")
