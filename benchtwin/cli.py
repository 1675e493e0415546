"""The ``benchtwin`` command line.

::

    benchtwin simulate EXAMPLE [--csv OUT.csv] [--plot OUT.png] [--t-end S]
    benchtwin check EXAMPLE
    benchtwin graph EXAMPLE --format graphml|dot|json|latex|markdown [-o OUT]
    benchtwin steady NET.inp --json OUT.json
    benchtwin discover SYSTEM DATA.csv --json REPORT.json --plot REPORT.png [--map col=var ...]

EXAMPLE is a bundled example name (``thermal_rc``) or the path of a ``.py``
file that follows the example convention (``benchtwin/examples/__init__.py``).
A benchtwin error is printed as its message (which names the culprit and a
fix) and exits with status 2, as do an exception raised by the example's own
code (named by its file and line) and a file that cannot be read or written;
anything unexpected exits with status 1 and a one-line message
(``--traceback`` shows the whole story).
"""

import argparse
import inspect
import math
import os
import sys
import warnings

from .errors import BenchtwinError, InputError

#: file extension written by ``graph`` for each format
GRAPH_EXT = {"graphml": "graphml", "dot": "dot", "json": "json", "latex": "tex",
             "markdown": "md"}


def main(argv=None):
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); return the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _warning_printer(args.command)
            return args.func(args) or 0
    except BenchtwinError as exc:
        if args.traceback:
            raise
        print(f"benchtwin {args.command}: {_message(exc)}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # the reader went away (`benchtwin check X | head`): stop quietly, like other tools
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:
        # the backstop of _check_output: a file the checks could not foresee (permissions,
        # a full disk, a file read by a library) is the user's to fix, not a bug
        if args.traceback:
            raise
        print(f"benchtwin {args.command}: {_os_message(exc, args)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"benchtwin {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # the one place that turns any failure into a status
        if args.traceback:
            raise
        first = (_message(exc).strip().splitlines() or [""])[0]
        print(f"benchtwin {args.command}: unexpected error: {type(exc).__name__}: {first} "
              "(run with --traceback for details)", file=sys.stderr)
        return 1


def _warning_printer(command):
    """benchtwin's own warnings as one line each on stderr, ``benchtwin CMD: warning: ...``
    (not Python's file:line form, which points into benchtwin); others as Python prints them."""
    python_printer = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        if category.__module__.startswith("benchtwin") or \
                os.path.dirname(os.path.abspath(filename)).startswith(_PACKAGE_DIR):
            print(f"benchtwin {command}: warning: {message}", file=file or sys.stderr)
        else:
            python_printer(message, category, filename, lineno, file, line)
    return show


_PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))


def _message(exc):
    # str() of a KeyError subclass is the repr of its message; show the text itself
    return str(exc.args[0]) if len(exc.args) == 1 else str(exc)


def _os_message(exc, args):
    """``cannot write PATH: reason`` (or read) and a fix line for an OSError."""
    reason = exc.strerror or str(exc)
    if exc.filename is None:  # e.g. pandas: "Cannot save file into a non-existent directory"
        return f"cannot read or write a file: {reason}\n  fix: check the paths given"
    path = os.fsdecode(exc.filename)
    outputs = {os.path.abspath(p) for p in getattr(args, "outputs", ())}
    if os.path.abspath(path) in outputs:
        return (f"cannot write {path}: {reason}\n"
                "  fix: give a path in a directory you can write to")
    return f"cannot read {path}: {reason}\n  fix: check the path and its permissions"


def _check_output(args, option, path, suffix, *, plot=False, make_dirs=False):
    """Refuse output ``path`` of ``option`` before any work is done.

    It must not be a directory; its directory must exist (``make_dirs``: missing
    ones are created later, so only a file standing in the way is refused); for a
    ``plot``, matplotlib must write its extension. ``suffix`` is the usual
    extension, for the hint. The path is recorded in ``args.outputs``, for main()
    to tell "cannot write" from "cannot read".
    """
    vars(args).setdefault("outputs", []).append(path)
    if os.path.isdir(path):
        raise InputError(f"{option} {path}: is a directory, not a file",
                         hint=f"name a file in it, e.g. {option} "
                              f"{os.path.join(path, 'out' + suffix)}")
    directory = os.path.dirname(path)
    if make_dirs:
        # the nearest existing ancestor must be a directory, or makedirs fails late
        while directory and not os.path.exists(directory):
            directory = os.path.dirname(directory)
    if directory and os.path.exists(directory) and not os.path.isdir(directory):
        raise InputError(f"{option} {path}: {directory} is a file, not a directory",
                         hint="give a path in a directory")
    if directory and not os.path.isdir(directory):
        raise InputError(f"{option} {path}: directory {directory} does not exist",
                         hint="create the directory first, or give a path in an existing one")
    if plot:
        from matplotlib.figure import Figure
        formats = Figure().canvas.get_supported_filetypes()
        ext = os.path.splitext(path)[1][1:].lower()
        if ext not in formats:
            # no extension: matplotlib would append one, writing another file than named
            what = f"cannot write .{ext} files" if ext else "needs a file extension"
            raise InputError(f"{option} {path}: matplotlib {what}",
                             hint=f"end the file name with {suffix}, or another extension "
                                  "matplotlib writes: "
                                  + ", ".join("." + e for e in sorted(formats)
                                              if "." + e != suffix))


def build_parser():
    """The argparse parser of every subcommand."""
    # --traceback is accepted before and after the subcommand; SUPPRESS keeps the
    # subparser from overwriting a value given before it
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--traceback", action="store_true", default=argparse.SUPPRESS,
                        help="show the full traceback of an error")
    parser = argparse.ArgumentParser(
        prog="benchtwin",
        description="Acausal models of engines and cooling systems, solved with CasADi.")
    parser.add_argument("--traceback", action="store_true",
                        help="show the full traceback of an error")
    from . import __version__
    parser.add_argument("--version", action="version", version=f"benchtwin {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser("simulate", parents=[common], help="run an example; write CSV and PNG",
                       description="Run the example's run(); write table(res) as CSV and "
                                   "the example's plot(res, path) as PNG.")
    p.add_argument("example", help="bundled example name or path to an example .py file")
    p.add_argument("--csv", help="CSV output (default: EXAMPLE.csv)")
    p.add_argument("--plot", help="PNG output (default: EXAMPLE.png)")
    p.add_argument("--t-end", type=float, help="simulation horizon in s (default: the example's)")
    p.add_argument("--param", action="append", default=[], metavar="PATH=VALUE",
                   help="a parameter's value for this run, in its unit (e.g. --param "
                        "radiator.UA=1500); repeat for more")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("examples", parents=[common], help="list the bundled examples",
                       description="List the bundled examples, each with the first line of "
                                   "its docstring; run one with `benchtwin simulate NAME`.")
    p.set_defaults(func=cmd_examples)

    p = sub.add_parser("check", parents=[common], help="structural report of an example",
                       description="Flatten and analyse the example's system; print counts, "
                                   "states, BLT blocks, parameters, inputs and the unit check.")
    p.add_argument("example")
    p.add_argument("--strict", action="store_true",
                   help="exit with status 2 when equations mix dimensions (for a CI job)")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("graph", parents=[common],
                       help="export the equation or component graph, or the equations",
                       description="Write the equation graph (or --graph components) as "
                                   "GraphML, DOT or JSON, or the equations as LaTeX or Markdown.")
    p.add_argument("example")
    p.add_argument("--format", "-f", required=True, choices=sorted(GRAPH_EXT))
    p.add_argument("--graph", choices=("equations", "components"), default="equations",
                   help="which graph (graphml, dot, json): the bipartite equation graph "
                        "(default) or the component connection graph")
    p.add_argument("-o", "--output", help="output file, '-' for standard output "
                                          "(default: EXAMPLE.<ext>)")
    p.set_defaults(func=cmd_graph)

    p = sub.add_parser("steady", parents=[common], help="steady state of an EPANET network",
                       description="Solve an EPANET .inp network at steady state; write JSON.")
    p.add_argument("inp", help="EPANET .inp file")
    p.add_argument("--json", help="JSON output (default: NET.json)")
    p.set_defaults(func=cmd_steady)

    p = sub.add_parser("discover", parents=[common], help="discover missing effects from data",
                       description="Calibrate a system against measured data and rank the "
                                   "candidate effects; write a JSON report and a plot.")
    p.add_argument("system", help="system or example name")
    p.add_argument("data", help="CSV of measurements, time_s column first")
    p.add_argument("--json", help="JSON report (default: DATA_report.json)")
    p.add_argument("--plot", help="PNG report (default: none)")
    p.add_argument("--csv", help="CSV of the measured signals beside the nominal and the "
                                 "final model, per sample (default: none)")
    p.add_argument("--map", action="extend", nargs="+", default=[], metavar="COLUMN=VARIABLE",
                   help="map a data column to a variable path (repeatable)")
    p.set_defaults(func=cmd_discover)
    return parser


