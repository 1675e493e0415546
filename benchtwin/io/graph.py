"""The equation graph and the component graph of a system, as networkx graphs.

* :func:`equation_graph`: bipartite, equations on one side and variables on
  the other, an edge wherever an equation uses a variable; every node
  carries its BLT block (``-1`` for what no block computes: states,
  parameters, inputs, time) and where it came from.
* :func:`component_graph`: components and connection sets as nodes, an edge
  from a component to each set one of its ports is in, and an edge from a
  parent to each child.

Both are written by :func:`write_graph` as GraphML, DOT or JSON (node-link
data). Node and edge attributes are strings and numbers only, so every
format keeps all of them.
"""

import functools
import inspect
import json
import os
import sys

import casadi as ca
import networkx as nx

from ..components.ports import SignalPort
from ..components.variables import (DerivativeOf, Discrete, derivative_symbol, lookup,
                                    symbol_path, time)
from ..solver.blt import blt
from ..solver.incidence import incidence
from ..solver.matching import maximum_matching
from .models import as_model, as_structured

FORMATS = ("graphml", "dot", "json")

#: fill colours of variable roles in DOT output
_ROLE_COLOUR = {"state": "#f4a582", "derivative": "#fddbc7", "algebraic": "#d1e5f0",
                "parameter": "#e0e0e0", "discrete": "#c2a5cf", "input": "#a6dba0",
                "time": "#ffffff"}


# -- the equation graph -----------------------------------------------------------
def equation_graph(sdae):
    """Bipartite graph of the equations of ``sdae`` and the variables they use.

    Parameters
    ----------
    sdae : StructuredDAE (or a Component, CompiledSystem or FlatModel, built first)
        The structured system; its ``equations`` (after alias elimination,
        before symbolic solving) and ``blocks`` are drawn. A build's explicit
        definitions (``V_flow == m_flow / rho``) were substituted before: they are
        counted in the graph attribute ``definitions``, not drawn.

    Returns
    -------
    networkx.Graph
        Equation nodes ``"eq:<i>"`` (``i`` indexes ``sdae.equations``) with
        ``bipartite=0``, ``origin``, ``label``, ``kind``, ``residual`` (text
        of ``0 = residual`` in variable paths), ``equation`` (``lhs = rhs``), ``block``, ``solution`` ('symbolic' or
        'numeric'), ``component``, ``component_class`` and ``source``
        (file:line of the ``equations()`` that wrote it, for component
        equations). Variable nodes (id: the variable's path; inputs
        ``"u:<path>"``) with ``bipartite=1``, ``path``, ``unit``, ``role``
        (state, derivative, algebraic, parameter, discrete, input, time),
        ``block``, ``component`` and ``description``. Edges carry
        ``matched=1`` where the BLT assigns the variable to the equation.
        Graph attributes: ``system``, ``graph_kind`` ('equations'),
        ``blt`` ('structure' or 'recomputed'), counts.
    """
    sdae = as_structured(sdae, "equation_graph")
    eqs = list(sdae.equations)
    res = [e.residual for e in eqs]
    unknowns, blocks, blt_source = _blocks_of(sdae, res)

    nodes, node_syms = [], []  # variable nodes in a fixed order, and their symbols
    unk_block, matched = {}, set()
    for k, b in enumerate(blocks):
        for i, j in zip(b.equations, b.unknowns):
            unk_block[j] = k
            matched.add((i, j))
    z_h = {s.element_hash() for s in sdae.z}
    for j, s in enumerate(unknowns):
        attrs = _variable_attrs(s)
        attrs["block"] = unk_block.get(j, -1)
        attrs["solution"] = "numeric" if s.element_hash() in z_h else "symbolic"
        nodes.append((attrs["path"], attrs))
        node_syms.append(s)
    for s in sdae.x:
        attrs = _variable_attrs(s)
        attrs.update(role="state", block=-1, solution="integrated")
        nodes.append((attrs["path"], attrs))
        node_syms.append(s)
    for k, (s, path) in enumerate(zip(sdae.p, sdae.p_paths)):
        attrs = _variable_attrs(s)
        attrs.update(path=path, block=-1, solution="given",
                     role="parameter" if k < sdae.n_parameters else "discrete",
                     value=float(sdae.p_values[k]))
        nodes.append((path, attrs))
        node_syms.append(s)
    flat_inputs = {i.path: i for i in (sdae.flat.inputs if sdae.flat is not None else [])}
    for s, path, start in zip(sdae.u, sdae.u_paths, sdae.u_start):
        inp = flat_inputs.get(path)
        attrs = {"path": path, "unit": getattr(inp, "unit", "1"), "role": "input",
                 "block": -1, "solution": "given", "start": float(start),
                 "component": path.rsplit(".", 1)[0] if "." in path else "",
                 "description": "external input"}
        nodes.append(("u:" + path, attrs))
        node_syms.append(s)
    uses_time = bool(res) and ca.depends_on(ca.vertcat(*res), time)
    if uses_time:
        nodes.append(("time", {"path": "time", "unit": "s", "role": "time", "block": -1,
                               "solution": "given", "component": "",
                               "description": "independent variable"}))
        node_syms.append(time)

    g = nx.Graph()
    g.graph.update(system=sdae.name, graph_kind="equations", blt=blt_source,
                   n_equations=len(eqs), n_unknowns=len(unknowns), n_states=len(sdae.x),
                   n_blocks=len(blocks), aliases=int(sdae.stats.get("aliases", 0)),
                   definitions=int(sdae.stats.get("definitions", 0)),
                   solved_symbolically=int(sdae.stats.get("solved_symbolically", 0)))
    eq_block = {i: k for k, b in enumerate(blocks) for i in b.equations}
    alg_ids = {id(e) for e in sdae.alg_origins}
    comps = _components_by_label(sdae.flat)
    for i, e in enumerate(eqs):
        attrs = {"bipartite": 0, "node_type": "equation", "index": i, "origin": e.origin,
                 "label": e.label or "", "kind": e.kind, **_equation_text(e.residual),
                 "block": eq_block.get(i, -1),
                 "solution": "numeric" if id(e) in alg_ids else "symbolic"}
        attrs.update(_provenance(e, comps, sdae.flat))
        g.add_node(f"eq:{i}", **attrs)
    for nid, attrs in nodes:
        g.add_node(nid, bipartite=1, node_type="variable", **attrs)
    ids = [nid for nid, _ in nodes]
    n_unk = len(unknowns)
    for i, row in enumerate(incidence(res, node_syms)):
        for j in row:
            g.add_edge(f"eq:{i}", ids[j], matched=int(j < n_unk and (i, j) in matched))
    return g


