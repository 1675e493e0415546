"""structure() records the wall time of each of its passes (``stats["seconds"]``)."""

import time

from benchtwin.solver import flatten, structure

from bench import ladder

PASSES = {"references", "aliases", "matching", "loop_equations", "checks_and_index_reduction", "blt",
          "solving_and_tearing", "substitution", "common_subexpressions",
          "outputs_and_starts"}


def test_the_passes_account_for_the_structure_time():
    flat = flatten(ladder.cooling_ladder(20))
    tic = time.perf_counter()
    sdae = structure(flat)
    wall = time.perf_counter() - tic
    seconds = sdae.stats["seconds"]
    assert set(seconds) == PASSES
    assert all(v >= 0.0 for v in seconds.values())
    # everything but the result's assembly
    assert 0.5 * wall < sum(seconds.values()) <= wall
    # no merge asked, no time in it
    assert structure(flat, merge_common=False).stats["seconds"]["common_subexpressions"] < \
        0.5 * seconds["common_subexpressions"]