# -- simulate ---------------------------------------------------------------------
def cmd_examples(args):
    from .io.examples import example_summaries
    rows = example_summaries()
    width = max(len(name) for name, _ in rows)
    for name, line in rows:
        print(f"{name:<{width}}  {line}")
    print("\nbenchtwin simulate NAME runs one (NAME.csv, NAME.png); benchtwin check NAME "
          "reports its structure")
    return 0


def cmd_simulate(args):
    from .io.examples import example_name, load_example
    from .solver.results import Result
    name = example_name(args.example)
    csv_path = args.csv or f"{name}.csv"
    png_path = args.plot or f"{name}.png"
    # every refusal that needs no simulation comes before it
    if args.t_end is not None and not (math.isfinite(args.t_end) and args.t_end > 0):
        raise InputError(f"--t-end must be a positive finite number of seconds, got {args.t_end}",
                         hint="give the horizon in seconds, e.g. --t-end 10")
    params = _parameter_values(args.param)
    module = load_example(args.example)  # first: a bad EXAMPLE makes no sense of the defaults
    _check_output(args, "--csv", csv_path, ".csv")
    _check_output(args, "--plot", png_path, ".png", plot=True)
    kw = {}
    for option, key, value in (("--t-end", "t_end", args.t_end),
                               ("--param", "params", params or None)):
        if value is None:
            continue
        if not _accepts(module.run, key):
            raise InputError(f"example {name!r}: run() takes no {key}, so {option} cannot be "
                             "used", hint=f"give the example's run() a {key} keyword (or "
                                          f"**kw passed to simulate), or drop {option}")
        kw[key] = value
    own_table = callable(getattr(module, "table", None))
    own_plot = callable(getattr(module, "plot", None))
    res = _call_example(module, args.example, "run", **kw)
    if not isinstance(res, Result) and not (own_table and own_plot):
        # an example of another kind (a discovery, a wear study) tabulates and plots its
        # own result; only a Result can go to the default table and plot
        raise InputError(f"example {args.example!r}: run() returned {type(res).__name__}, "
                         "not a Result",
                         hint="run() returns the Result of benchtwin.simulate(...), or the "
                              "example defines table(result) and plot(result, path) for "
                              "what it returns")
    df = module.table(res) if own_table else res.to_dataframe().reset_index()
    df.to_csv(csv_path, index=False)
    print(f"wrote {csv_path} ({len(df)} rows, {len(df.columns)} columns)")
    import matplotlib
    matplotlib.use("Agg")  # a command line has no display
    if own_plot:
        module.plot(res, png_path)
    else:
        _default_plot(res, png_path)
    print(f"wrote {png_path}")
    wall = res.stats.get("wall_s") if isinstance(res, Result) else None
    if wall is not None:
        print(f"simulated {res.t[0]:g} to {res.t[-1]:g} s in {wall:.3g} s wall time "
              f"({len(res.t)} output points, {res.stats.get('events', 0)} events)")
    return 0


