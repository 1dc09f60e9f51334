"""Tour generation: join the graph's components, then a weight-optimal Chinese Postman tour (paper 3.1c).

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

import itertools

import networkx as nx
import numpy as np
import shapely
from shapely.geometry import LineString

from .graph import edge_coords
from .plan import Tour

__all__ = ["component_links", "odd_matching", "postman_tour", "shortcut_edges"]

SWEEP_KINDS = frozenset({"contour", "medial"})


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


def _distance_graph(g: nx.MultiGraph, shortcuts) -> nx.Graph:
    """Simple graph of the cheapest connection between each pair of vertices."""
    h = nx.Graph()
    h.add_nodes_from(g.nodes)
    for u, v, w in g.edges(data="weight"):
        if u != v and (not h.has_edge(u, v) or h[u][v]["weight"] > w):
            h.add_edge(u, v, weight=w)
    for u, v, w in shortcuts or ():
        if not h.has_edge(u, v) or h[u][v]["weight"] > w:
            h.add_edge(u, v, weight=w)
    return h


def _dijkstra_table(g, sources):
    dist, paths = {}, {}
    for s in sources:
        dist[s], paths[s] = nx.single_source_dijkstra(g, s, weight="weight")
    return dist, paths


def _candidate_graph(odd, dist, nearest: int, open_path: bool) -> nx.Graph:
    m = nx.Graph()
    m.add_nodes_from(odd)
    odd_arr = np.asarray(odd, dtype=object)
    for u in odd:
        du = dist[u]
        d = np.array([du.get(v, np.inf) for v in odd])
        order = np.argsort(d, kind="stable")[: nearest + 1]
        for j in order:
            v = odd_arr[j]
            if v != u and np.isfinite(d[j]):
                m.add_edge(u, v, weight=float(d[j]))
    if open_path:
        for u in odd:
            m.add_edge(("end", 0), u, weight=0.0)
            m.add_edge(("end", 1), u, weight=0.0)
    return m


def odd_matching(g: nx.MultiGraph, *, open_path: bool = True, shortcuts=None):
    """Minimum-weight matching of the odd vertices by shortest-path distance.

    With ``open_path`` two odd vertices may stay unmatched: they become the
    start and goal of the tour, chosen so that the duplicated length is least
    (two zero-cost dummy vertices join the matching, each matched to one of them).

    Returns
    -------
    pairs : list of (u, v)
        Matched odd vertices.
    ends : tuple (s, t) or None
        The unmatched pair for an open tour (None for a closed tour).
    paths : dict
        ``paths[u][v]`` the shortest vertex path between matched vertices.
    """
    odd = [v for v, deg in g.degree() if deg % 2]
    if not odd:
        return [], None, {}
    dist, paths = _dijkstra_table(_distance_graph(g, shortcuts), odd)
    # The optimal matching pairs near vertices: offer each odd vertex only its
    # `nearest` closest partners (blossom time grows with the edges), and widen
    # the offer until the matching is perfect.
    nearest = 12
    while True:
        m = _candidate_graph(odd, dist, nearest, open_path)
        matching = nx.min_weight_matching(m, weight="weight")
        if 2 * len(matching) == m.number_of_nodes() or nearest >= len(odd):
            break
        nearest *= 2
    pairs, ends = [], []
    for u, v in matching:
        if isinstance(u, tuple):
            ends.append(v)
        elif isinstance(v, tuple):
            ends.append(u)
        else:
            pairs.append((u, v))
    matched = {x for p in pairs for x in p} | set(ends)
    if matched != set(odd):
        raise RuntimeError("odd-vertex matching is not perfect; the graph is not connected")
    return pairs, (tuple(ends) if ends else None), paths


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
    if g.number_of_edges() == 0:
        raise ValueError("the path graph has no edges: nothing to sweep")
    if not nx.is_connected(g):
        raise ValueError(
            f"the path graph has {nx.number_connected_components(g)} components: join them first "
            "(component_links)"
        )
    pairs, ends, paths = odd_matching(g, open_path=open_path, shortcuts=shortcuts)
    short = {frozenset((u, v)): w for u, v, w in shortcuts or ()}
    h = nx.MultiGraph(g)
    for u, v in pairs:
        route = paths[u][v]
        for a, b in zip(route[:-1], route[1:], strict=True):
            # duplicate the cheapest connection between a and b: a path edge or a shortcut
            key = min(g[a][b], key=lambda k: g[a][b][k]["weight"]) if g.has_edge(a, b) else None
            w_short = short.get(frozenset((a, b)), np.inf)
            if key is not None and g.edges[a, b, key]["weight"] <= w_short:
                h.add_edge(a, b, **{**g.edges[a, b, key], "repeat": True})
            else:
                c = np.array([g.nodes[a]["xy"], g.nodes[b]["xy"]], float)
                h.add_edge(a, b, weight=w_short, coords=c, start=a, kind="link", edge_id=-1, repeat=True)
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
