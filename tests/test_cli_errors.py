"""Bad input to the ``benchtwin`` command line: exit status 2 and one line that names
the option, path or line at fault, plus a ``fix:`` line; nothing written.

In-process (``main``) and in a temporary working directory; only one test runs a
simulation (the output that fails after it).
"""

import sys
import types

import pytest

from benchtwin.cli import main


@pytest.fixture(autouse=True)
def _in_tmp(tmp_path, monkeypatch):
    # default outputs (thermal_rc.csv...) land here, and relative paths are short
    monkeypatch.chdir(tmp_path)


def refused(capsys, *argv):
    """The first line of the refusal of ``benchtwin ARGV``, checked to be one."""
    status = main(list(argv))
    err = capsys.readouterr().err
    assert status == 2, err
    assert "Traceback" not in err and "unexpected error" not in err
    lines = err.strip().splitlines()
    assert lines[0].startswith(f"benchtwin {argv[0]}: "), err
    assert len(lines) == 2 and lines[1].startswith("  fix: "), err
    return lines[0]


def files(path):
    return sorted(p.relative_to(path).as_posix() for p in path.rglob("*"))


def write(tmp_path, name, text):
    path = tmp_path / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def line_of(text, marker):
    """1-based number of the line of ``text`` that holds ``marker``."""
    return next(i for i, s in enumerate(text.splitlines(), 1) if marker in s)


# -- output paths -----------------------------------------------------------------
@pytest.mark.parametrize("option, path, what", [
    ("--csv", "nodir/x.csv", "directory nodir does not exist"),
    ("--plot", "nodir/x.png", "directory nodir does not exist"),
    ("--csv", "out", "is a directory"),
    ("--plot", "out", "is a directory"),
    ("--plot", "x.xyz", "matplotlib cannot write .xyz files"),
    ("--plot", "x", "matplotlib needs a file extension"),
])
def test_simulate_refuses_an_output_path_before_running(tmp_path, capsys, option, path, what):
    (tmp_path / "out").mkdir()
    msg = refused(capsys, "simulate", "thermal_rc", option, path)
    assert f"{option} {path}: " in msg and what in msg
    assert files(tmp_path) == ["out"]  # neither the CSV nor the plot, no directory made


def test_unsupported_plot_format_hints_the_supported_ones(tmp_path, capsys):
    main(["simulate", "thermal_rc", "--csv", "x.csv", "--plot", "x.xyz"])
    err = capsys.readouterr().err
    assert ".png" in err and ".pdf" in err and ".svg" in err
    assert not (tmp_path / "x.csv").exists()  # refused before the CSV, not after


def test_simulate_refuses_a_file_as_the_output_directory(tmp_path, capsys):
    (tmp_path / "notes.txt").write_text("")
    msg = refused(capsys, "simulate", "thermal_rc", "--csv", "notes.txt/x.csv")
    assert "--csv notes.txt/x.csv: notes.txt is a file, not a directory" in msg


@pytest.mark.parametrize("fmt", ["json", "latex"])
@pytest.mark.parametrize("path, what", [("nodir/x.out", "directory nodir does not exist"),
                                        ("somedir", "is a directory")])
def test_graph_refuses_an_output_path(tmp_path, capsys, fmt, path, what):
    (tmp_path / "somedir").mkdir()
    msg = refused(capsys, "graph", "thermal_rc", "-f", fmt, "-o", path)
    assert f"--output {path}: " in msg and what in msg
    assert files(tmp_path) == ["somedir"]


@pytest.fixture
def fake_steady(monkeypatch):
    """Replace the EPANET solver: the calls of steady_json, or what it is to raise."""
    calls = []
    fake = types.ModuleType("benchtwin.io.epanet")

    def steady_json(inp, out):
        calls.append((inp, out))
        if fake.error:
            raise fake.error

    fake.steady_json, fake.error, fake.calls = steady_json, None, calls
    monkeypatch.setitem(sys.modules, "benchtwin.io.epanet", fake)
    return fake


def test_steady_refuses_a_directory_as_output_but_creates_missing_ones(tmp_path, capsys,
                                                                       fake_steady):
    write(tmp_path, "net.inp", "[TITLE]\n")
    (tmp_path / "somedir").mkdir()
    msg = refused(capsys, "steady", "net.inp", "--json", "somedir")
    assert "--json somedir: is a directory" in msg
    (tmp_path / "notes.txt").write_text("")
    msg = refused(capsys, "steady", "net.inp", "--json", "notes.txt/sub/o.json")
    assert "--json notes.txt/sub/o.json: notes.txt is a file, not a directory" in msg
    assert fake_steady.calls == []
    # steady creates the directories of its output: a missing one is no error
    assert main(["steady", "net.inp", "--json", "new/sub/o.json"]) == 0
    assert fake_steady.calls == [("net.inp", "new/sub/o.json")]


