"""The ``benchtwin`` command line, run as ``python -m benchtwin`` in a temporary directory.

The thermal RC example cools a 10 J/K mass from 400 K through a 2 W/K wall
to 300 K: ``T = 300 + 100 exp(-t / 5)`` and ``Q_wall = 2 (T - 300)``.
"""

import json
import subprocess
import sys
import types

import networkx as nx
import numpy as np
import pandas as pd
import pytest

from benchtwin.cli import main

C, G, T0, T_AMB = 10.0, 2.0, 400.0, 300.0  # J/K, W/K, K, K
RTOL = 1e-10  # what thermal_rc.run() asks of the integrator
#: the local tolerance accumulated over a few hundred steps, on a 400 K state
T_TOL = 100 * RTOL * T0


def bt(*args, cwd):
    return subprocess.run([sys.executable, "-m", "benchtwin", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=120)


def rc_analytic(t):
    return T_AMB + (T0 - T_AMB) * np.exp(-np.asarray(t) * G / C)


def test_simulate_writes_the_rc_solution(tmp_path):
    out = bt("simulate", "thermal_rc", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    csv, png = tmp_path / "thermal_rc.csv", tmp_path / "thermal_rc.png"
    assert str(csv.name) in out.stdout and str(png.name) in out.stdout
    df = pd.read_csv(csv)
    assert list(df.columns) == ["time_s", "T_mass_K", "Q_wall_W"]
    assert df["time_s"].iloc[-1] == pytest.approx(25.0)
    assert np.max(np.abs(df["T_mass_K"] - rc_analytic(df["time_s"]))) < T_TOL
    # heat through the wall is G (T - T_amb): positive from mass to ambient
    assert np.max(np.abs(df["Q_wall_W"] - G * (df["T_mass_K"] - T_AMB))) < G * T_TOL
    data = png.read_bytes()
    assert len(data) > 1000 and data[:8] == b"\x89PNG\r\n\x1a\n"


def test_simulate_options(tmp_path):
    out = bt("simulate", "thermal_rc", "--t-end", "10", "--csv", "rc10.csv",
             "--plot", "rc10.png", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    df = pd.read_csv(tmp_path / "rc10.csv")
    assert df["time_s"].iloc[-1] == pytest.approx(10.0)
    # at two time constants the mass has lost 1 - e^-2 of its excess temperature
    assert df["T_mass_K"].iloc[-1] == pytest.approx(T_AMB + 100 * np.exp(-2.0), abs=T_TOL)
    assert (tmp_path / "rc10.png").stat().st_size > 0


def test_simulate_with_parameter_values(tmp_path):
    # wall.G = 4 W/K halves the time constant: 300 + 100 exp(-t / 2.5)
    out = bt("simulate", "thermal_rc", "--param", "wall.G=4", "--param", "mass.C=10",
             cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    df = pd.read_csv(tmp_path / "thermal_rc.csv")
    assert np.max(np.abs(df["T_mass_K"] - (T_AMB + 100 * np.exp(-df["time_s"] / 2.5)))) < T_TOL
    assert np.max(np.abs(df["Q_wall_W"] - 4.0 * (df["T_mass_K"] - T_AMB))) < 4 * T_TOL


@pytest.mark.parametrize("param, words", [
    ("wall.G", "--param 'wall.G' is not PATH=VALUE with a number"),
    ("wall.G=fast", "--param 'wall.G=fast' is not PATH=VALUE"),
    ("wall.Gx=4", "no parameter named 'wall.Gx'"),
    ("wall.G=-4", "wall: G must be in [0.0, inf] W/K, got -4.0"),
])
def test_simulate_refuses_a_bad_parameter_value(tmp_path, param, words):
    out = bt("simulate", "thermal_rc", "--param", param, cwd=tmp_path)
    assert out.returncode == 2 and words in out.stderr, out.stderr
    assert not (tmp_path / "thermal_rc.csv").exists()


def _counts(text):
    out = {}
    for line in text.splitlines():
        key, sep, val = line.strip().partition(":")
        if sep and val.strip().split(" ")[0].isdigit():
            out[key.strip()] = int(val.strip().split(" ")[0])
    return out


def test_check_reports_the_structure(tmp_path):
    out = bt("check", "thermal_rc", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    n = _counts(out.stdout)
    # HeatCapacitor 2 + ThermalConductor 3 + FixedTemperature 1 + two sets x (T equal, flow sum)
    assert n["equations (flat)"] == 10 and n["variables (flat)"] == 10
    assert n["states"] == 1 and n["algebraic"] == 0
    # an ODE: every equation left after alias elimination is solved symbolically
    assert n["aliases eliminated"] + n["solved symbolically"] == n["equations (flat)"]
    assert n["aliases eliminated"] == 7
    # the conductor's Q_flow = G (T_a - T_b) reads port temperatures: left to the passes
    assert n["definitions substituted"] == 0
    assert n["parameters"] == 3 and n["inputs"] == 0
    assert "mass.T [K], start 400" in out.stdout
    assert "mass.C = 10 J/K" in out.stdout and "wall.G = 2 W/K" in out.stdout
    assert "largest 1" in out.stdout


def test_check_counts_the_equations_as_written_and_the_definitions(tmp_path):
    from benchtwin.solver import flatten
    from examples import cooling_loop
    out = bt("check", "cooling_loop", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    n = _counts(out.stdout)
    written = flatten(cooling_loop.build())
    assert n["equations (flat)"] == len(written.equations)
    assert n["variables (flat)"] == len(written.variables)
    # the pump's head, the pipes' and the radiator's volume flows and pressure drops...
    assert n["definitions substituted"] >= 8


@pytest.mark.parametrize("fmt, ext", [("graphml", "graphml"), ("dot", "dot"), ("json", "json"),
                                      ("latex", "tex"), ("markdown", "md")])
def test_graph_formats(tmp_path, monkeypatch, capsys, fmt, ext):
    # in-process (the subprocess path is covered by the next test): one interpreter start less
    monkeypatch.chdir(tmp_path)
    assert main(["graph", "thermal_rc", "--format", fmt]) == 0
    assert f"thermal_rc.{ext}" in capsys.readouterr().out
    path = tmp_path / f"thermal_rc.{ext}"
    text = path.read_text()
    if fmt == "graphml":
        g = nx.read_graphml(path)
        assert sum(d["node_type"] == "equation" for _, d in g.nodes(data=True)) == 3
    elif fmt == "json":
        data = json.loads(text)
        assert all("provenance" in d for d in data["nodes"] if d["node_type"] == "equation")
    elif fmt == "dot":
        assert text.startswith('graph "thermal_rc"')
    elif fmt == "latex":
        assert r"\dot{T}_{\mathrm{mass}}" in text and text.rstrip().endswith(r"\end{document}")
    else:
        assert "## mass (HeatCapacitor)" in text


def test_graph_components_to_stdout(tmp_path):
    out = bt("graph", "thermal_rc", "-f", "json", "--graph", "components", "-o", "-", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    g = nx.node_link_graph(json.loads(out.stdout), edges="edges")
    assert g.nodes["wall"]["class"] == "ThermalConductor"


def test_check_lists_the_events_as_declared(tmp_path):
    out = bt("check", "fan_cooling", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    events = out.stdout.split("\nevents:\n")[1].split("\n\n")[0].splitlines()
    assert events == [
        "  switch 'switch on': ((1-switch.on)*(switch.u-switch.u_high)) crosses zero (rising)",
        "  switch 'switch off': (switch.on*(switch.u_low-switch.u)) crosses zero (rising)"]


def test_examples_lists_every_bundled_example_with_its_first_line(tmp_path):
    from benchtwin.io.examples import bundled_examples
    out = bt("examples", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    lines = {line.split()[0]: line for line in out.stdout.splitlines() if line.strip()}
    assert set(bundled_examples()) <= set(lines)
    assert "Thermal RC decay" in lines["thermal_rc"]
    assert "benchtwin simulate NAME" in out.stdout


def test_bad_example_name_exits_2_without_traceback(tmp_path):
    out = bt("simulate", "thermal_cr", cwd=tmp_path)
    assert out.returncode == 2
    assert "no example named 'thermal_cr'" in out.stderr
    assert "thermal_rc" in out.stderr  # the list of bundled examples, and the suggestion
    assert "Traceback" not in out.stderr


_USER_EXAMPLE = '''
from benchtwin import Component, connect, simulate
from benchtwin.library.thermal import FixedTemperature, HeatCapacitor, ThermalConductor


def build():
    s = Component("two_masses")
    s.a = HeatCapacitor("a", C={C_a}, T_start=350.0)
    s.b = HeatCapacitor("b", C=5.0, T_start=300.0)
    s.wall = ThermalConductor("wall", G=1.0)
    connect(s.a.port, s.wall.port_a)
    connect(s.wall.port_b, s.b.port)
    return s


def run(t_end=10.0):
    {run_body}
'''


def _write_example(tmp_path, C_a="5.0", run_body="return simulate(build(), t_end, dt=0.1, rtol=1e-10, atol=1e-10)"):
    path = tmp_path / "two_masses.py"
    path.write_text(_USER_EXAMPLE.replace("{C_a}", C_a).replace("{run_body}", run_body))
    return path


def test_example_from_a_file(tmp_path):
    path = _write_example(tmp_path)
    out = bt("check", str(path), cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert _counts(out.stdout)["states"] == 2
    out = bt("simulate", str(path), cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    df = pd.read_csv(tmp_path / "two_masses.csv")  # no table(): every variable
    # two equal masses exchange heat to the mean, 325 K, with time constant C/(2G) = 2.5 s
    t = df["time_s"].to_numpy()
    assert np.max(np.abs(df["a.T"] - (325 + 25 * np.exp(-t / 2.5)))) < T_TOL
    assert np.max(np.abs(df["a.T"] + df["b.T"] - 650)) < 2 * T_TOL  # energy conserved


def test_model_error_exits_2_with_its_message(tmp_path):
    path = _write_example(tmp_path, C_a="-1.0")
    out = bt("check", str(path), cwd=tmp_path)
    assert out.returncode == 2
    assert "BT102" in out.stderr and "a: C must be in" in out.stderr
    assert "Traceback" not in out.stderr


def test_unexpected_error_exits_1_on_one_line(tmp_path):
    # a failure in run() or build() is the example's (tests/test_cli_errors.py); one in
    # a step the command takes after them stands for a bug: status 1, one line
    path = _write_example(tmp_path)
    path.write_text(path.read_text() + "\n\ndef table(res):\n    return 1 / 0\n")
    out = bt("simulate", str(path), cwd=tmp_path)
    assert out.returncode == 1
    assert "ZeroDivisionError" in out.stderr and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_missing_example_file_names_it(tmp_path):
    assert main(["check", str(tmp_path / "nowhere.py")]) == 2


def test_steady_delegates(tmp_path, monkeypatch, capsys):
    calls = []
    fake = types.ModuleType("benchtwin.io.epanet")
    fake.steady_json = lambda inp, out: calls.append((inp, out))
    monkeypatch.setitem(sys.modules, "benchtwin.io.epanet", fake)
    inp = tmp_path / "net.inp"
    inp.write_text("[TITLE]\n")
    assert main(["steady", str(inp), "--json", str(tmp_path / "o.json")]) == 0
    assert calls == [(str(inp), str(tmp_path / "o.json"))]
    assert main(["steady", str(tmp_path / "absent.inp")]) == 2
    assert "absent.inp" in capsys.readouterr().err


def test_discover_delegates_with_mapping(tmp_path, monkeypatch, capsys):
    import benchtwin.discovery
    calls = []
    monkeypatch.setattr(benchtwin.discovery, "discover_cli",
                        lambda *a: calls.append(a), raising=False)
    argv = ["discover", "cooling_loop", "data.csv", "--json", "r.json", "--plot", "r.png",
            "--map", "T_out_K=radiator.T", "--map", "Q_m3_s=pump.V_flow", "--csv", "r.csv"]
    assert main(argv) == 0
    assert calls == [("cooling_loop", "data.csv", "r.json", "r.png",
                      {"T_out_K": "radiator.T", "Q_m3_s": "pump.V_flow"}, "r.csv")]
    assert main(["discover", "s", "d.csv"]) == 0  # no --plot: no figure, report beside
    assert calls[-1] == ("s", "d.csv", "d_report.json", None, {}, None)
    assert main(["discover", "s", "d.csv", "--map", "no_equals_sign"]) == 2
    assert "COLUMN=VARIABLE" in capsys.readouterr().err


_CLASH = '''
from benchtwin import Component, connect, simulate
from benchtwin.library.thermal import FixedTemperature


def build():
    s = Component("clash")
    s.hot = FixedTemperature("hot", T=400.0)
    s.cold = FixedTemperature("cold", T=300.0)
    connect(s.hot.port, s.cold.port)
    return s


def run(t_end=1.0):
    return simulate(build(), t_end)
'''


def test_structural_error_is_printed_in_full(tmp_path):
    # two fixed temperatures joined: the port temperature is fixed twice, its heat flow never
    path = tmp_path / "clash.py"
    path.write_text(_CLASH)
    out = bt("check", str(path), cwd=tmp_path)
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert "BT201" in out.stderr and "structurally singular" in out.stderr
    assert "over-determined" in out.stderr and "hot.port.T" in out.stderr
    assert "under-determined" in out.stderr and "Q_flow" in out.stderr
    assert "hot:" in out.stderr and "cold:" in out.stderr  # the equations, by origin
