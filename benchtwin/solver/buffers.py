"""Evaluating a CasADi Function straight from and into numpy arrays."""

import numpy as np


def call_into_numpy(f, args, outputs):
    """Evaluate CasADi Function ``f`` on numpy ``args`` ({input name: array}); return
    ``({output name: array}, stats)`` for the named ``outputs``; ``stats()`` gives the
    evaluation's statistics (an integrator's steps, iterations, timings) as a dict,
    on demand: converting them costs 30 us a call, a sixtieth of a small simulation.

    An output with a dense pattern comes back with its CasADi shape; a sparse one as
    its nonzeros, in the order of its pattern (column-major, so ``ravel(order="F")``
    gives the nonzeros in either case). CasADi writes straight into the numpy arrays (a
    function buffer): converting a returned DM element by element cost 5 ms for the
    2,000 unknowns of a 999-component ladder on 61 output points, twenty times the copy.
    """
    buf, evaluate = f.buffer()
    keep = []  # the buffer holds raw pointers: the arrays must outlive the call
    for name, value in args.items():
        # column-major, as CasADi stores a matrix (a 1-D array is a column)
        a = np.asarray(value, dtype=float).ravel(order="F")
        keep.append(a)
        buf.set_arg(f.index_in(name), memoryview(a))
    out = {}
    for name in outputs:
        k = f.index_out(name)
        values = np.zeros(f.nnz_out(k))
        buf.set_res(k, memoryview(values))
        out[name] = values.reshape(f.size_out(k), order="F") \
            if f.sparsity_out(k).is_dense() else values
    evaluate()
    return out, buf.stats


def first_output(f, *args):
    """``f``'s first output on numpy ``args`` (positional, one per input), as an array of
    its dense shape: a Function called with numpy arrays converts each one to a DM
    element by element, 3.8 ms for the 513 columns of an event scan whose own
    evaluation takes 0.2 ms."""
    name = f.name_out(0)
    out, _ = call_into_numpy(f, dict(zip(f.name_in(), args)), (name,))
    sp = f.sparsity_out(0)
    if sp.is_dense():
        return out[name]
    full = np.zeros(f.size_out(0))  # the nonzeros in the places of the pattern
    full[tuple(np.array(sp.get_triplet()))] = out[name]
    return full
