"""Tour generation: join the graph's components, then a weight-optimal Chinese Postman tour (3.1c).

1. :func:`component_links` joins the connected components of the path graph
   with links of minimum total length (a minimum spanning tree over the
   components, each link the shortest line between two components) that stay
   inside the free space; a straight line that would cross an obstacle is
   replaced by the shortest path around it.
2. :func:`postman_tour` makes every vertex even by duplicating the shortest
   paths of a minimum-weight matching of the odd vertices, leaving the best
   pair unmatched to be the start and goal of an open tour (Edmonds & Johnson,
   1973). ``nx.eulerize`` minimises the number of added edges, not their
   length, so it is not used.

Examples
--------
>>> from shapely.geometry import LineString
>>> from planners.graph import build_graph
>>> g = build_graph([LineString([(0, 0), (4, 0)]), LineString([(4, 0), (4, 3)]),
...                  LineString([(4, 0), (8, 0)])], ["contour"] * 3)
>>> tour = postman_tour(g)
>>> round(tour.length, 6)  # one spur walked twice: 4 + 8 - 4 ... = 4 + 3 + 3 + 4
14.0
"""

from __future__ import annotations

import heapq

import networkx as nx
import numpy as np
import shapely
from shapely.geometry import LineString

from .blossom import min_weight_matching
from .graph import edge_coords
from .plan import Tour

__all__ = ["component_links", "euler_tour", "eulerian_multigraph", "odd_matching", "postman_length_estimate",
           "postman_tour", "shortcut_edges"]

SWEEP_KINDS = frozenset({"contour", "medial"})

# Dummy matching vertices for an open tour. Path-graph vertices are ints >= 0;
# ints keep the matching's tie-breaking independent of string hash seeds.
_END = (-1, -2)


def _component_geoms(g: nx.MultiGraph):
    comps = [sorted(c) for c in nx.connected_components(g)]
    geoms = []
    for comp in comps:
        sub = g.subgraph(comp)
        lines = [d["coords"] for *_, d in sub.edges(data=True)]
        if lines:
            geoms.append(shapely.MultiLineString([LineString(c) for c in lines]))
        else:
            geoms.append(shapely.points(g.nodes[comp[0]]["xy"]))
    return comps, np.asarray(geoms, dtype=object)


def component_links(g: nx.MultiGraph, free, *, router=None, tol: float = 1e-7) -> list[LineString]:
    """Links of minimum total length that join the components of ``g`` into one.

    Parameters
    ----------
    g : networkx.MultiGraph
        The path graph (see :func:`planners.graph.build_graph`).
    free : Polygon or MultiPolygon
        The free space; every link lies in it.
    router : FreeSpaceRouter, optional
        Used for a link whose straight line leaves the free space.
    tol : float
        Containment tolerance, relative to the map size.

    Returns
    -------
    list of LineString
        ``n_components - 1`` links (or fewer if some components lie in
        separate parts of the free space, which no link can join).
    """
    comps, geoms = _component_geoms(g)
    n = len(comps)
    if n <= 1:
        return []
    b = shapely.total_bounds(geoms)
    scale = max(b[2] - b[0], b[3] - b[1], 1.0)
    free_tol = shapely.buffer(free, tol * scale, quad_segs=2)
    shapely.prepare(free_tol)
    tree = shapely.STRtree(geoms)
    # Candidate pairs: components within a growing distance until the candidate graph connects.
    d = float(np.median(np.sqrt(shapely.area(shapely.envelope(geoms)) + 1e-12))) * 0.5 + 1e-9
    while True:
        i, j = tree.query(geoms, predicate="dwithin", distance=d)
        m = i < j
        i, j = i[m], j[m]
        cand = nx.Graph()
        cand.add_nodes_from(range(n))
        cand.add_edges_from(zip(i.tolist(), j.tolist(), strict=True))
        if nx.is_connected(cand) or d > 4 * scale:
            break
        d *= 2.0
    dist = shapely.distance(geoms[i], geoms[j])
    order = np.argsort(dist, kind="stable")
    uf = nx.utils.UnionFind(range(n))
    links: list[LineString] = []
    for e in order:
        a, c = int(i[e]), int(j[e])
        if uf[a] == uf[c]:
            continue
        line = shapely.shortest_line(geoms[a], geoms[c])
        if not free_tol.covers(line):
            if router is None:
                continue
            p, q = np.asarray(line.coords)
            try:
                line = router.path(p, q)
            except ValueError:
                continue  # different parts of the free space
        links.append(line)
        uf.union(a, c)
    return links


