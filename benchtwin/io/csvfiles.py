"""CSV files as bench software writes them: the separator and the decimal mark."""

import re

#: field separators a bench export may use, in order of preference on a tie
SEPARATORS = (",", ";", "\t")
_DECIMAL_COMMA = re.compile(r"^\s*[-+]?\d+,\d*(?:[eE][-+]?\d+)?\s*$")


def csv_dialect(path):
    r"""``(sep, decimal)`` of a CSV file, read from its first lines.

    The separator is the one of :data:`SEPARATORS` that splits the header into
    the most fields (a European bench export writes ``;``, a spreadsheet may
    write tabs); with ``;`` or tabs, numbers written with a decimal comma
    (``20000,5``) are read as such.

    Examples
    --------
    >>> import io
    >>> csv_dialect(io.StringIO("time_s;T_K\n0,5;300,25\n"))
    (';', ',')
    """
    if hasattr(path, "read"):
        start = path.tell()
        lines = [path.readline() for _ in range(6)]
        path.seek(start)
    else:
        with open(path, encoding="utf-8", errors="replace") as f:
            lines = [f.readline() for _ in range(6)]
    head = lines[0]
    sep = max(SEPARATORS, key=lambda c: (head.count(c), -SEPARATORS.index(c)))
    if head.count(sep) == 0:
        sep = ","
    decimal = "."
    if sep != ",":
        cells = [c for line in lines[1:] for c in line.rstrip("\r\n").split(sep)]
        if any(_DECIMAL_COMMA.match(c) for c in cells):
            decimal = ","
    return sep, decimal
