"""CasADi Functions evaluated from and into numpy buffers against their own call."""

import casadi as ca
import numpy as np

from benchtwin.solver.buffers import call_into_numpy, first_output


def test_first_output_matches_the_function_on_matrices_and_scalars():
    x = ca.SX.sym("x", 3)
    p = ca.SX.sym("p", 2)
    t = ca.SX.sym("t")
    f = ca.Function("f", [x, p, t], [ca.vertcat(x[0] * p[1] + t, ca.sin(x[2]) - p[0])])
    m = f.map(5)
    rng = np.random.default_rng(3)
    X, P, T = rng.normal(size=(3, 5)), rng.normal(size=(2, 5)), rng.normal(size=5)
    expected = np.array(m(X, P, T.reshape(1, -1)))
    got = first_output(m, X, P, T)
    assert got.shape == (2, 5)
    np.testing.assert_array_equal(got, expected)
    # a single point: a scalar given as a list
    np.testing.assert_array_equal(first_output(f, X[:, 0], P[:, 0], [T[0]]).ravel(),
                                  expected[:, 0])


def test_first_output_fills_a_sparse_output_with_zeros_where_it_has_no_entries():
    x = ca.SX.sym("x", 3)
    y = ca.SX(4, 1)
    y[0], y[3] = x[0] * x[1], ca.exp(x[2])
    f = ca.Function("f", [x], [y])
    assert not f.sparsity_out(0).is_dense()
    got = first_output(f, np.array([2.0, 3.0, 0.0]))
    np.testing.assert_array_equal(got, np.array([[6.0], [0.0], [0.0], [1.0]]))


def test_call_into_numpy_gives_dense_outputs_in_shape_and_sparse_ones_as_nonzeros():
    x = ca.SX.sym("x", 2)
    sparse = ca.SX(3, 1)
    sparse[2] = x[0] + x[1]
    f = ca.Function("f", [x], [ca.vertcat(x, 2 * x).reshape((2, 2)), sparse],
                    ["x"], ["dense", "sparse"])
    out, stats = call_into_numpy(f, {"x": [1.0, 2.0]}, ("dense", "sparse"))
    np.testing.assert_array_equal(out["dense"], np.array(f([1.0, 2.0])[0]))
    np.testing.assert_array_equal(out["sparse"], [3.0])
