"""Domain checks before the matching: potential networks need a reference.

A hydraulic network fixes pressure differences only, a circuit voltage
differences only; without a port that sets the level (an expansion tank, a
boundary, a ground) the system is singular, and the matching would blame
some arbitrary equation. Checked here in domain terms: each connected
network of a domain with ``needs_reference`` must contain a reference port of
its own kind.
"""

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ..components.ports import Port
from ..errors import NetworkReferenceError


def check_references(flat):
    """Raise :class:`NetworkReferenceError` for a network with no reference."""
    nodes = {}  # connection set index -> node number
    set_of = {}
    for k, cs in enumerate(flat.sets):
        port = cs.ports[0]
        if isinstance(port, Port) and port.domain.needs_reference:
            nodes[k] = len(nodes)
            for p in cs.ports:
                set_of[id(p)] = k
    if not nodes:
        return
    rows, cols = [], []
    for comp in flat.components:
        circuits = getattr(comp, "circuits", None)
        groups = circuits if circuits else [list(comp.ports)]
        for group in groups:
            ks = [set_of[id(comp.ports[n])] for n in group
                  if n in comp.ports and id(comp.ports[n]) in set_of]
            for a, b in zip(ks, ks[1:]):
                # a part with a circuit and a coolant port joins neither to the other
                if _kind(flat, a) == _kind(flat, b):
                    rows.append(nodes[a])
                    cols.append(nodes[b])
    n = len(nodes)
    graph = coo_matrix((np.ones(len(rows), dtype=np.int8), (rows, cols)), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    members = {}
    for k, node in nodes.items():  # in increasing k: networks ordered by their first set
        members.setdefault(label[node], []).append(k)
    by_kind = {}
    for network in members.values():
        by_kind.setdefault(_kind(flat, network[0]), []).append(network)
    for networks in by_kind.values():
        _check_kind(flat, networks)


def _kind(flat, k):
    """What kind of reference connection set ``k`` needs (a tank's, a ground)."""
    return flat.sets[k].ports[0].domain.reference_name


def _check_kind(flat, networks):
    """Every network of one kind needs its reference; name the first that has none."""
    if any(_has_reference(flat, n) for n in networks):
        for n in networks:
            if not _has_reference(flat, n):
                ports = _ports(flat, n)
                raise NetworkReferenceError(
                    f"floating {ports[0].domain.name} sub-network: "
                    f"{_describe(ports)} is not connected to any {ports[0].domain.reference_name} "
                    f"(the rest of the system has one at {_reference_paths(flat, networks)})",
                    hint=f"connect it to the main circuit, or {ports[0].domain.reference_hint}",
                    ports=[p.path for p in ports])
        return
    n = networks[0]
    ports = _ports(flat, n)
    raise NetworkReferenceError(
        f"the {ports[0].domain.name} network {_describe(ports)} has no "
        f"{ports[0].domain.reference_name}, so its {ports[0].domain.level_name} is undetermined",
        hint=ports[0].domain.reference_hint, ports=[p.path for p in ports])


def _has_reference(flat, network):
    return any(p.reference for k in network for p in flat.sets[k].ports)


def _ports(flat, network):
    return [p for k in network for p in flat.sets[k].ports]


def _reference_paths(flat, networks):
    return ", ".join(p.path for n in networks for k in n for p in flat.sets[k].ports
                     if p.reference)


def _describe(ports):
    comps = sorted({p.owner.label for p in ports})
    shown = ", ".join(comps[:8]) + (f" and {len(comps) - 8} more" if len(comps) > 8 else "")
    return f"of components {{{shown}}}"