@pytest.mark.parametrize("option, path, what", [
    ("--json", "nodir/r.json", "directory nodir does not exist"),
    ("--json", "somedir", "is a directory"),
    ("--plot", "r.xyz", "matplotlib cannot write .xyz files"),
    ("--plot", "nodir/r.png", "directory nodir does not exist"),
    ("--csv", "nodir/r.csv", "directory nodir does not exist"),
])
def test_discover_refuses_an_output_path_before_calibrating(tmp_path, capsys, monkeypatch,
                                                            option, path, what):
    import benchtwin.discovery
    calls = []
    monkeypatch.setattr(benchtwin.discovery, "discover_cli", lambda *a: calls.append(a),
                        raising=False)
    (tmp_path / "somedir").mkdir()
    msg = refused(capsys, "discover", "engine_coastdown", "data.csv", option, path)
    assert f"{option} {path}: " in msg and what in msg
    assert calls == [] and files(tmp_path) == ["somedir"]


def test_an_os_error_names_the_file_and_exits_2(tmp_path, capsys, fake_steady):
    write(tmp_path, "net.inp", "[TITLE]\n")
    # what the checks cannot foresee: a write refused, a read refused
    fake_steady.error = PermissionError(13, "Permission denied", "o.json")
    msg = refused(capsys, "steady", "net.inp", "--json", "o.json")
    assert msg == "benchtwin steady: cannot write o.json: Permission denied"
    fake_steady.error = PermissionError(13, "Permission denied", "net.inp")
    msg = refused(capsys, "steady", "net.inp", "--json", "o.json")
    assert msg == "benchtwin steady: cannot read net.inp: Permission denied"
    fake_steady.error = OSError("Cannot save file into a non-existent directory: 'x'")
    assert "non-existent directory: 'x'" in refused(capsys, "steady", "net.inp")
    with pytest.raises(PermissionError):  # --traceback shows it whole
        fake_steady.error = PermissionError(13, "Permission denied", "o.json")
        main(["steady", "net.inp", "--json", "o.json", "--traceback"])


def test_an_output_that_fails_after_the_run_exits_2(tmp_path, capsys):
    # a file name longer than the file system allows passes every check; open() refuses it
    name = "x" * 300 + ".csv"
    msg = refused(capsys, "simulate", "thermal_rc", "--t-end", "0.1", "--csv", name)
    assert msg.startswith(f"benchtwin simulate: cannot write {name}: ")
    assert files(tmp_path) == []  # and the plot is not made either


# -- the example's own code -------------------------------------------------------
_RUN_42 = '''
def build():
    return 42


def run(t_end=1.0):
    return 42
'''


def test_run_must_return_a_result(tmp_path, capsys):
    write(tmp_path, "forty_two.py", _RUN_42)
    msg = refused(capsys, "simulate", "forty_two.py")
    assert "example 'forty_two.py': run() returned int, not a Result" in msg
    # --param needs a run() that takes params (or **kw for simulate)
    msg = refused(capsys, "simulate", "forty_two.py", "--param", "a.C=1")
    assert "run() takes no params, so --param cannot be used" in msg
    # build() gives no system: check and graph have nothing to work on, simulate may
    for command in (["check"], ["graph", "--format", "json"]):
        msg = refused(capsys, command[0], "forty_two.py", *command[1:])
        assert "build() returned int, not a Component, so there are no equations" in msg
    assert files(tmp_path) == ["forty_two.py"]


def test_an_example_that_tabulates_and_plots_its_own_result_needs_no_result(tmp_path, capsys):
    # a discovery or a wear study returns its own kind of result, with table() and plot()
    write(tmp_path, "own_kind.py", _RUN_42 + """

def table(res):
    import pandas as pd
    return pd.DataFrame({"answer": [res]})


def plot(res, path):
    open(path, "wb").write(b"plot of %d" % res)
""")
    assert main(["simulate", "own_kind.py"]) == 0
    assert (tmp_path / "own_kind.csv").read_text().split() == ["answer", "42"]
    assert (tmp_path / "own_kind.png").read_bytes() == b"plot of 42"