def _parameter_values(items):
    """``--param PATH=VALUE`` options as {path: value}."""
    params = {}
    for item in items:
        path, sep, text = item.partition("=")
        try:
            value = float(text)
        except ValueError:
            value = None
        if not sep or not path.strip() or value is None:
            raise InputError(f"--param {item!r} is not PATH=VALUE with a number",
                             hint="write --param radiator.UA=1500, the value in the "
                                  "parameter's unit")
        params[path.strip()] = value
    return params


def _call_example(module, spec, func, **kw):
    """``module.func(**kw)`` of example ``spec``; an exception that is not a benchtwin
    error becomes an InputError naming the example's line it came through."""
    try:
        return getattr(module, func)(**kw)
    except BenchtwinError:
        raise  # it names the component, variable or file at fault already
    except Exception as exc:  # KeyboardInterrupt is not an Exception: it still stops
        from .io.examples import line_in_file
        path = getattr(module, "__file__", None)
        line = line_in_file(exc, path) if path else None
        where = f" at {_shown_path(path)}:{line}" if line is not None else ""
        text = (_message(exc).strip().splitlines() or [""])[0]  # one line, as the standard
        raise InputError(f"example {spec!r}: {func}() raised {type(exc).__name__}{where}"
                         + (f": {text}" if text else ""),
                         hint=f"fix the example's {func}(); --traceback shows the whole "
                              "traceback") from exc


