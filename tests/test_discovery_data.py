"""Reading bench CSVs: every bad file is named with its column and line."""

import numpy as np
import pandas as pd
import pytest

from benchtwin.discovery.data import read_measurement
from benchtwin.errors import DataFileError


def write(tmp_path, text, name="run.csv"):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


GOOD = "time_s,heat_W,T_engine_out_K\n0,100,300\n1,100,300.5\n2,200,301\n3,200,301.2\n"


def test_reads_columns_and_values(tmp_path):
    m = read_measurement(write(tmp_path, GOOD), ["heat_W"], ["T_engine_out_K"])
    assert np.array_equal(m.t, [0, 1, 2, 3])
    assert np.array_equal(m.inputs["heat_W"], [100, 100, 200, 200])
    assert m.outputs["T_engine_out_K"][2] == 301.0


def test_missing_column_names_it_and_the_header(tmp_path):
    with pytest.raises(DataFileError) as e:
        read_measurement(write(tmp_path, GOOD), ["heat_W"], ["flow_m3_s"])
    msg = str(e.value)
    assert "'flow_m3_s'" in msg and "run.csv:1" in msg and "T_engine_out_K" in msg


def test_time_going_back_names_the_line(tmp_path):
    text = GOOD.replace("2,200,301\n", "0.5,200,301\n")
    with pytest.raises(DataFileError) as e:
        read_measurement(write(tmp_path, text), ["heat_W"], ["T_engine_out_K"])
    assert "line 4" in str(e.value) and "time_s" in str(e.value)


def test_nan_and_text_cells_name_column_and_line(tmp_path):
    with pytest.raises(DataFileError) as e:
        read_measurement(write(tmp_path, GOOD.replace("301.2", "")), ["heat_W"],
                         ["T_engine_out_K"])
    assert "T_engine_out_K" in str(e.value) and "line 5" in str(e.value)
    with pytest.raises(DataFileError) as e:
        read_measurement(write(tmp_path, GOOD.replace("300.5", "hot")), ["heat_W"],
                         ["T_engine_out_K"])
    assert "'hot'" in str(e.value) and "line 3" in str(e.value)


def test_celsius_in_a_kelvin_column_is_caught(tmp_path):
    text = "time_s,T_engine_out_K\n0,25\n1,26\n2,27\n"
    with pytest.raises(DataFileError) as e:
        read_measurement(write(tmp_path, text), [], ["T_engine_out_K"])
    assert "Celsius" in str(e.value) and "line 2" in str(e.value)


def test_rpm_in_a_rad_s_column_is_caught(tmp_path):
    frame = pd.DataFrame({"time_s": [0, 1, 2], "omega_rad_s": [3000.0, 3100.0, 2900.0]})
    frame.loc[1, "omega_rad_s"] = 3100.0
    with pytest.raises(DataFileError) as e:
        read_measurement(frame, [], ["omega_rad_s"])
    assert "rpm" in str(e.value)


def test_missing_file(tmp_path):
    with pytest.raises(DataFileError) as e:
        read_measurement(str(tmp_path / "nope.csv"), [], ["x"])
    assert "nope.csv" in str(e.value)
