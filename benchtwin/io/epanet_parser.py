"""Reader of EPANET ``.inp`` files: the hydraulic sections, converted to SI.

:func:`read_inp` returns an :class:`InpNetwork` of plain records (nodes,
links, curves, patterns, controls, options) with every value in SI (m,
m3/s, W, m of head for pressures). It checks what EPANET checks: a section
name it does not know, a line with too few fields, a value that is not a
number or out of range, a link to an unknown node, an unknown curve or
pattern, a duplicate ID. Each raises :class:`~benchtwin.errors.DataFileError`
naming the file and line.

Sections for water quality, energy, reporting and drawing are read over.
Rule-based controls ([RULES]) are not read: EPANET applies them only after
the first hydraulic solution, so they do not act on the state at t = 0.

Reference: EPANET 2.2 User Manual (Rossman et al. 2020), appendix C.2 "Input
file format"; EPANET 2.2 source, ``input2.c`` and ``input3.c``.
"""

import math
import os
import re
from dataclasses import dataclass, field

from ..errors import DataFileError
from .epanet_units import NU, PER_CFS, Units

HYDRAULIC_SECTIONS = ("TITLE", "JUNCTIONS", "RESERVOIRS", "TANKS", "PIPES", "PUMPS", "VALVES",
                      "DEMANDS", "STATUS", "PATTERNS", "CURVES", "CONTROLS", "OPTIONS",
                      "TIMES", "EMITTERS")
SKIPPED_SECTIONS = ("RULES", "SOURCES", "QUALITY", "ROUGHNESS", "ENERGY", "REACTIONS",
                    "MIXING", "REPORT", "COORDINATES", "VERTICES", "LABELS", "BACKDROP",
                    "TAGS", "LEAKAGE", "END")
VALVE_TYPES = ("PRV", "PSV", "PBV", "FCV", "TCV", "GPV")


@dataclass
class Line:
    """One data line: its number in the file and its fields."""

    number: int
    fields: list


@dataclass
class JunctionData:
    id: str
    elevation: float          # m
    demands: list             # [(base m3/s, pattern id or None)]
    line: int


@dataclass
class ReservoirData:
    id: str
    head: float               # m
    pattern: str
    line: int


@dataclass
class TankData:
    id: str
    elevation: float          # m, bottom
    init_level: float         # m
    min_level: float
    max_level: float
    diameter: float           # m
    min_volume: float         # m3
    volume_curve: str
    overflow: bool
    line: int


@dataclass
class PipeData:
    id: str
    node1: str
    node2: str
    length: float             # m
    diameter: float           # m
    roughness: float          # C (H-W), m (D-W) or Manning n (C-M)
    minor_loss: float         # -
    status: str               # 'OPEN', 'CLOSED' or 'CV'
    line: int


@dataclass
class PumpData:
    id: str
    node1: str
    node2: str
    curve: str = None         # head curve id
    power: float = None       # W, constant-power pump
    speed: float = 1.0
    pattern: str = None
    status: str = "OPEN"
    points: list = None       # legacy inline curve [(Q m3/s, H m)]
    line: int = 0


@dataclass
class ValveData:
    id: str
    node1: str
    node2: str
    diameter: float           # m
    type: str                 # PRV, PSV, PBV, FCV, TCV, GPV
    setting: float            # m of head (PRV/PSV/PBV), m3/s (FCV), - (TCV); curve id (GPV)
    minor_loss: float
    status: str = "ACTIVE"    # 'ACTIVE' (setting in force), or fixed 'OPEN' / 'CLOSED'
    line: int = 0


@dataclass
class Control:
    """A simple control: set ``link`` to ``status``/``setting`` when the condition holds."""

    link: str
    status: str               # 'OPEN', 'CLOSED' or 'ACTIVE' (numeric setting)
    setting: float            # SI, or None
    kind: str                 # 'node', 'time' or 'clocktime'
    node: str = None
    above: bool = False
    level: float = 0.0        # m: tank level or junction pressure head (raw, see grade)
    time: float = 0.0         # s
    line: int = 0