def _shown_path(path):
    # relative to the working directory when inside it: the path as the user would type it
    rel = os.path.relpath(path)
    return path if rel.startswith(os.pardir) else rel


def _accepts(func, name):
    try:
        params = inspect.signature(func).parameters.values()
    except (TypeError, ValueError):
        return True
    return any(p.name == name or p.kind is p.VAR_KEYWORD for p in params)


def _default_plot(res, path):
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4))
    states = [p for p in res.paths if p.startswith("der(")]
    res.plot(*[s[4:-1] for s in states][:8], ax=ax)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# -- check ------------------------------------------------------------------------
def _structured(spec, module=None):
    """(name, CompiledSystem) of an example: built, flattened, analysed, compiled;
    ``module``: the example, if loaded already."""
    from . import build
    from .components import Component
    from .io.examples import example_name, load_example
    module = module if module is not None else load_example(spec)
    system = _call_example(module, spec, "build")
    if not isinstance(system, Component):
        raise InputError(f"example {spec!r}: build() returned {type(system).__name__}, "
                         "not a Component, so there are no equations to analyse or export",
                         hint="build() returns the system to simulate; an example without "
                              f"one still runs with `benchtwin simulate {spec}`"
                              if callable(getattr(module, "run", None)) else
                              "build() returns the system to simulate")
    return example_name(spec), build(system)


def cmd_check(args):
    from .solver.dimensions import check_units
    _name, csys = _structured(args.example)
    try:
        units = check_units(csys.sdae.flat.root)
    except Exception as exc:  # the structure report stands without it
        if args.traceback:
            raise
        units = _UnitCheckFailed(exc)
    print(check_report(csys.sdae, csys.build_seconds, units))
    if args.strict and not units.consistent:
        print(f"benchtwin check: {len(units.problems)} equations mix dimensions (--strict)"
              if units.problems else "benchtwin check: the unit check failed (--strict)",
              file=sys.stderr)
        return 2
    return 0


class _UnitCheckFailed:
    """What ``check`` prints where the unit check itself failed (a bug in it, not in the
    model): the rest of the report stands."""

    consistent = False
    problems = ()

    def __init__(self, exc):
        self.exc = exc

    def describe(self):
        first = (str(self.exc).strip().splitlines() or [""])[0]
        return (f"units: not checked: the unit check failed ({type(self.exc).__name__}: "
                f"{first}); run with --traceback for details")


