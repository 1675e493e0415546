"""``discover`` on broken bench files: the data checks speak first, naming file, line and column.

Each file is a short synthetic record (150 rows of the cooling loop or of the
engine run-down) broken at one cell. The checks of ``read_measurement`` run
on the columns the probe simulation reads before anything is simulated, so
no test here simulates: ``Simulator.simulate`` and the workflow are replaced
by functions that fail the test. Data rows count from 0, so data row ``k`` is
line ``k + 2`` of the file (the header is line 1).
"""

import numpy as np
import pandas as pd
import pytest

from benchtwin.discovery import discover
from benchtwin.discovery.data import header, read_measurement
from benchtwin.discovery.subject import make_subject
from benchtwin.discovery.synthetic import coastdown_data, cooling_data
from benchtwin.discovery.systems import profile_for
from benchtwin.errors import DataFileError, InputError
from benchtwin.examples import cooling_loop, engine_coastdown
from benchtwin.solver import Simulator


@pytest.fixture(scope="module")
def cooling():
    return cooling_data(seed=1, t_end=149.0, step=1.0)


@pytest.fixture(scope="module")
def coast():
    return coastdown_data(seed=1, t_end=7.45, step=0.05)


@pytest.fixture(scope="module")
def frames(cooling, coast):
    return {"cooling_loop": cooling, "engine_coastdown": coast}


class Simulated(AssertionError):
    pass


@pytest.fixture
def no_simulation(monkeypatch):
    """Any simulation (the probe of make_subject, the workflow) fails the test."""
    import benchtwin.discovery.workflow as wf

    def simulate(*args, **kw):
        raise Simulated("simulated before the data were checked")

    monkeypatch.setattr(Simulator, "simulate", simulate)
    monkeypatch.setattr(wf.Workflow, "run", simulate)


def broken(tmp_path, frame, row=None, column=None, value=None, name="bench.csv"):
    """``frame`` written to ``tmp_path/name`` with ``value`` at data ``row`` of ``column``."""
    f = frame.astype(object)
    if row is not None:
        f.loc[row, column] = value
    p = tmp_path / name
    f.to_csv(p, index=False)
    assert len(f) == 150
    return str(p)


def raised(system, path, kind=DataFileError):
    with pytest.raises(kind) as e:
        discover(system, path, workers=1)
    return str(e.value)


def test_text_in_an_input_column_names_file_line_and_column(tmp_path, cooling, no_simulation):
    path = broken(tmp_path, cooling, 10, "heat_W", "abc")
    msg = raised("cooling_loop", path)
    assert f"{path}:12:" in msg and "'heat_W'" in msg and "'abc'" in msg
    assert "Table" not in msg


def test_nan_in_an_input_column_names_file_line_and_column(tmp_path, cooling, no_simulation):
    path = broken(tmp_path, cooling, 10, "pump_speed_rpm", np.nan)
    msg = raised("cooling_loop", path)
    assert f"{path}:12:" in msg and "'pump_speed_rpm'" in msg and "empty" in msg


@pytest.mark.parametrize("system", ["cooling_loop", "engine_coastdown"])
def test_repeated_time_names_the_line(tmp_path, frames, system, no_simulation):
    frame = frames[system]
    path = broken(tmp_path, frame, 20, "time_s", frame.time_s[19])
    msg = raised(system, path)
    assert f"{path}:22:" in msg and "'time_s'" in msg and "does not increase" in msg
    assert "could be matched" not in msg


@pytest.mark.parametrize("system", ["cooling_loop", "engine_coastdown"])
def test_text_in_time_names_the_line(tmp_path, frames, system, no_simulation):
    path = broken(tmp_path, frames[system], 10, "time_s", "ten")
    msg = raised(system, path)
    assert f"{path}:12:" in msg and "'time_s'" in msg and "'ten'" in msg


def test_no_time_column_names_file_and_header(tmp_path, cooling, no_simulation):
    path = broken(tmp_path, cooling.rename(columns={"time_s": "t"}))
    msg = raised("cooling_loop", path)
    assert f"{path}:1:" in msg and "'time_s'" in msg
    assert "the header has: t, heat_W, pump_speed_rpm" in msg


def test_no_measured_column_names_file_and_header(tmp_path, cooling, no_simulation):
    path = broken(tmp_path, cooling[["time_s", "heat_W", "pump_speed_rpm",
                                     "air_mass_flow_kg_s"]])
    msg = raised("cooling_loop", path, InputError)
    assert path in msg and "the header has: time_s, heat_W" in msg


def test_duplicated_column_is_refused(tmp_path, coast, no_simulation):
    path = tmp_path / "bench.csv"
    path.write_text("time_s,omega_rad_s,omega_rad_s\n" + "".join(
        f"{t},{w},{w}\n" for t, w in zip(coast.time_s, coast.omega_rad_s)))
    msg = raised("engine_coastdown", str(path))
    assert f"{path}:1:" in msg and "'omega_rad_s'" in msg and "columns 2 and 3" in msg
    with pytest.raises(DataFileError, match="omega_rad_s"):
        read_measurement(str(path), [], ["omega_rad_s"])
    frame = pd.concat([coast, coast.omega_rad_s], axis=1)
    with pytest.raises(DataFileError, match="both named 'omega_rad_s'"):
        header(frame)


def test_unused_column_is_accepted_and_named(tmp_path, coast, monkeypatch):
    import benchtwin.discovery.workflow as wf

    class Reached(Exception):
        pass

    def run(self):
        assert self.subject.unused == ["junk"]
        raise Reached

    monkeypatch.setattr(wf.Workflow, "run", run)
    path = broken(tmp_path, coast.assign(junk="n/a"))
    with pytest.warns(UserWarning, match="bench.csv: column junk matches no input"):
        with pytest.raises(Reached):
            discover("engine_coastdown", path, workers=1)


def test_discover_builds_and_compiles_the_system_once(tmp_path, cooling, monkeypatch):
    # the columns checked before the probe and the probe itself map onto one build
    import benchtwin
    import benchtwin.discovery.workflow as wf

    class Reached(Exception):
        pass

    def run(self):
        raise Reached

    builds = []
    original = benchtwin.build
    monkeypatch.setattr(benchtwin, "build", lambda system, **kw: builds.append(system)
                        or original(system, **kw))
    monkeypatch.setattr(wf.Workflow, "run", run)
    with pytest.raises(Reached):
        discover("cooling_loop", broken(tmp_path, cooling), workers=1)
    assert len(builds) == 1


def test_probe_lets_a_bad_sample_through(cooling, coast):
    # make_subject called directly, on rows nobody checked: the error of the bad rows,
    # not "none of the columns could be matched"
    sample = {c: cooling[c].to_numpy(dtype=float).copy() for c in cooling.columns}
    sample["heat_W"][10] = np.nan
    with pytest.raises(InputError, match="Table value at row 10"):
        make_subject(cooling_loop, "cooling_loop", list(cooling.columns),
                     profile=profile_for("cooling_loop", cooling_loop), sample=sample)
    sample = {c: coast[c].to_numpy(dtype=float).copy() for c in coast.columns}
    sample["time_s"][20] = sample["time_s"][19]
    with pytest.raises(InputError, match="must increase strictly"):
        make_subject(engine_coastdown, "engine_coastdown", list(coast.columns),
                     profile=profile_for("engine_coastdown", engine_coastdown),
                     sample=sample)
