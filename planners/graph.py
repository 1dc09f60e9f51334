"""The path graph: paths are edges, path ends and intersections are vertices (paper 3.1b).

Every path is split where it meets another path (crossings, and the contact
points of links), so each edge runs between two vertices. Edges carry their
geometry (``coords``, oriented from vertex ``start``), their length as
``weight``, their ``kind`` (``"contour"``, ``"medial"``, ``"link"``) and an
``edge_id``. A closed ring met by nothing is a self-loop.

Examples
--------
>>> from shapely.geometry import LineString
>>> g = build_graph([LineString([(0, 0), (10, 0)]), LineString([(5, -5), (5, 5)])], ["contour", "contour"])
>>> g.number_of_nodes(), g.number_of_edges(), sorted(round(w, 6) for *_, w in g.edges(data="weight"))
(5, 4, [5.0, 5.0, 5.0, 5.0])
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import networkx as nx
import numpy as np
import shapely
from shapely.geometry import LineString

__all__ = ["arc_lengths", "build_graph", "edge_coords", "graph_lines"]


def arc_lengths(c: np.ndarray) -> np.ndarray:
    """Arc length at each vertex of polyline ``c`` (n, 2), from 0 at its start.

    Examples
    --------
    >>> arc_lengths(np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 5.0]])).tolist()
    [0.0, 5.0, 6.0]
    """
    # (called thousands of times on short pieces: one output array, no concatenation)
    out = np.zeros(max(len(c), 1))
    if len(c) > 1:
        d = c[1:] - c[:-1]
        np.cumsum(np.hypot(d[:, 0], d[:, 1]), out=out[1:])
    return out


def _substring(c: np.ndarray, cum: np.ndarray, a: float, b: float) -> np.ndarray:
    """Vertices of the polyline between arc lengths a <= b (end points interpolated)."""
    i = int(np.searchsorted(cum, a, side="right"))
    j = int(np.searchsorted(cum, b, side="left"))
    ab = (a, b)
    x, y = np.interp(ab, cum, c[:, 0]), np.interp(ab, cum, c[:, 1])
    return np.concatenate([[(x[0], y[0])], c[i:j], [(x[1], y[1])]])


def _dedupe(x: np.ndarray, tol: float) -> np.ndarray:
    """Sorted values with those within tol of their predecessor dropped."""
    x = np.sort(x)
    if len(x) == 0:
        return x
    keep = np.concatenate([[True], np.diff(x) > tol])
    return x[keep]


class _Nodes:
    """Vertices merged within a tolerance (a link's end computed on a ring lands 1e-13 off it)."""

    def __init__(self, tol: float):
        self.tol = tol
        self.cells: dict[tuple[int, int], list[int]] = {}
        self.xy: list[np.ndarray] = []

    def get(self, p: np.ndarray) -> int:
        kx, ky = math.floor(float(p[0]) / self.tol), math.floor(float(p[1]) / self.tol)
        key = (kx, ky)
        cells = self.cells
        for cx in (kx - 1, kx, kx + 1):
            for cy in (ky - 1, ky, ky + 1):
                for n in cells.get((cx, cy), ()):
                    if np.hypot(*(self.xy[n] - p)) <= self.tol:
                        return n
        n = len(self.xy)
        self.xy.append(np.asarray(p, float))
        self.cells.setdefault(key, []).append(n)
        return n


def _contacts(lines: np.ndarray, tol: float) -> list[list[np.ndarray]]:
    """For each line, the points where other lines meet or touch it."""
    out: list[list[np.ndarray]] = [[] for _ in range(len(lines))]
    if len(lines) < 2:
        return out
    tree = shapely.STRtree(lines)
    i, j = tree.query(lines, predicate="dwithin", distance=tol)
    m = i < j
    i, j = i[m], j[m]
    if len(i) == 0:
        return out
    inter = shapely.intersection(lines[i], lines[j])
    hits = ~shapely.is_empty(inter)
    for a, b, g in zip(i[hits], j[hits], inter[hits], strict=True):
        pts = shapely.get_coordinates(shapely.boundary(g)) if g.geom_type.endswith("LineString") else None
        coords = shapely.get_coordinates(g) if pts is None or len(pts) == 0 else pts
        for p in coords:
            out[a].append(p)
            out[b].append(p)
    # Touching within tol but not intersecting in floating point: use nearest points.
    near = ~hits
    if near.any():
        sl = shapely.shortest_line(lines[i[near]], lines[j[near]])
        c = shapely.get_coordinates(sl).reshape(-1, 2, 2)
        for a, b, (pa, pb) in zip(i[near], j[near], c, strict=True):
            out[a].append(pa)
            out[b].append(pb)
    return out


def build_graph(lines: Sequence[LineString], kinds: Sequence[str], *, tol: float | None = None) -> nx.MultiGraph:
    """Build the path graph of a set of paths.

    Parameters
    ----------
    lines : sequence of LineString
        The paths. A closed LineString is a ring. A zero-length LineString is a
        point to visit and becomes an isolated vertex.
    kinds : sequence of str
        The kind of each path.
    tol : float, optional
        Points closer than this are one vertex (default 1e-7 of the extent).

    Returns
    -------
    networkx.MultiGraph
        Nodes have ``xy``; edges have ``weight``, ``coords``, ``start``,
        ``kind`` and ``edge_id``.
    """
    lines = np.asarray(list(lines), dtype=object)
    if len(lines) != len(kinds):
        raise ValueError(f"build_graph: {len(lines)} lines but {len(kinds)} kinds")
    g = nx.MultiGraph()
    if len(lines) == 0:
        return g
    if tol is None:
        b = shapely.total_bounds(lines)
        tol = 1e-7 * max(b[2] - b[0], b[3] - b[1], 1.0)
    nodes = _Nodes(tol)
    contacts = _contacts(lines, tol)
    # where each contact lies along its line, for every line in one call
    counts = np.array([len(p) for p in contacts])
    along = [np.zeros(0)] * len(lines)
    if counts.sum():
        owner = np.repeat(np.arange(len(lines)), counts)
        ok = shapely.get_type_id(lines[owner]) == shapely.GeometryType.LINESTRING
        proj = np.full(len(owner), np.nan)
        pts_all = np.asarray([p for pts in contacts for p in pts], float)
        proj[ok] = shapely.line_locate_point(lines[owner[ok]], shapely.points(pts_all[ok]))
        along = np.split(proj, np.cumsum(counts)[:-1])
    eid = 0
    for line, kind, cut_at in zip(lines, kinds, along, strict=True):
        c = np.asarray(line.coords, float)
        if len(c) == 0:
            continue
        cum = arc_lengths(c)
        L = float(cum[-1])
        if L <= tol:
            n = nodes.get(c[0])
            g.add_node(n, xy=nodes.xy[n])
            continue
        closed = bool(np.hypot(*(c[0] - c[-1])) <= tol)
        cuts = np.clip(np.concatenate([cut_at, [] if closed else [0.0, L]]), 0.0, L)
        cuts[cuts <= tol] = 0.0
        cuts[cuts >= L - tol] = 0.0 if closed else L
        cuts = _dedupe(cuts, tol)
        if closed:
            # the ring's own start is no vertex: the last and first piece are one edge
            if len(cuts) == 0:
                pieces = [c]
            else:
                inner = [_substring(c, cum, a, b) for a, b in zip(cuts[:-1], cuts[1:], strict=True)]
                wrap = _substring(c, cum, cuts[-1], L)
                if cuts[0] > tol:
                    wrap = np.vstack([wrap, _substring(c, cum, 0.0, cuts[0])[1:]])
                pieces = [*inner, wrap]
        else:
            cuts = cuts[(cuts >= 0) & (cuts <= L)]
            pieces = [_substring(c, cum, a, b) for a, b in zip(cuts[:-1], cuts[1:], strict=True) if b - a > tol]
        for pc in pieces:
            u, v = nodes.get(pc[0]), nodes.get(pc[-1])
            for n in (u, v):
                g.add_node(n, xy=nodes.xy[n])
            w = float(arc_lengths(pc)[-1])
            g.add_edge(u, v, weight=w, coords=pc, start=u, kind=kind, edge_id=eid)
            eid += 1
    return g


def edge_coords(g: nx.MultiGraph, u, v, key) -> np.ndarray:
    """Coordinates of edge (u, v, key) oriented from u to v."""
    d = g.edges[u, v, key]
    c = d["coords"]
    return c if d["start"] == u else c[::-1]


def graph_lines(g: nx.MultiGraph, kind: str | None = None) -> list[LineString]:
    """The edges' geometries (optionally of one kind), for plots and checks."""
    return [LineString(d["coords"]) for *_, d in g.edges(data=True) if kind is None or d["kind"] == kind]