def check_report(sdae, seconds=None, units=None):
    """The text ``benchtwin check`` prints for a :class:`StructuredDAE`; ``units``: a
    :class:`~benchtwin.solver.dimensions.UnitReport`; ``seconds``: the build's stage
    times (:attr:`CompiledSystem.build_seconds`), printed last."""
    st = sdae.stats
    sizes = [len(b.equations) for b in sdae.blocks]
    loops = [n for n in sizes if n > 1]
    # as written: a build substituted its classes' definitions before counting
    n_def = st.get("definitions", 0)
    lines = [f"system {sdae.name}: structure",
             f"  equations (flat):          {st.get('equations', len(sdae.flat.equations)) + n_def}",
             f"  variables (flat):          {st.get('variables', len(sdae.flat.variables)) + n_def}",
             f"  definitions substituted:   {n_def}",
             f"  aliases eliminated:        {st.get('aliases', 0)}",
             f"  solved symbolically:       {st.get('solved_symbolically', 0)}",
             f"  states:                    {len(sdae.x)}",
             f"  algebraic:                 {len(sdae.z)}",
             f"  dummy derivatives:         {st.get('dummy_derivatives', 0)}",
             f"  parameters:                {sdae.n_parameters}",
             f"  inputs:                    {len(sdae.u)}",
             f"  events:                    {len(sdae.events)}",
             f"  BLT blocks:                {len(sizes)} ({sizes.count(1)} scalar, "
             f"{len(loops)} algebraic loops; largest {max(sizes, default=0)})"]
    if loops:
        lines.append(f"  loop sizes:                {', '.join(map(str, sorted(loops, reverse=True)))}")
    lines.append(f"  solver:                    {'IDAS (DAE)' if sdae.z else 'CVODES (ODE)'}")
    lines.append("")
    lines.append("states:" if sdae.x else "states: none")
    for path, start in zip(sdae.x_paths, sdae.x_start):
        lines.append(f"  {path} [{sdae.units.get(path, '')}], start {start:g}")
    red = st.get("index_reduction")
    lines.append("")
    if red:
        try:
            from .solver.pantelides import format_report
            lines.extend(format_report(red).splitlines())
        except (ImportError, KeyError, TypeError):  # a report of another shape: print it plainly
            lines.append("index reduction:")
            lines.extend("  " + s for s in _report_lines(red))
    else:
        lines.append("index reduction: none needed (index <= 1)")
    lines.append("")
    params = sdae.parameter_decls
    lines.append("parameters:" if params else "parameters: none")
    for p in params:
        desc = f"  ({p.description})" if p.description else ""
        lines.append(f"  {p.path} = {p.value:g} {p.unit}{desc}")
    discretes = sdae.p_paths[sdae.n_parameters:]
    if discretes:
        lines.append("discrete variables:")
        for path, v in zip(discretes, sdae.p_values[sdae.n_parameters:]):
            lines.append(f"  {path} = {v:g}")
    lines.append("inputs:" if sdae.u_paths else "inputs: none")
    for path, start in zip(sdae.u_paths, sdae.u_start):
        unit = next((i.unit for i in sdae.flat.inputs if i.path == path), "")
        lines.append(f"  {path} [{unit}], default {start:g}")
    # the events as declared (the build's have the solved variables substituted in)
    events = sdae.flat.events
    if events:
        from .components.variables import expression_text
        lines.append("events:")
        way = {1: "rising", -1: "falling", 0: "either way"}
        for ev in events:
            label = f" {ev.label!r}" if ev.label else ""
            text = expression_text(ev.condition)
            text = text if len(text) <= 120 else text[:117] + "..."
            lines.append(f"  {ev.origin}{label}: {text} crosses zero "
                         f"({way.get(ev.direction, ev.direction)})")
    if units is not None:
        lines.append("")
        lines.extend(units.describe().splitlines())
    if seconds:
        lines.append("")
        lines.append(f"build time: {sum(seconds.values()):.3f} s")
        passes = st.get("seconds") or {}
        for stage, s in seconds.items():
            detail = ""
            if stage == "structure" and passes:
                detail = " (" + ", ".join(f"{k.replace('_', ' ')} {v:.3f}"
                                          for k, v in passes.items() if v >= 0.0005) + ")"
            lines.append(f"  {stage + ':':26} {s:.3f} s{detail}")
    return "\n".join(lines)