def shortcut_edges(g: nx.MultiGraph, free, *, reach: float, tol: float = 1e-7) -> list[tuple]:
    """Straight moves between nearby odd vertices that stay in the free space.

    They are optional (rural postman): the matching may use them to pair odd
    vertices, so a dead end is left by the nearest way out instead of walking
    back along its own path, but no tour has to drive them.

    Returns
    -------
    list of (u, v, length)
    """
    odd = [v for v, deg in g.degree() if deg % 2]
    if len(odd) < 2:
        return []
    xy = np.array([g.nodes[v]["xy"] for v in odd])
    d = np.hypot(xy[:, None, 0] - xy[None, :, 0], xy[:, None, 1] - xy[None, :, 1])
    i, j = np.nonzero(np.triu(d <= reach, 1))
    if len(i) == 0:
        return []
    lines = shapely.linestrings(np.stack([xy[i], xy[j]], axis=1))
    b = shapely.bounds(free)
    free_tol = shapely.buffer(free, tol * max(b[2] - b[0], b[3] - b[1], 1.0), quad_segs=2)
    shapely.prepare(free_tol)
    ok = shapely.covers(free_tol, lines)
    return [(odd[a], odd[c], float(d[a, c])) for a, c in zip(i[ok], j[ok], strict=True)]


def _cheapest_links(g: nx.MultiGraph, shortcuts) -> dict:
    """Cheapest connection from each vertex to each neighbour (path edges and shortcuts)."""
    adj: dict = {n: {} for n in g.nodes}
    for u, v, w in g.edges(data="weight"):
        if u != v and w < adj[u].get(v, np.inf):
            adj[u][v] = adj[v][u] = w
    for u, v, w in shortcuts or ():
        if w < adj[u].get(v, np.inf):
            adj[u][v] = adj[v][u] = w
    return adj


def _nearest_odd(adj: dict, source, odd: set, want: int):
    """Dijkstra from ``source`` until ``want`` other odd vertices are settled.

    Returns ``(found, pred)``: distances to the odd vertices found, and the
    predecessor map to rebuild their shortest paths.
    """
    dist = {source: 0.0}
    pred = {source: None}
    done = set()
    found = {}
    heap = [(0.0, 0, source)]
    tick = 1
    while heap and len(found) < want:
        d, _, u = heapq.heappop(heap)
        if u in done:
            continue
        done.add(u)
        if u != source and u in odd:
            found[u] = d
        for v, w in adj[u].items():
            nd = d + w
            if nd < dist.get(v, np.inf):
                dist[v] = nd
                pred[v] = u
                heapq.heappush(heap, (nd, tick, v))
                tick += 1
    return found, pred


def _route(pred: dict, target) -> list:
    out = [target]
    while pred[out[-1]] is not None:
        out.append(pred[out[-1]])
    return out[::-1]


def _match(odd: list, near: dict, open_path: bool):
    m = nx.Graph()
    m.add_nodes_from(odd)
    for u in odd:
        for v, d in near[u][0].items():
            if not m.has_edge(u, v) or m[u][v]["weight"] > d:
                m.add_edge(u, v, weight=d)
    if open_path:
        for u in odd:
            m.add_edge(_END[0], u, weight=0.0)
            m.add_edge(_END[1], u, weight=0.0)
    return m, min_weight_matching(m)