_IMPORT_RAISES = {
    "name": ("import math\n\nx = undefined_name + 1\n", "x = undefined_name",
             "raised NameError: name 'undefined_name' is not defined"),
    # the deepest line of the file: the raise inside the helper, not the call
    "helper": ("def helper():\n    raise RuntimeError('boom at import')\n\n\nhelper()\n",
               "raise RuntimeError", "raised RuntimeError: boom at import"),
    "import": ("import os\nimport nonexistent_module_xyz\n", "import nonexistent",
               "cannot import the example: No module named 'nonexistent_module_xyz'"),
}


@pytest.mark.parametrize("command", ["check", "simulate"])
@pytest.mark.parametrize("case", sorted(_IMPORT_RAISES))
def test_an_example_that_raises_at_import_names_file_and_line(tmp_path, capsys, command, case):
    text, marker, what = _IMPORT_RAISES[case]
    write(tmp_path, "models/broken.py", text)
    msg = refused(capsys, command, "models/broken.py")
    assert f"models/broken.py:{line_of(text, marker)}: " in msg and what in msg
    assert files(tmp_path) == ["models", "models/broken.py"]


_RAISES = '''
import json

from benchtwin.library.thermal import HeatCapacitor


def helper():
    raise RuntimeError("boom")


def build():
    {build_body}


def run(t_end=1.0):
    {run_body}
'''


def _raising_example(tmp_path, build_body="return helper()", run_body="return helper()"):
    text = _RAISES.replace("{build_body}", build_body).replace("{run_body}", run_body)
    write(tmp_path, "raising.py", text)
    return text


@pytest.mark.parametrize("command, func", [("check", "build"), ("graph", "build"),
                                           ("simulate", "run")])
def test_build_or_run_raising_names_the_examples_line(tmp_path, capsys, command, func):
    text = _raising_example(tmp_path)
    argv = [command, "raising.py"] + (["-f", "json"] if command == "graph" else [])
    msg = refused(capsys, *argv)
    line = line_of(text, 'raise RuntimeError("boom")')
    assert msg.endswith(f"example 'raising.py': {func}() raised RuntimeError "
                        f"at raising.py:{line}: boom")
    assert files(tmp_path) == ["raising.py"]


def test_a_library_failure_names_the_examples_calling_line(tmp_path, capsys):
    # the deepest frame in the example's file is the call into json
    text = _raising_example(tmp_path, run_body='return json.loads("{")')
    msg = refused(capsys, "simulate", "raising.py")
    assert f"run() raised JSONDecodeError at raising.py:{line_of(text, 'json.loads')}: " in msg


@pytest.mark.parametrize("command, body", [("check", "build_body"), ("simulate", "run_body")])
def test_a_benchtwin_error_of_the_example_passes_unchanged(tmp_path, capsys, command, body):
    _raising_example(tmp_path, **{body: 'return HeatCapacitor("a", C=-1.0)'})
    msg = refused(capsys, command, "raising.py")
    assert "[BT102] a: C must be in" in msg and "raised" not in msg


def test_keyboard_interrupt_in_the_example_still_interrupts(tmp_path, capsys):
    _raising_example(tmp_path, build_body="raise KeyboardInterrupt")
    assert main(["check", "raising.py"]) == 130
    assert capsys.readouterr().err.strip() == "benchtwin check: interrupted"


# -- values and input paths -------------------------------------------------------
@pytest.mark.parametrize("value", ["inf", "-inf", "nan", "0"])
def test_t_end_must_be_positive_and_finite(tmp_path, capsys, value):
    msg = refused(capsys, "simulate", "thermal_rc", f"--t-end={value}")
    assert "--t-end must be a positive finite number of seconds" in msg
    assert msg.endswith(f"got {float(value)}")
    assert files(tmp_path) == []


def test_a_directory_for_an_input_file_is_called_a_directory(tmp_path, capsys):
    (tmp_path / "models").mkdir()
    for argv in (["check", "models/"], ["simulate", "models/"], ["steady", "models"]):
        msg = refused(capsys, *argv)
        assert f": [BT401] {argv[1]}: is a directory, not " in msg
        assert "no such" not in msg
    # a bare name is an example name; the hint says it is a directory here
    status = main(["check", "models"])
    err = capsys.readouterr().err
    assert status == 2 and "fix: models is a directory: give the path of an example" in err
    assert files(tmp_path) == ["models"]
