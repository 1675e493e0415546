"""Where a build's time goes: :attr:`CompiledSystem.build_seconds`, the ``benchtwin.build``
log and ``benchtwin check``'s last lines."""

import logging
import pickle
import re
import time

import benchtwin as bt
from benchtwin.solver import CompiledSystem, flatten, structure

from bench import ladder
from models import rc_circuit as _rc


def test_build_seconds_name_every_stage_and_add_up_to_at_most_the_build():
    system = ladder.cooling_ladder(4)
    t0 = time.perf_counter()
    csys = bt.build(system)
    wall = time.perf_counter() - t0
    stages = csys.build_seconds
    assert list(stages) == ["flatten", "structure", "functions"]
    assert all(s > 0 for s in stages.values())
    assert sum(stages.values()) <= wall
    # structure's figure is the sum of its passes, which the StructuredDAE keeps
    assert abs(stages["structure"] - sum(csys.sdae.stats["seconds"].values())) < 1e-12
    assert {"references", "aliases", "matching", "blt"} <= set(csys.sdae.stats["seconds"])
    # the Jacobians every integrator shares, once the first is made
    bt.simulate(csys, 60.0, dt=10.0, inputs=ladder.LADDER_INPUTS)
    assert csys.build_seconds["jacobians"] > 0
    # they travel with the system to a worker process
    assert pickle.loads(pickle.dumps(csys)).build_seconds == csys.build_seconds


def test_each_flatten_times_itself():
    a = flatten(ladder.cooling_ladder(2))
    b = flatten(ladder.cooling_ladder(12))
    assert 0 < a.seconds and 0 < b.seconds
    sdae = structure(b)
    # a system compiled by hand reports what its StructuredDAE recorded
    assert set(CompiledSystem(sdae).build_seconds) == {"flatten", "structure", "functions"}


def test_a_build_logs_its_sizes_and_stages(caplog):
    with caplog.at_level(logging.INFO, logger="benchtwin.build"):
        bt.build(_rc())
    (record,) = [r for r in caplog.records if r.name == "benchtwin.build"]
    assert re.search(r"built rc: 1 states, 0 algebraic unknowns; flatten \d\.\d{3} s, "
                     r"structure \d\.\d{3} s, functions \d\.\d{3} s", record.getMessage())


def test_check_prints_the_build_time_last(capsys):
    from benchtwin.cli import main
    assert main(["check", "thermal_rc"]) == 0
    out = capsys.readouterr().out
    tail = out[out.index("build time:"):].splitlines()
    total = float(tail[0].split()[2])
    stages = {line.split(":")[0].strip(): float(line.split(":")[1].split()[0])
              for line in tail[1:]}
    assert set(stages) == {"flatten", "structure", "functions"}
    assert abs(total - sum(stages.values())) < 2e-3  # each printed to the millisecond
    structure_line = next(line for line in tail if line.strip().startswith("structure:"))
    assert "solving and tearing" in structure_line  # its passes, those of 0.5 ms or more