@dataclass
class InpNetwork:
    """Everything :func:`read_inp` takes from an ``.inp`` file, in SI."""

    path: str
    title: list = field(default_factory=list)
    units: Units = None
    headloss: str = "H-W"
    options: dict = field(default_factory=dict)
    times: dict = field(default_factory=dict)
    junctions: dict = field(default_factory=dict)
    reservoirs: dict = field(default_factory=dict)
    tanks: dict = field(default_factory=dict)
    pipes: dict = field(default_factory=dict)
    pumps: dict = field(default_factory=dict)
    valves: dict = field(default_factory=dict)
    curves: dict = field(default_factory=dict)     # id -> [(x, y)] in file units
    curve_lines: dict = field(default_factory=dict)
    patterns: dict = field(default_factory=dict)   # id -> [multipliers]
    controls: list = field(default_factory=list)
    emitters: dict = field(default_factory=dict)

    @property
    def nodes(self):
        return {**self.junctions, **self.reservoirs, **self.tanks}

    @property
    def links(self):
        return {**self.pipes, **self.pumps, **self.valves}

    def pattern_value(self, pattern_id, t=0.0):
        """Multiplier of ``pattern_id`` at time ``t`` (s); 1 for no pattern."""
        if pattern_id is None:
            return 1.0
        values = self.patterns[pattern_id]
        step = self.times.get("PATTERN TIMESTEP", 3600.0)
        start = self.times.get("PATTERN START", 0.0)
        return values[int((t + start) // step) % len(values)]


# -- tokens and sections ----------------------------------------------------------

def split_sections(path, text):
    """``{section: [Line]}`` with comments stripped; unknown sections raise."""
    sections = {}
    current = None
    for number, raw in enumerate(text.splitlines(), start=1):
        data = raw.split(";", 1)[0].strip()
        if not data:
            continue
        if data.startswith("["):
            name = data.strip("[] \t").upper()
            if not data.rstrip().endswith("]") or \
                    name not in HYDRAULIC_SECTIONS + SKIPPED_SECTIONS:
                raise DataFileError(
                    f"unknown section {data!r}", path=path, line=number,
                    hint="EPANET sections are " + ", ".join(
                        f"[{s}]" for s in HYDRAULIC_SECTIONS + SKIPPED_SECTIONS))
            current = name
            sections.setdefault(name, [])
            continue
        if current is None:
            raise DataFileError(f"data before any [SECTION] header: {data!r}", path=path,
                                line=number, hint="start the file with a section such as [TITLE]")
        fields = raw.strip() if current == "TITLE" else _tokens(data)
        sections[current].append(Line(number, fields))
    return sections


def _tokens(data):
    """Whitespace-separated fields; a double-quoted field may hold spaces."""
    return [a if a else b for a, b in re.findall(r'"([^"]*)"|(\S+)', data)]


class _Reader:
    """Field access for one section, raising :class:`DataFileError` with the line."""

    def __init__(self, path, section):
        self.path, self.section = path, section

    def error(self, line, message, hint=None):
        return DataFileError(f"[{self.section}] {message}", path=self.path, line=line.number,
                             hint=hint)

    def need(self, line, n, layout):
        if len(line.fields) < n:
            raise self.error(line, f"expected at least {n} fields ({layout}), got "
                                   f"{len(line.fields)}: {' '.join(line.fields)!r}",
                             hint=f"write the line as: {layout}")

    def number(self, line, k, what, low=None, strict=False):
        try:
            value = float(line.fields[k])
        except ValueError:
            raise self.error(line, f"{what} must be a number, got {line.fields[k]!r}") from None
        if not math.isfinite(value):
            raise self.error(line, f"{what} must be finite, got {line.fields[k]!r}")
        if low is not None and (value <= low if strict else value < low):
            raise self.error(line, f"{what} must be {'>' if strict else '>='} {low:g}, "
                                   f"got {line.fields[k]}")
        return value


def _match(token, keyword):
    """EPANET's keyword match: ``keyword`` is a case-blind prefix of ``token``."""
    return token.upper().startswith(keyword.upper())


# -- the reader ----------------------------------------------------------------------

def read_inp(path):
    """Read an EPANET ``.inp`` file into an :class:`InpNetwork` (SI units).

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    InpNetwork

    Raises
    ------
    DataFileError
        naming the file, the line and what is wrong with it.
    """
    path = os.fspath(path)
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            text = fh.read()
    except OSError as exc:
        raise DataFileError(f"cannot read the network file: {exc.strerror}", path=path,
                            hint="check the path") from None
    sections = split_sections(path, text)
    net = InpNetwork(path)
    net.title = [ln.fields for ln in sections.get("TITLE", [])]
    _options(net, sections.get("OPTIONS", []))
    _times(net, sections.get("TIMES", []))
    _patterns(net, sections.get("PATTERNS", []))
    _curves(net, sections.get("CURVES", []))
    _nodes(net, sections)
    used = {}  # link ID -> line, across pipes, pumps and valves
    _pipes(net, sections.get("PIPES", []), used)
    _pumps(net, sections.get("PUMPS", []), used)
    _valves(net, sections.get("VALVES", []), used)
    _demands(net, sections.get("DEMANDS", []))
    _emitters(net, sections.get("EMITTERS", []))
    _status(net, sections.get("STATUS", []))
    _controls(net, sections.get("CONTROLS", []))
    _check(net)
    return net


OPTION_CHOICES = ("UNITS", "PRESSURE", "HEADLOSS", "HYDRAULICS", "QUALITY", "MAP", "VERIFY",
                  "UNBALANCED", "PATTERN", "DEMAND MODEL")
OPTION_VALUES = ("DEMAND MULTIPLIER", "EMITTER EXPONENT", "VISCOSITY", "DIFFUSIVITY",
                 "SPECIFIC GRAVITY", "TRIALS", "ACCURACY", "HEADERROR", "FLOWCHANGE",
                 "MINIMUM PRESSURE", "REQUIRED PRESSURE", "PRESSURE EXPONENT", "TOLERANCE",
                 "SEGMENTS", "HTOL", "QTOL", "RQTOL", "CHECKFREQ", "MAXCHECK", "DAMPLIMIT",
                 "EMITTER BACKFLOW", "BACKFLOW ALLOWED")


def _options(net, lines):
    rd = _Reader(net.path, "OPTIONS")
    opts = {"UNITS": "GPM", "HEADLOSS": "H-W", "PRESSURE": None, "PATTERN": "1",
            "DEMAND MULTIPLIER": 1.0, "SPECIFIC GRAVITY": 1.0, "VISCOSITY": None,
            "DEMAND MODEL": "DDA", "EMITTER EXPONENT": 0.5, "ACCURACY": 0.001,
            "CHECKFREQ": 2, "MAXCHECK": 10, "DAMPLIMIT": 0.0}
    for ln in lines:
        words = [w.upper() for w in ln.fields]
        key = _option_key(words)
        if key is None:
            raise rd.error(ln, f"unknown option {' '.join(ln.fields)!r}",
                           hint="options are " + ", ".join(OPTION_CHOICES + OPTION_VALUES))
        nkey = len(key.split())
        args = ln.fields[nkey:]
        if not args:
            continue  # EPANET accepts an option without a value
        if key == "UNITS":
            unit = args[0].upper()
            unit = "LPS" if unit == "SI" else unit
            if unit not in PER_CFS:
                raise rd.error(ln, f"unknown flow units {args[0]!r}",
                               hint="use one of " + ", ".join(PER_CFS))
            opts[key] = unit
        elif key == "HEADLOSS":
            form = args[0].upper()
            if form not in ("H-W", "D-W", "C-M"):
                raise rd.error(ln, f"unknown head loss formula {args[0]!r}",
                               hint="use H-W, D-W or C-M")
            opts[key] = form
        elif key == "PRESSURE":
            unit = args[0].upper()
            unit = "METERS" if unit in ("M", "METER", "METERS") else unit
            if unit not in ("PSI", "KPA", "METERS"):
                raise rd.error(ln, f"unknown pressure units {args[0]!r}",
                               hint="use PSI, KPA or METERS")
            opts[key] = unit
        elif key == "DEMAND MODEL":
            model = args[0].upper()
            if model not in ("DDA", "PDA"):
                raise rd.error(ln, f"unknown demand model {args[0]!r}", hint="use DDA or PDA")
            opts[key] = model
        elif key == "PATTERN":
            opts[key] = args[0]
        elif key in OPTION_VALUES and key not in ("EMITTER BACKFLOW", "BACKFLOW ALLOWED"):
            # EPANET (input3.c:optionvalue): the emitter exponent, like most values, > 0
            opts[key] = rd.number(ln, nkey, key.lower(), low=0.0,
                                  strict=key == "EMITTER EXPONENT")
        else:
            opts[key] = " ".join(args)
    net.options = opts
    net.headloss = opts["HEADLOSS"]
    net.units = Units(opts["UNITS"], opts["PRESSURE"], opts["SPECIFIC GRAVITY"])
    visc = opts["VISCOSITY"]
    if visc is None:
        opts["VISCOSITY"] = NU
    elif visc > 1e-3:
        opts["VISCOSITY"] = visc * NU
    else:
        opts["VISCOSITY"] = visc * net.units.viscosity


def _option_key(words):
    """The option named by the first words of a line (longest match first)."""
    for key in sorted(OPTION_CHOICES + OPTION_VALUES, key=lambda k: -len(k.split())):
        parts = key.split()
        if len(words) >= len(parts) and all(
                _match(w, p[:4]) and p.startswith(w[:len(p)]) for w, p in zip(words, parts)):
            return key
    return None


TIME_KEYS = ("DURATION", "HYDRAULIC TIMESTEP", "QUALITY TIMESTEP", "RULE TIMESTEP",
             "PATTERN TIMESTEP", "PATTERN START", "REPORT TIMESTEP", "REPORT START",
             "START CLOCKTIME", "STATISTIC")


def _times(net, lines):
    rd = _Reader(net.path, "TIMES")
    times = {"PATTERN TIMESTEP": 3600.0, "PATTERN START": 0.0, "START CLOCKTIME": 0.0}
    for ln in lines:
        words = [w.upper() for w in ln.fields]
        key = next((k for k in TIME_KEYS if len(words) >= len(k.split()) and all(
            _match(w, p[:4]) for w, p in zip(words, k.split()))), None)
        if key is None:
            raise rd.error(ln, f"unknown time option {' '.join(ln.fields)!r}",
                           hint="time options are " + ", ".join(TIME_KEYS))
        args = ln.fields[len(key.split()):]
        if key == "STATISTIC" or not args:
            continue
        times[key] = parse_time(rd, ln, args)
    if times["PATTERN TIMESTEP"] <= 0:
        raise rd.error(lines[-1] if lines else Line(0, []), "the pattern time step must be > 0")
    net.times = times


def parse_time(rd, ln, args):
    """Seconds from EPANET's time forms: ``1.5``, ``1:30``, ``90 MIN``, ``12 AM``."""
    text, unit = args[0], (args[1].upper() if len(args) > 1 else "")
    try:
        if ":" in text:
            parts = [float(x) for x in text.split(":")]
            hours = sum(v / 60 ** k for k, v in enumerate(parts))
        else:
            hours = float(text)
    except ValueError:
        raise rd.error(ln, f"{text!r} is not a time", hint="write hours as 1.5 or 1:30") from None
    if unit.startswith("SEC"):
        hours /= 3600.0
    elif unit.startswith("MIN"):
        hours /= 60.0
    elif unit.startswith("DAY"):
        hours *= 24.0
    elif unit in ("AM", "PM"):
        if hours >= 13 or hours < 0:
            raise rd.error(ln, f"clock time {text} {unit} is out of range")
        hours = hours % 12 + (12 if unit == "PM" else 0)
    elif unit and not unit.startswith("HOU"):
        raise rd.error(ln, f"unknown time unit {args[1]!r}", hint="use SEC, MIN, HOURS, DAYS, AM or PM")
    if hours < 0:
        raise rd.error(ln, f"a time must be >= 0, got {text}")
    return 3600.0 * hours


def _patterns(net, lines):
    rd = _Reader(net.path, "PATTERNS")
    for ln in lines:
        rd.need(ln, 2, "ID multiplier1 multiplier2 ...")
        values = [rd.number(ln, k, "a pattern multiplier") for k in range(1, len(ln.fields))]
        net.patterns.setdefault(ln.fields[0], []).extend(values)


def _curves(net, lines):
    rd = _Reader(net.path, "CURVES")
    for ln in lines:
        rd.need(ln, 3, "ID x-value y-value")
        point = (rd.number(ln, 1, "the curve's x value"), rd.number(ln, 2, "the curve's y value"))
        net.curves.setdefault(ln.fields[0], []).append(point)
        net.curve_lines.setdefault(ln.fields[0], ln.number)


def _pattern_ref(rd, net, ln, k):
    pid = ln.fields[k]
    if pid not in net.patterns:
        raise rd.error(ln, f"unknown pattern {pid!r}",
                       hint="define it in [PATTERNS] or leave the field empty")
    return pid


def _nodes(net, sections):
    u = net.units
    seen = {}

    def register(rd, ln):
        nid = ln.fields[0]
        if nid in seen:
            raise rd.error(ln, f"node ID {nid!r} is already used (line {seen[nid]})",
                           hint="give every junction, reservoir and tank its own ID")
        seen[nid] = ln.number
        return nid

    rd = _Reader(net.path, "JUNCTIONS")
    for ln in sections.get("JUNCTIONS", []):
        rd.need(ln, 2, "ID elevation (demand) (pattern)")
        nid = register(rd, ln)
        el = rd.number(ln, 1, "elevation") * u.length
        demand = rd.number(ln, 2, "demand") * u.flow if len(ln.fields) > 2 else 0.0
        pat = _pattern_ref(rd, net, ln, 3) if len(ln.fields) > 3 else None
        net.junctions[nid] = JunctionData(nid, el, [(demand, pat)], ln.number)
    rd = _Reader(net.path, "RESERVOIRS")
    for ln in sections.get("RESERVOIRS", []):
        rd.need(ln, 2, "ID head (pattern)")
        nid = register(rd, ln)
        head = rd.number(ln, 1, "head") * u.length
        pat = _pattern_ref(rd, net, ln, 2) if len(ln.fields) > 2 else None
        net.reservoirs[nid] = ReservoirData(nid, head, pat, ln.number)
    rd = _Reader(net.path, "TANKS")
    for ln in sections.get("TANKS", []):
        rd.need(ln, 2, "ID elevation initlevel minlevel maxlevel diameter (minvol) (volcurve)")
        nid = register(rd, ln)
        if len(ln.fields) <= 3:  # EPANET reads a two-field tank as a reservoir
            pat = _pattern_ref(rd, net, ln, 2) if len(ln.fields) > 2 else None
            net.reservoirs[nid] = ReservoirData(nid, rd.number(ln, 1, "head") * u.length,
                                                pat, ln.number)
            continue
        rd.need(ln, 6, "ID elevation initlevel minlevel maxlevel diameter (minvol) (volcurve)")
        el = rd.number(ln, 1, "elevation") * u.length
        init, lo, hi, diam = (rd.number(ln, k, w, low=0.0) * u.length for k, w in
                              ((2, "initial level"), (3, "minimum level"),
                               (4, "maximum level"), (5, "diameter")))
        minvol = rd.number(ln, 6, "minimum volume", low=0.0) * u.volume \
            if len(ln.fields) > 6 else 0.0
        curve = None
        if len(ln.fields) > 7 and ln.fields[7] != "*":
            curve = ln.fields[7]
            if curve not in net.curves:
                raise rd.error(ln, f"unknown volume curve {curve!r}",
                               hint="define it in [CURVES] or write * for none")
        overflow = False
        if len(ln.fields) > 8:
            flag = ln.fields[8].upper()
            if flag not in ("YES", "NO"):
                raise rd.error(ln, f"the overflow flag must be YES or NO, got {ln.fields[8]!r}")
            overflow = flag == "YES"
        if not lo <= init <= hi:
            raise rd.error(ln, f"the initial level {ln.fields[2]} must lie between the minimum "
                               f"{ln.fields[3]} and the maximum {ln.fields[4]}")
        net.tanks[nid] = TankData(nid, el, init, lo, hi, diam, minvol, curve, overflow, ln.number)


def _link_nodes(rd, net, ln, used):
    lid = ln.fields[0]
    if lid in used:
        raise rd.error(ln, f"link ID {lid!r} is already used (line {used[lid]})",
                       hint="give every pipe, pump and valve its own ID")
    used[lid] = ln.number
    nodes = net.nodes
    for k in (1, 2):
        if ln.fields[k] not in nodes:
            raise rd.error(ln, f"link {lid} connects to unknown node {ln.fields[k]!r}",
                           hint="define the node in [JUNCTIONS], [RESERVOIRS] or [TANKS]")
    if ln.fields[1] == ln.fields[2]:
        raise rd.error(ln, f"link {lid} starts and ends at node {ln.fields[1]}")
    return lid, ln.fields[1], ln.fields[2]


def _pipes(net, lines, used):
    rd, u = _Reader(net.path, "PIPES"), net.units
    rough = {"H-W": 1.0, "D-W": u.roughness_dw, "C-M": 1.0}[net.headloss]
    for ln in lines:
        rd.need(ln, 6, "ID node1 node2 length diameter roughness (minorloss) (status)")
        lid, n1, n2 = _link_nodes(rd, net, ln, used)
        length = rd.number(ln, 3, "length", low=0.0, strict=True) * u.length
        diam = rd.number(ln, 4, "diameter", low=0.0, strict=True) * u.diameter
        c = rd.number(ln, 5, "roughness", low=0.0, strict=True) * rough
        minor, status = 0.0, "OPEN"
        rest = ln.fields[6:8]
        if len(rest) == 1:
            if rest[0].upper() in ("OPEN", "CLOSED", "CV"):
                status = rest[0].upper()
            else:
                minor = rd.number(ln, 6, "minor loss coefficient", low=0.0)
        elif len(rest) == 2:
            minor = rd.number(ln, 6, "minor loss coefficient", low=0.0)
            status = rest[1].upper()
            if status not in ("OPEN", "CLOSED", "CV"):
                raise rd.error(ln, f"pipe status must be OPEN, CLOSED or CV, got {rest[1]!r}")
        net.pipes[lid] = PipeData(lid, n1, n2, length, diam, c, minor, status, ln.number)


def _pumps(net, lines, used):
    rd, u = _Reader(net.path, "PUMPS"), net.units
    for ln in lines:
        rd.need(ln, 3, "ID node1 node2 HEAD curve | POWER value (SPEED value) (PATTERN id)")
        lid, n1, n2 = _link_nodes(rd, net, ln, used)
        pump = PumpData(lid, n1, n2, line=ln.number)
        args = ln.fields[3:]
        if args and _is_number(args[0]):  # EPANET 1.x: power, or h1 q1, or h0 h1 q1 h2 q2
            x = [rd.number(ln, 3 + k, "a pump curve value") for k in range(len(args))]
            if len(x) == 1:
                pump.power = x[0] * u.power
            elif len(x) == 2:
                pump.points = [(x[1] * u.flow, x[0] * u.length)]
            elif len(x) >= 5:
                pump.points = [(0.0, x[0] * u.length), (x[2] * u.flow, x[1] * u.length),
                               (x[4] * u.flow, x[3] * u.length)]
            else:
                raise rd.error(ln, "an inline pump curve needs 1, 2 or 5 numbers")
        else:
            if len(args) % 2:
                raise rd.error(ln, f"pump keywords come in pairs, got {' '.join(args)!r}",
                               hint="write e.g. HEAD curve1 SPEED 1.0")
            for k in range(0, len(args), 2):
                key, val = args[k].upper(), args[k + 1]
                if _match(key, "POWER"):
                    pump.power = rd.number(ln, 4 + k, "pump power", low=0.0, strict=True) * u.power
                elif _match(key, "HEAD"):
                    if val not in net.curves:
                        raise rd.error(ln, f"pump {lid} uses unknown head curve {val!r}",
                                       hint="define the curve in [CURVES]")
                    pump.curve = val
                elif _match(key, "SPEE"):
                    pump.speed = rd.number(ln, 4 + k, "pump speed", low=0.0)
                elif _match(key, "PATT"):
                    pump.pattern = _pattern_ref(rd, net, ln, 4 + k)
                else:
                    raise rd.error(ln, f"unknown pump keyword {args[k]!r}",
                                   hint="use HEAD, POWER, SPEED or PATTERN")
        if pump.curve is None and pump.power is None and pump.points is None:
            raise rd.error(ln, f"pump {lid} has neither a head curve nor a power",
                           hint="add HEAD <curve id> or POWER <value>")
        net.pumps[lid] = pump


def _is_number(text):
    try:
        float(text)
        return True
    except ValueError:
        return False


def _valves(net, lines, used):
    rd, u = _Reader(net.path, "VALVES"), net.units
    for ln in lines:
        rd.need(ln, 6, "ID node1 node2 diameter type setting (minorloss)")
        lid, n1, n2 = _link_nodes(rd, net, ln, used)
        kind = ln.fields[4].upper()
        if kind not in VALVE_TYPES:
            raise rd.error(ln, f"unknown valve type {ln.fields[4]!r}",
                           hint="use one of " + ", ".join(VALVE_TYPES))
        diam = rd.number(ln, 3, "diameter", low=0.0, strict=True) * u.diameter
        minor = rd.number(ln, 6, "minor loss coefficient", low=0.0) if len(ln.fields) > 6 else 0.0
        status = "ACTIVE"
        if kind == "GPV":
            setting = ln.fields[5]
            if setting not in net.curves:
                raise rd.error(ln, f"GPV {lid} uses unknown head loss curve {setting!r}",
                               hint="define the curve in [CURVES]")
            status = "OPEN"
        else:
            setting = rd.number(ln, 5, "setting") * _setting_factor(u, kind)
        for k in (1, 2):
            if kind in ("PRV", "PSV", "FCV") and ln.fields[k] not in net.junctions:
                raise rd.error(ln, f"{kind} {lid} connects to {ln.fields[k]}, which is not a "
                                   "junction", hint="a pressure or flow control valve must "
                                                    "join two junctions (EPANET error 219)")
        net.valves[lid] = ValveData(lid, n1, n2, diam, kind, setting, minor, status, ln.number)


def _setting_factor(u, kind):
    return {"PRV": u.pressure, "PSV": u.pressure, "PBV": u.pressure, "FCV": u.flow}.get(kind, 1.0)


def _demands(net, lines):
    rd, u = _Reader(net.path, "DEMANDS"), net.units
    replaced = set()
    for ln in lines:
        rd.need(ln, 2, "junction demand (pattern)")
        if _match(ln.fields[0], "MULT"):
            net.options["DEMAND MULTIPLIER"] = rd.number(ln, 1, "demand multiplier", low=0.0,
                                                         strict=True)
            continue
        nid = ln.fields[0]
        if nid not in net.nodes:
            raise rd.error(ln, f"demand at unknown node {nid!r}",
                           hint="define the junction in [JUNCTIONS]")
        if nid not in net.junctions:
            continue  # EPANET ignores demands at tanks and reservoirs
        base = rd.number(ln, 1, "base demand") * u.flow
        pat = _pattern_ref(rd, net, ln, 2) if len(ln.fields) > 2 else None
        junction = net.junctions[nid]
        if nid not in replaced:  # the first [DEMANDS] line replaces the [JUNCTIONS] demand
            junction.demands = []
            replaced.add(nid)
        junction.demands.append((base, pat))


def _emitters(net, lines):
    """Emitter coefficients, to SI: ``C`` in m3/s per (m of pressure head)^gamma.

    A file gives ``q = C p^gamma`` in its flow and pressure units, so
    ``C_SI = C * flow / pressure^gamma`` with the units' factors to m3/s and m.
    """
    rd, u = _Reader(net.path, "EMITTERS"), net.units
    gamma = net.options["EMITTER EXPONENT"]
    for ln in lines:
        rd.need(ln, 2, "junction coefficient")
        if ln.fields[0] not in net.junctions:
            raise rd.error(ln, f"emitter at unknown junction {ln.fields[0]!r}",
                           hint="emitters sit on junctions defined in [JUNCTIONS]")
        coeff = rd.number(ln, 1, "emitter coefficient", low=0.0)
        if coeff > 0:  # EPANET: a zero coefficient is no emitter
            net.emitters[ln.fields[0]] = (coeff * u.flow / u.pressure ** gamma, ln.number)


def _status(net, lines):
    rd, u = _Reader(net.path, "STATUS"), net.units
    links = net.links
    for ln in lines:
        rd.need(ln, 2, "link status-or-setting")
        lid = ln.fields[0]
        if lid not in links:
            raise rd.error(ln, f"status of unknown link {lid!r}",
                           hint="name a pipe, pump or valve defined in this file")
        word = ln.fields[-1].upper()
        link = links[lid]
        value = None if word in ("OPEN", "CLOSED") else rd.number(ln, len(ln.fields) - 1,
                                                                 "status setting", low=0.0)
        if isinstance(link, PipeData):
            if link.status == "CV":
                raise rd.error(ln, f"the status of check valve {lid} cannot be set",
                               hint="remove the line; a check valve sets itself")
            if value is None:
                link.status = word
        elif isinstance(link, PumpData):
            if value is None:
                link.status = word
                if word == "OPEN":
                    link.speed = 1.0
            else:
                link.speed = value
                link.status = "OPEN" if value > 0 else "CLOSED"
        else:
            if value is None:
                link.status = word
            elif link.type == "GPV":
                raise rd.error(ln, f"the setting of GPV {lid} cannot be set here",
                               hint="give its curve in [VALVES]")
            else:
                link.setting = value * _setting_factor(u, link.type)
                link.status = "ACTIVE"


def _controls(net, lines):
    rd, u = _Reader(net.path, "CONTROLS"), net.units
    links = net.links
    layout = "LINK id setting IF NODE id ABOVE|BELOW value, or LINK id setting AT TIME t"
    for ln in lines:
        rd.need(ln, 6, layout)
        f = [w.upper() for w in ln.fields]
        lid = ln.fields[1]
        if not _match(f[0], "LINK"):
            raise rd.error(ln, f"a control starts with LINK, got {ln.fields[0]!r}", hint=layout)
        if lid not in links:
            raise rd.error(ln, f"control of unknown link {lid!r}")
        link = links[lid]
        if isinstance(link, PipeData) and link.status == "CV":
            raise rd.error(ln, f"check valve {lid} cannot be controlled")
        setting, status = None, f[2]
        if status not in ("OPEN", "CLOSED"):
            value = rd.number(ln, 2, "control setting")
            if isinstance(link, (PipeData, PumpData)):
                if value < 0:
                    raise rd.error(ln, "a pipe or pump setting must be >= 0")
                status = "CLOSED" if value == 0 else "OPEN"
                setting = value if isinstance(link, PumpData) else None
            else:
                status = "ACTIVE"
                setting = value * _setting_factor(u, link.type)
        elif isinstance(link, PumpData):
            setting = 1.0 if status == "OPEN" else 0.0
        if _match(f[4], "TIME") or _match(f[4], "CLOCKTIME"):
            kind = "clocktime" if _match(f[4], "CLOCKTIME") else "time"
            t = parse_time(rd, ln, ln.fields[5:7])
            if kind == "clocktime":
                t %= 86400.0
            net.controls.append(Control(lid, status, setting, kind, time=t, line=ln.number))
            continue
        rd.need(ln, 8, layout)
        node = ln.fields[5]
        if node not in net.nodes:
            raise rd.error(ln, f"control on unknown node {node!r}")
        if f[6] not in ("ABOVE", "BELOW"):
            raise rd.error(ln, f"expected ABOVE or BELOW, got {ln.fields[6]!r}", hint=layout)
        level = rd.number(ln, 7, "control level")
        # a tank level is in length units, a junction's in pressure units
        level *= u.length if node in net.tanks or node in net.reservoirs else u.pressure
        net.controls.append(Control(lid, status, setting, "node", node=node,
                                    above=f[6] == "ABOVE", level=level, line=ln.number))


def _check(net):
    """Cross-section checks: curves of pumps and GPVs, a fixed-head node, demand model."""
    path = net.path
    if not net.reservoirs and not net.tanks:
        raise DataFileError("the network has no reservoir or tank, so no head is fixed",
                            path=path, hint="add a [RESERVOIRS] or [TANKS] entry (EPANET error 224)")
    for pump in net.pumps.values():
        if pump.curve is not None:
            pts = net.curves[pump.curve]
            if not pts:
                raise DataFileError(f"pump {pump.id}: curve {pump.curve} has no points",
                                    path=path, line=pump.line)
    if net.options.get("DEMAND MODEL") == "PDA":
        raise DataFileError("pressure-driven demands (DEMAND MODEL PDA) are not supported",
                            path=path, hint="use DEMAND MODEL DDA")