def _equation_text(residual):
    """``residual`` and ``equation`` (lhs = rhs) as text in variable paths."""
    from .latex import equation_text, to_text
    return {"residual": to_text(residual), "equation": equation_text(residual)}


def block_unknowns(sdae):
    """The unknowns ``sdae.blocks`` index: ``der(states)`` first, then algebraics.

    :func:`~benchtwin.solver.structure.structure` matches equations to
    ``[der(x) for x in states] + [algebraic variables in flat order]``; this
    rebuilds that list (or uses ``sdae.unknowns`` where the structure keeps
    it).

    Returns
    -------
    list of SX
    """
    kept = getattr(sdae, "unknowns", None)
    if kept:
        return list(kept)
    res = [e.residual for e in sdae.equations]
    out = [derivative_symbol(lookup(s)) for s in sdae.x]
    taken = {s.element_hash() for s in out} | {s.element_hash() for s in sdae.x}
    given = {s.element_hash() for s in list(sdae.p) + list(sdae.u)} | {time.element_hash()}
    used = {s.element_hash(): s for s in ca.symvar(ca.vertcat(*res))} if res else {}
    for v in (sdae.flat.variables if sdae.flat is not None else []):
        h = v.sym.element_hash()
        if h in used and h not in taken:
            out.append(v.sym)
            taken.add(h)
    extra = [s for h, s in used.items() if h not in taken and h not in given]
    extra.sort(key=symbol_path)  # derivatives introduced by index reduction
    return out + extra


def _blocks_of(sdae, res):
    """Unknowns and BLT blocks; the structure's own blocks where they fit."""
    unknowns = block_unknowns(sdae)
    rows = incidence(res, unknowns)
    if sdae.blocks and _blocks_fit(rows, sdae.blocks, len(unknowns)):
        return unknowns, list(sdae.blocks), "structure"
    matching = maximum_matching(rows, len(unknowns))
    if len(matching) != len(res) or len(res) != len(unknowns):
        return unknowns, [], "none"
    return unknowns, blt(rows, matching), "recomputed"


def _blocks_fit(rows, blocks, n):
    """True if ``blocks`` are a valid BLT order of ``rows`` over ``n`` unknowns."""
    done = set()
    eqs = set()
    for b in blocks:
        if len(b.equations) != len(b.unknowns) or any(j >= n for j in b.unknowns):
            return False
        here = done | set(b.unknowns)
        for i, j in zip(b.equations, b.unknowns):
            if i >= len(rows) or j not in rows[i] or not set(rows[i]) <= here:
                return False
        done = here
        eqs.update(b.equations)
    return len(done) == n and len(eqs) == len(rows)


