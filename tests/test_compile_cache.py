"""Integrators share the Jacobian a compiled system builds once, and simulate as before."""


import numpy as np

import benchtwin.solver.compile as compile_module
from benchtwin.solver import CompiledSystem, Simulator, flatten, structure
from benchtwin.solver.initialize import _sparse_newton

from bench import ladder

GRID_A = np.linspace(0.0, 600.0, 31)


def _system():
    return CompiledSystem(structure(flatten(ladder.cooling_ladder(3))))


def _run(csys, t_end, **kw):
    res = Simulator(csys).simulate(t_end, inputs=ladder.LADDER_INPUTS, rtol=1e-6, atol=1e-6, **kw)
    return res.to_dataframe().values


def test_second_grid_reuses_the_jacobian_and_matches_a_fresh_system(monkeypatch):
    handed = []
    made = compile_module._integrator
    monkeypatch.setattr(compile_module, "_integrator",
                        lambda *a: handed.append(a[-1]) or made(*a))
    csys = _system()
    _run(csys, 600.0, t=GRID_A)
    jac = csys._prebuilt()["jacF"]
    again = _run(csys, 300.0, dt=2.0)            # another grid: a new integrator
    assert len(handed) >= 2
    assert all(h["jacF"] is jac for h in handed)  # built once, handed to every integrator
    # the handed-over Jacobian is the one IDAS would have built: same numbers, bit for bit
    fresh = _system()
    _sparse_newton(fresh)                        # initialization as in csys (its own Newton)
    fresh._prebuilt = dict                       # no prebuilt functions: IDAS builds its own
    assert np.array_equal(again, _run(fresh, 300.0, dt=2.0))
