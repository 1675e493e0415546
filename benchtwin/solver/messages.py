"""What CasADi and the SUNDIALS solvers print during benchtwin's calls, collected.

CasADi writes its warnings, the SUNDIALS solvers' messages and, when a Function
called inside another one fails, every input of the inner one (for a sensitivity
integrator, hundreds of lines of matrices) to Python's ``sys.stderr``. A failed
integration of a one-line ODE printed 395 lines after benchtwin's own error, and a
discovery run whose candidates fall back to finite differences printed 565. Every
failure becomes a benchtwin error of its own, so during its calls that output is
collected in a buffer (:func:`collected`). After a call that succeeds, the buffer is
written out as it came. After a failure, the caller reads the solver's last message
from it (:func:`solver_reason`, with the span's normalized time turned back into
seconds) and drops the rest.
"""

import contextlib
import io
import re
import sys
import threading

_lock = threading.Lock()
_local = threading.local()
_router = None  # the stand-in for sys.stderr while any thread collects
_collecting = 0  # blocks open in all threads


class _Router:
    """Stands in for ``sys.stderr``: a collecting thread's writes go to its buffer,
    every other thread's to the stream it replaced."""

    def __init__(self, target):
        self.target = target

    def write(self, text):
        out = getattr(_local, "buffer", None) or self.target
        # no stream at all (pythonw, some embedded interpreters): dropped, as before
        return out.write(text) if out is not None else len(text)

    def flush(self):
        if getattr(_local, "buffer", None) is None and self.target is not None:
            self.target.flush()

    def __getattr__(self, name):  # encoding, isatty, fileno...: the real stream's
        return getattr(self.target, name)


@contextlib.contextmanager
def collected():
    """Collect what is written to ``sys.stderr`` in this thread during the block.

    Yields the buffer (``io.StringIO``). When the block ends normally its text is
    written on, to the stream it would have gone to; when it raises, the text stays
    in the buffer for the caller to read. Other threads write as before.
    """
    global _router, _collecting
    with _lock:
        if _collecting == 0 or sys.stderr is not _router:
            _router = _Router(sys.stderr)
            sys.stderr = _router
        _collecting += 1
        router = _router
    buf = io.StringIO()
    outer = getattr(_local, "buffer", None)
    _local.buffer = buf
    ok = False
    try:
        yield buf
        ok = True
    finally:
        _local.buffer = outer
        with _lock:
            _collecting -= 1
            if _collecting == 0 and sys.stderr is router:
                sys.stderr = router.target
        if ok and buf.tell():
            out = outer if outer is not None else sys.stderr
            if out is not None:
                out.write(buf.getvalue())


#: the first line of CasADi's dump of a failed inner Function's inputs, and its other lines
_DUMP_HEAD = re.compile(r"^Function \S+ \(0x[0-9a-fA-F]+\)\s*$")
_DUMP_LINE = re.compile(r"^(Input \d+ \(|Output \d+ \(|\s*\[|\s*\]|\s*$)")
_WARNING = re.compile(r'^CasADi - .*?WARNING\("(?:[\w:]+ failed: )?(.*?)"\)')
_ROW = re.compile(r"(?:Inf|NaN) detected for output (ode|alg), at \(row (\d+), col \d+\)")
_RETURNED = re.compile(r'(\w+) returned "(\w+)"')
_AT_TIME = re.compile(r"^(?:At|Internal) t = ([-+0-9.eE]+)(?: and h = ([-+0-9.eE]+))?[ ,]*(.*)$")


def solver_lines(text):
    """The lines of ``text`` that are not dumps of a failed Function's inputs."""
    out, dumping = [], False
    for line in text.splitlines():
        if _DUMP_HEAD.match(line):
            dumping = True
        elif not (dumping and _DUMP_LINE.match(line)):
            dumping = False
            if line.strip():
                out.append(line.strip())
    return out


def solver_reason(text, t0=None, span=None):
    """The solver's own account of a failure, from the collected ``text``, or ''.

    The last SUNDIALS message (``At t = 0.5 repeated recoverable right-hand side
    function errors.``) with, for an integration over ``[t0, t0 + span]`` s in
    normalized time, the time and step in seconds; then CasADi's first warning (``Inf
    detected for output ode``), each once.
    """
    lines = solver_lines(text)
    reason = ""
    for line in reversed(lines):
        m = _AT_TIME.match(line)
        if m:
            what = m.group(3).rstrip(".").strip(" ,")
            if t0 is not None and span:
                at = f"at t = {t0 + float(m.group(1)) * span:.6g} s"
                if m.group(2):
                    at += f" (step {float(m.group(2)) * span:.3g} s)"
                reason = f"{at}: {what}"
            else:
                reason = what
            break
    warning = next((m.group(1).rstrip(".") for m in map(_WARNING.match, lines) if m), "")
    if warning and warning not in reason:
        reason = f"{reason}; {warning}" if reason else warning
    return reason


def failure_summary(text):
    """CasADi's exception ``text`` for a failed integration, shortened to what the
    solver returned (``CVode returned CV_REPTD_RHSFUNC_ERR``), else its last line."""
    m = _RETURNED.search(text)
    if m:
        return f"{m.group(1)} returned {m.group(2)}"
    lines = [ln for ln in str(text).strip().splitlines() if ln.strip()]
    return lines[-1] if lines else str(text)


def name_rows(reason, ode_names, alg_names):
    """``reason`` with CasADi's ``Inf detected for output ode, at (row k, col 0)`` said
    of what row ``k`` is: ``der(ode_names[k])``, or the algebraic equation
    ``alg_names[k]`` (sequences; an equation is printed only when named)."""
    def said(m):
        k = int(m.group(2))
        names = ode_names if m.group(1) == "ode" else alg_names
        if k >= len(names):
            return m.group(0)
        what = f"der({names[k]})" if m.group(1) == "ode" else f"the equation {names[k]}"
        return f"{what} became infinite or NaN"
    return _ROW.sub(said, reason)
