"""Bench exports as they come: comma, semicolon or tab separated, decimal points or commas.
The same measurement written four ways reads to the same numbers; what cannot be a number
still names its line."""

import numpy as np
import pytest

from benchtwin.discovery.data import header, read_measurement
from benchtwin.io.csvfiles import csv_dialect
from benchtwin.errors import DataFileError

ROWS = [(0.0, 20000.0, 298.15, -1.5), (0.5, 20000.0, 298.4, -1.25), (1.0, 40000.5, 299.0, 2e-3)]
COLUMNS = ["time_s", "heat_W", "T_engine_out_K", "current_A"]


def write(path, sep, decimal):
    def cell(v):
        text = repr(v)
        return text.replace(".", ",") if decimal == "," else text
    lines = [sep.join(COLUMNS)] + [sep.join(cell(v) for v in row) for row in ROWS]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("sep, decimal", [(",", "."), (";", ","), (";", "."), ("\t", "."),
                                          ("\t", ",")])
def test_every_dialect_reads_the_same_numbers(tmp_path, sep, decimal):
    path = write(tmp_path / "bench.csv", sep, decimal)
    assert csv_dialect(path) == (sep, decimal)
    assert header(path) == COLUMNS
    m = read_measurement(path, ["heat_W"], ["T_engine_out_K", "current_A"])
    expected = np.array(ROWS)
    np.testing.assert_array_equal(m.t, expected[:, 0])
    np.testing.assert_array_equal(m.inputs["heat_W"], expected[:, 1])
    np.testing.assert_array_equal(m.outputs["T_engine_out_K"], expected[:, 2])
    np.testing.assert_array_equal(m.outputs["current_A"], expected[:, 3])


def test_a_thousands_separator_is_not_guessed_and_names_its_line(tmp_path):
    path = tmp_path / "bench.csv"
    path.write_text("time_s;heat_W;T_engine_out_K\n0;20.000,5;298,15\n1;20000;298,2\n"
                    "2;20000;298,3\n")
    with pytest.raises(DataFileError, match=r"'heat_W', line 2: the value holds '20.000.5'"):
        read_measurement(path, ["heat_W"], ["T_engine_out_K"])


def test_a_current_in_milliamperes_is_caught_by_its_suffix(tmp_path):
    path = tmp_path / "bench.csv"
    path.write_text("time_s,current_A\n0,1.5\n1,250000\n2,1.4\n")
    with pytest.raises(DataFileError, match=r"line 3: 250000 cannot be right for unit A"):
        read_measurement(path, [], ["current_A"])


def test_the_reference_run_reads_the_same_from_a_european_export(tmp_path):
    from benchtwin.examples import cooling_loop
    ref = cooling_loop.reference()
    path = tmp_path / "bench_export.csv"
    ref.to_csv(path, sep=";", decimal=",", index=False)
    assert ";" in path.read_text().splitlines()[0] and "," in path.read_text().splitlines()[1]
    again = cooling_loop.reference(path)
    assert list(again.columns) == list(ref.columns)
    np.testing.assert_array_equal(again.to_numpy(), ref.to_numpy())
