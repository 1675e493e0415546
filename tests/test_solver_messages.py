"""What CasADi and SUNDIALS print during a failed call is read into benchtwin's error,
not shown; after a call that succeeds it is passed on unchanged."""

import sys
import threading

import casadi as ca
import pytest

import benchtwin as bt
from benchtwin import Component
from benchtwin.errors import InputError, SimulationError
from benchtwin.solver.messages import collected, failure_summary, name_rows, solver_lines, \
    solver_reason
from models import FiniteEscape


def test_a_failed_integration_says_when_and_which_derivative_and_prints_nothing(capsys):
    s = Component("escape_sys")
    s.body = FiniteEscape("body")
    with pytest.raises(SimulationError) as info:
        bt.simulate(s, 2.0, dt=0.5)
    msg = str(info.value)
    # the solver stops at the escape time, 1 s, reported in seconds (it integrates the
    # span 0-2 s in normalized time, where it said t = 0.5), and the row it names is x's
    assert "between t = 0 s and 2 s, at t = 1 s" in msg
    assert "der(body.x) became infinite or NaN" in msg
    assert "CV_REPTD_RHSFUNC_ERR" in msg and "cvodes_interface.cpp" not in msg
    # CasADi printed about 400 lines of warnings here before
    assert capsys.readouterr().err == ""


def test_output_of_a_call_that_succeeds_is_passed_on_and_of_one_that_fails_kept(capsys):
    with collected() as buf:
        sys.stderr.write("a warning\n")
    assert buf.getvalue() == "a warning\n"
    assert capsys.readouterr().err == "a warning\n"
    with pytest.raises(RuntimeError):
        with collected() as buf:
            sys.stderr.write("At t = 0.25, , mxstep steps taken before reaching tout.\n")
            raise RuntimeError("failed")
    assert capsys.readouterr().err == ""
    assert solver_reason(buf.getvalue(), 100.0, 400.0) == \
        "at t = 200 s: mxstep steps taken before reaching tout"
    # nested: the inner block's output goes to the outer one's buffer
    with collected() as outer:
        with collected():
            sys.stderr.write("inner\n")
    assert outer.getvalue() == "inner\n" and capsys.readouterr().err == "inner\n"
    assert not type(sys.stderr).__name__ == "_Router"


def test_another_threads_output_is_not_collected(capsys):
    seen = threading.Event()

    def other():
        sys.stderr.write("from another thread\n")
        seen.set()

    with pytest.raises(RuntimeError):
        with collected() as buf:
            t = threading.Thread(target=other)
            t.start()
            t.join()
            raise RuntimeError("failed")
    assert seen.is_set() and buf.getvalue() == ""
    assert capsys.readouterr().err == "from another thread\n"


def test_the_reason_drops_casadis_dumps_of_inner_inputs():
    # what a failed sensitivity integration printed: the solver's line, then each inner
    # Function's inputs
    x = ca.SX.sym("x")
    p = ca.SX.sym("p")
    F = ca.integrator("F", "cvodes", {"x": x, "p": p, "ode": -100 * p * x}, 0, [1.0],
                      {"max_num_steps": 2})
    P = ca.MX.sym("p")
    J = ca.Function("J", [P], [ca.jacobian(F(x0=1, p=P)["xf"], P)])
    with pytest.raises(RuntimeError) as info:
        with collected() as buf:
            J(1.0)
    text = buf.getvalue()
    assert "Input 0 (x0)" in text  # CasADi's dump, collected
    lines = solver_lines(text)
    assert lines and not any(ln.startswith(("Function ", "Input ", "[")) for ln in lines)
    assert solver_reason(text, 0.0, 10.0).endswith("mxstep steps taken before reaching tout")
    assert "returned" in failure_summary(str(info.value))


def test_rows_are_named_after_the_states_and_equations():
    reason = "at t = 1 s; Inf detected for output alg, at (row 1, col 0)"
    assert name_rows(reason, ["a.T"], ["pipe.p balance", "hose.m_flow law"]) == \
        "at t = 1 s; the equation hose.m_flow law became infinite or NaN"
    # a row beyond the names stays as CasADi said it
    assert "row 5" in name_rows("Inf detected for output ode, at (row 5, col 0)", [], [])


def test_without_a_stderr_at_all_output_is_dropped_as_before(monkeypatch):
    monkeypatch.setattr(sys, "stderr", None)
    with collected() as buf:
        print("x", file=sys.stderr)
    assert buf.getvalue() == "x\n" and sys.stderr is None


@pytest.mark.parametrize("option", [{"rtol": -1.0}, {"atol": 0.0}, {"dt": -5.0},
                                    {"max_step": float("nan")}, {"rtol": "tight"}])
def test_a_tolerance_or_step_that_is_not_positive_is_named_before_casadi_sees_it(option, capsys):
    s = Component("escape_sys")
    s.body = FiniteEscape("body")
    name = next(iter(option))
    with pytest.raises(InputError, match=f"{name} must be a positive number"):
        bt.simulate(s, 0.5, **option)
    # IDAS and CVODES printed 'rtol < 0 illegal.' and CasADi raised from deep inside
    assert capsys.readouterr().err == ""