def _variable_attrs(sym):
    decl = lookup(sym)
    path = symbol_path(sym, decl)
    if isinstance(decl, DerivativeOf):
        base = decl.of
        unit = base.unit + ("/s" if decl.order == 1 else f"/s{decl.order}")
        return {"path": path, "unit": unit, "role": "derivative", "start": 0.0,
                "component": _owner_label(base), "order": decl.order,
                "description": f"time derivative of {base.path or base.name}"}
    if decl is None:
        return {"path": path, "unit": "1", "role": "algebraic", "component": "",
                "description": ""}
    role = "discrete" if isinstance(decl, Discrete) else "algebraic"
    attrs = {"path": path, "unit": decl.unit, "role": role,
             "component": _owner_label(decl), "description": decl.description or ""}
    if hasattr(decl, "start"):
        attrs["start"] = float(decl.start)
    if hasattr(decl, "value"):
        attrs["value"] = float(decl.value)
    return attrs


def _owner_label(decl):
    owner = getattr(decl, "owner", None)
    return getattr(owner, "label", "") if owner is not None else ""


def _components_by_label(flat):
    return {c.label: c for c in (flat.components if flat is not None else [])}


def _provenance(e, comps, flat):
    """Component, class and source line of the code that wrote equation ``e``."""
    origin = e.origin
    if e.kind == "derived" and origin.startswith("d") and " " in origin:
        origin = origin.split(" ", 1)[1]  # 'd/dt wall' (index reduction) -> 'wall'
    comp = comps.get(origin)
    if comp is None and flat is not None:
        # an unconnected port's default equation is named by the port's path
        for cs in flat.sets:
            if len(cs.ports) == 1 and cs.ports[0].path == origin:
                comp = cs.ports[0].owner
                break
    if comp is None:
        return {"component": "", "component_class": "", "source": ""}
    return {"component": comp.label, "component_class": type(comp).__name__,
            "source": _source_of(type(comp)) if e.kind in ("component", "derived") else ""}


@functools.lru_cache(maxsize=None)
def _source_of(cls):
    """``file:line`` of the ``equations()`` method ``cls`` uses."""
    func = getattr(cls, "equations", None)
    try:
        path = inspect.getsourcefile(func)
        line = inspect.getsourcelines(func)[1]
    except (TypeError, OSError):
        return ""
    return f"{_short_path(path)}:{line}"


def _short_path(path):
    """Path relative to the benchtwin checkout if inside it, else as given."""
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    path = os.path.abspath(path)
    return os.path.relpath(path, root) if path.startswith(root + os.sep) else path


# -- the component graph ----------------------------------------------------------
def component_graph(model):
    """Graph of components and the connection sets joining their ports.

    Parameters
    ----------
    model : Component, CompiledSystem, FlatModel or StructuredDAE

    Returns
    -------
    networkx.Graph
        Component nodes (id: the component's path, the root by its name)
        with ``node_type='component'``, ``class``, ``module``, ``path``,
        ``parent`` and declaration counts; connection-set nodes (id:
        ``connect(port, ...)``) with ``node_type='connection'``, ``domain``
        ('signal' for causal signals), ``ports`` (comma-separated paths),
        ``n_ports`` and ``open``. Edges ``edge_type='port'`` join a component
        to a set, naming the ``ports``; edges ``edge_type='contains'`` join
        a parent to a child.
    """
    model = as_model(model, "component_graph")
    flat = getattr(model, "flat", None) or model
    g = nx.Graph()
    g.graph.update(system=flat.name, graph_kind="components",
                   n_components=len(flat.components), n_connection_sets=len(flat.sets))
    for c in flat.components:
        g.add_node(c.label, node_type="component", path=c.path, name=c.name,
                   **{"class": type(c).__name__, "module": type(c).__module__},
                   parent=c.parent.label if c.parent is not None else "",
                   n_parameters=len(c.parameters), n_variables=len(c.variables),
                   n_ports=len(c.ports), n_equations=_n_equations(c))
    for c in flat.components:
        if c.parent is not None:
            g.add_edge(c.parent.label, c.label, edge_type="contains", ports="")
    for cs in flat.sets:
        sid = "connect(" + ", ".join(p.path for p in cs.ports) + ")"
        first = cs.ports[0]
        domain = "signal" if isinstance(first, SignalPort) else first.domain.name
        g.add_node(sid, node_type="connection", domain=domain, n_ports=len(cs.ports),
                   ports=", ".join(p.path for p in cs.ports), open=int(cs.open))
        for p in cs.ports:
            owner = p.owner.label
            if g.has_edge(owner, sid):
                g.edges[owner, sid]["ports"] += ", " + p.name
            else:
                g.add_edge(owner, sid, edge_type="port", ports=p.name, domain=domain)
    return g


def _n_equations(comp):
    from ..solver.flatten import component_equations
    return len(component_equations(comp))