def _report_lines(report):
    if isinstance(report, str):
        return report.splitlines()
    if isinstance(report, dict):
        out = []
        for k, v in report.items():
            if isinstance(v, (list, tuple)):
                out.append(f"{k}: " + (", ".join(map(str, v)) if v else "none"))
            else:
                out.append(f"{k}: {v}")
        return out
    if isinstance(report, (list, tuple)):
        return [str(x) for x in report]
    return [str(report)]


# -- graph ------------------------------------------------------------------------
def cmd_graph(args):
    from .io.examples import example_name, load_example
    module = load_example(args.example)
    ext = GRAPH_EXT[args.format]
    out = args.output or f"{example_name(args.example)}.{ext}"
    if out != "-":
        _check_output(args, "--output", out, f".{ext}")  # before the build, the slow part
    _name, csys = _structured(args.example, module)
    sdae = csys.sdae
    if args.format in ("latex", "markdown"):
        from .io.latex import latex_document, markdown_document
        text = latex_document(sdae) if args.format == "latex" else markdown_document(sdae)
        _write_text(out, text)
    else:
        from .io.graph import component_graph, equation_graph, write_graph
        g = equation_graph(sdae) if args.graph == "equations" else component_graph(sdae)
        write_graph(g, out, args.format)
        if out != "-":
            print(f"wrote {out} ({args.graph} graph: {g.number_of_nodes()} nodes, "
                  f"{g.number_of_edges()} edges)")
        return 0
    if out != "-":
        # as the document prints them: written, each definition a build substituted included
        n = len(sdae.flat.equations) + len(sdae.flat.definitions)
        print(f"wrote {out} ({args.format}, {n} equations)")
    return 0


def _write_text(path, text):
    if path == "-":
        sys.stdout.write(text)
        return
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(text)


# -- delegated commands -----------------------------------------------------------
def cmd_steady(args):
    if not os.path.isfile(args.inp):
        from .errors import DataFileError
        what = "is a directory, not a network file" if os.path.isdir(args.inp) \
            else "no such network file"
        raise DataFileError(what, path=args.inp, hint="give the path of an EPANET .inp file")
    out = args.json or os.path.splitext(os.path.basename(args.inp))[0] + ".json"
    # steady_json creates missing directories of the output
    _check_output(args, "--json", out, ".json", make_dirs=True)
    from .io.epanet import steady_json  # lazy: wntr and the EPANET reader load only here
    steady_json(args.inp, out)
    print(f"wrote {out}")
    return 0


def cmd_discover(args):
    mapping = {}
    for item in args.map:
        col, sep, var = item.partition("=")
        if not sep or not col.strip() or not var.strip():
            raise InputError(f"--map {item!r} is not COLUMN=VARIABLE",
                             hint="write --map T_out_K=radiator.T")
        mapping[col.strip()] = var.strip()
    stem = os.path.splitext(os.path.basename(args.data))[0]
    json_path = args.json or f"{stem}_report.json"
    _check_output(args, "--json", json_path, ".json")
    if args.plot:
        _check_output(args, "--plot", args.plot, ".png", plot=True)
    if args.csv:
        _check_output(args, "--csv", args.csv, ".csv")
    from .discovery import discover_cli  # lazy: calibration machinery loads only here
    discover_cli(args.system, args.data, json_path, args.plot, mapping, args.csv)
    print("wrote " + ", ".join(p for p in (json_path, args.plot, args.csv) if p))
    return 0


if __name__ == "__main__":
    sys.exit(main())