def postman_length_estimate(g: nx.MultiGraph, *, shortcuts=None, nearest: int = 6) -> float:
    """Tour length with a greedy instead of an optimal matching: a quick upper bound
    to rank candidate graphs before the exact (slower) tour of the best one."""
    total = float(sum(w for *_, w in g.edges(data="weight")))
    odd = [v for v, deg in g.degree() if deg % 2]
    if not odd:
        return total
    adj = _cheapest_links(g, shortcuts)
    odd_set = set(odd)
    cand = []
    for u in odd:
        for v, d in _nearest_odd(adj, u, odd_set, min(nearest, len(odd) - 1))[0].items():
            cand.append((d, u, v))
    cand.sort(key=lambda t: t[0])
    used: set = set()
    added = []
    for d, u, v in cand:
        if u not in used and v not in used:
            used.update((u, v))
            added.append(d)
    # unmatched leftovers pay a rough long way round; an open tour skips its longest pair
    added.extend([max(added, default=0.0)] * ((len(odd) - len(used)) // 2))
    return total + sum(added) - max(added, default=0.0)


def odd_matching(g: nx.MultiGraph, *, open_path: bool = True, shortcuts=None, nearest: int = 12):
    """Minimum-weight matching of the odd vertices by shortest-path distance.

    With ``open_path`` two odd vertices may stay unmatched: they become the
    start and goal of the tour, chosen so that the duplicated length is least
    (two zero-cost dummy vertices join the matching, each matched to one of them).

    An optimal matching pairs near vertices, so each odd vertex is offered its
    ``nearest`` closest odd vertices only (the blossom algorithm's time grows
    with the edges); the offer widens until the matching is perfect. With
    ``nearest >= number of odd vertices`` the matching is exact.

    Returns
    -------
    pairs : list of (u, v)
        Matched odd vertices.
    ends : tuple (s, t) or None
        The unmatched pair for an open tour (None for a closed tour).
    routes : dict
        ``routes[(u, v)]`` the shortest vertex path from u to v of each pair.
    """
    odd = [v for v, deg in g.degree() if deg % 2]
    if not odd:
        return [], None, {}
    adj = _cheapest_links(g, shortcuts)
    odd_set = set(odd)
    want = max(1, min(nearest, len(odd) - 1))
    while True:
        near = {u: _nearest_odd(adj, u, odd_set, want) for u in odd}
        m, matching = _match(odd, near, open_path)
        if 2 * len(matching) == m.number_of_nodes() or want >= len(odd) - 1:
            break
        want = min(2 * want, len(odd) - 1)
    pairs, ends, routes = [], [], {}
    for u, v in matching:
        if u in _END:
            ends.append(v)
        elif v in _END:
            ends.append(u)
        else:
            pairs.append((u, v))
            if v in near[u][0]:
                routes[(u, v)] = _route(near[u][1], v)
            else:
                routes[(u, v)] = _route(near[v][1], u)[::-1]
    matched = {x for p in pairs for x in p} | set(ends)
    if matched != odd_set:
        raise RuntimeError("odd-vertex matching is not perfect; the graph is not connected")
    return pairs, (tuple(ends) if ends else None), routes


def eulerian_multigraph(g: nx.MultiGraph, *, open_path: bool = True, shortcuts=None):
    """The path graph with the matching's duplicates added: every vertex even but the tour's ends.

    Parameters
    ----------
    g : networkx.MultiGraph
        A connected path graph.
    open_path : bool
        Leave the best pair of odd vertices unmatched (the paper's start and goal).
    shortcuts : list of (u, v, length), optional
        Optional straight moves the duplicated paths may use (see :func:`shortcut_edges`).

    Returns
    -------
    h : networkx.MultiGraph
        Duplicated edges carry ``repeat=True``; a shortcut becomes a ``"link"`` edge.
    ends : tuple (s, t) or None
        The open tour's start and goal.

    Raises
    ------
    ValueError
        If the graph is empty or not connected.

    Examples
    --------
    >>> from planners.graph import build_graph
    >>> g = build_graph([LineString([(0, 0), (4, 0)]), LineString([(4, 0), (4, 3)]),
    ...                  LineString([(4, 0), (8, 0)])], ["contour"] * 3)
    >>> h, ends = eulerian_multigraph(g)
    >>> h.number_of_edges(), sorted(h.degree(e) for e in ends)
    (4, [1, 1])
    """
    if g.number_of_edges() == 0:
        raise ValueError("the path graph has no edges: nothing to sweep")
    if not nx.is_connected(g):
        raise ValueError(
            f"the path graph has {nx.number_connected_components(g)} components: join them first "
            "(component_links)"
        )
    pairs, ends, routes = odd_matching(g, open_path=open_path, shortcuts=shortcuts)
    short = {frozenset((u, v)): w for u, v, w in shortcuts or ()}
    h = nx.MultiGraph(g)
    for u, v in pairs:
        route = routes[(u, v)]
        for a, b in zip(route[:-1], route[1:], strict=True):
            # duplicate the cheapest connection between a and b: a path edge or a shortcut
            key = min(g[a][b], key=lambda k: g[a][b][k]["weight"]) if g.has_edge(a, b) else None
            w_short = short.get(frozenset((a, b)), np.inf)
            if key is not None and g.edges[a, b, key]["weight"] <= w_short:
                h.add_edge(a, b, **{**g.edges[a, b, key], "repeat": True})
            else:
                c = np.array([g.nodes[a]["xy"], g.nodes[b]["xy"]], float)
                h.add_edge(a, b, weight=w_short, coords=c, start=a, kind="link", edge_id=-1,
                           repeat=True)
    return h, ends


def euler_tour(h: nx.MultiGraph, ends=None, *, start=None) -> Tour:
    """Walk an Eulerian multigraph (see :func:`eulerian_multigraph`) into a Tour.

    An open walk runs from ``ends[0]`` to ``ends[1]``; a closed one starts at
    ``start`` (default: the smallest vertex).

    Examples
    --------
    >>> from planners.graph import build_graph
    >>> g = build_graph([LineString([(0, 0), (4, 0)]), LineString([(4, 0), (4, 3)])], ["contour"] * 2)
    >>> euler_tour(*eulerian_multigraph(g)).length
    7.0
    """
    if ends is not None:
        source = ends[0]
    elif start is not None and start in h:
        source = start
    else:
        source = min(h.nodes)
    walk = list(nx.eulerian_path(h, source=source, keys=True)) if ends else list(
        nx.eulerian_circuit(h, source=source, keys=True)
    )
    return _walk_to_tour(h, walk)


def postman_tour(g: nx.MultiGraph, *, start=None, open_path: bool = True, shortcuts=None) -> Tour:
    """Weight-optimal Chinese Postman tour of a connected path graph.

    Parameters
    ----------
    g : networkx.MultiGraph
        A connected path graph; edges of kind ``contour``/``medial`` sweep.
    start : node, optional
        Start vertex for a closed tour (ignored when the tour is open and
        its ends are fixed by the matching).
    open_path : bool
        Leave the best pair of odd vertices unmatched (the paper's start and goal).
    shortcuts : list of (u, v, length), optional
        Optional straight moves the duplicated paths may use (see :func:`shortcut_edges`).

    Returns
    -------
    Tour
        Sweeping flags mark each sweep edge's first traversal.

    Raises
    ------
    ValueError
        If the graph is empty or not connected.
    """
    h, ends = eulerian_multigraph(g, open_path=open_path, shortcuts=shortcuts)
    return euler_tour(h, ends, start=start)


def _walk_to_tour(h: nx.MultiGraph, walk) -> Tour:
    chunks, sweeping, eids = [], [], []
    seen: set[int] = set()
    for u, v, k in walk:
        c = edge_coords(h, u, v, k)
        d = h.edges[u, v, k]
        first = d["edge_id"] not in seen
        seen.add(d["edge_id"])
        sweeps = first and d["kind"] in SWEEP_KINDS
        seg = c if not chunks else c[1:]
        chunks.append(seg)
        n = len(c) - 1
        sweeping.append(np.full(n, sweeps))
        eids.append(np.full(n, d["edge_id"] if d["kind"] in SWEEP_KINDS else -1))
    coords = np.vstack(chunks)
    return Tour(coords, np.concatenate(sweeping), np.concatenate(eids))