# -- writers ----------------------------------------------------------------------
def to_json(graph):
    """Node-link data of ``graph`` as a JSON-ready dict.

    Every equation node also gets a ``provenance`` object (origin, kind,
    label, component, class and source line), so a reader needs no other
    file to trace an equation back to the code that wrote it.
    """
    try:
        data = nx.node_link_data(graph, edges="edges")
    except TypeError:  # networkx < 3.4 names the key 'link'
        data = nx.node_link_data(graph, link="edges")
    for node in data["nodes"]:
        if node.get("node_type") == "equation":
            node["provenance"] = {k: node.get(k, "") for k in
                                  ("origin", "kind", "label", "component",
                                   "component_class", "source")}
    from .. import __version__
    data["graph"] = dict(data.get("graph", {}), benchtwin_version=__version__)
    return data


def to_dot(graph):
    """Graphviz DOT text of ``graph``: every attribute kept, roles coloured.

    Equations are boxes, variables ellipses filled by role, connection sets
    small diamonds; the display ``label`` is built from the node, and data
    keys that Graphviz reads itself (``label``, ``class``...) are kept as
    ``bt_label``, ``bt_class``.
    """
    directed = graph.is_directed()
    edge_op = "->" if directed else "--"
    lines = [f"{'digraph' if directed else 'graph'} {_dot_id(graph.graph.get('system', 'G'))} {{"]
    gattrs = {k: v for k, v in graph.graph.items() if isinstance(v, (str, int, float))}
    gattrs.setdefault("overlap", "false")
    lines.append(f"  graph [{_dot_attrs(gattrs)}];")
    lines.append('  node [fontname="Helvetica", fontsize=10];')
    for n, attrs in graph.nodes(data=True):
        lines.append(f"  {_dot_id(n)} [{_dot_attrs(_dot_node_style(n, attrs))}];")
    for a, b, attrs in graph.edges(data=True):
        style = dict(attrs)
        if attrs.get("matched"):
            style["penwidth"] = 2.0
        if attrs.get("edge_type") == "contains":
            style["style"] = "dashed"
        tail = f" [{_dot_attrs(style)}]" if style else ""
        lines.append(f"  {_dot_id(a)} {edge_op} {_dot_id(b)}{tail};")
    lines.append("}")
    return "\n".join(lines) + "\n"


#: Graphviz attributes that node data must not set by accident (``class`` becomes the
#: SVG class, ``label`` the text drawn): such data keys are written as ``bt_<key>``
_DOT_RESERVED = {"class", "label", "id", "style", "shape", "color", "width", "height",
                 "group", "comment", "tooltip", "URL", "href", "pos", "rank", "fontsize"}


def _dot_node_style(n, attrs):
    out = {(f"bt_{k}" if k in _DOT_RESERVED else k): v for k, v in attrs.items()}
    kind = attrs.get("node_type")
    if kind == "equation":
        head = attrs.get("origin", "")
        if attrs.get("label"):
            head += f" ({attrs['label']})"
        out.update(shape="box", label=f"{head}\n{attrs.get('equation', '')}")
    elif kind == "variable":
        out.update(shape="ellipse", style="filled", label=attrs.get("path", str(n)),
                   fillcolor=_ROLE_COLOUR.get(attrs.get("role"), "#ffffff"))
    elif kind == "connection":
        out.update(shape="diamond", label=attrs.get("domain", ""), fontsize=8)
    elif kind == "component":
        out.update(shape="box", style="rounded", label=f"{n}\n{attrs.get('class', '')}")
    return out


def _dot_id(x):
    s = str(x).replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{s}"'


def _dot_attrs(attrs):
    parts = []
    for k, v in attrs.items():
        val = repr(v) if isinstance(v, float) else v
        parts.append(f"{k}={_dot_id(val)}")
    return ", ".join(parts)


def write_graph(graph, path, fmt):
    """Write ``graph`` to ``path`` ('-' for standard output) as ``fmt``.

    Parameters
    ----------
    graph : networkx.Graph
        From :func:`equation_graph` or :func:`component_graph`.
    path : str or path-like
    fmt : {'graphml', 'dot', 'json'}
    """
    if fmt not in FORMATS:
        from ..errors import InputError
        raise InputError(f"unknown graph format {fmt!r}", hint=f"use one of {', '.join(FORMATS)}")
    if fmt == "graphml":
        if str(path) == "-":
            nx.write_graphml(graph, sys.stdout.buffer)
        else:
            nx.write_graphml(graph, path)
        return
    text = to_dot(graph) if fmt == "dot" else json.dumps(to_json(graph), indent=1) + "\n"
    if str(path) == "-":
        sys.stdout.write(text)
    else:
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(text)
