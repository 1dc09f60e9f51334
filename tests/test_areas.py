"""Built-in maps, file loading and validation of work areas."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
import shapely
from shapely.geometry import Polygon, box, mapping

from areas import DEFAULT_MAP, builtin_map, load_area, map_names, read_area_file, validate_area


def test_names_and_default():
    names = map_names()
    assert DEFAULT_MAP == "kurabayashi1996"
    for n in ("kurabayashi1996", "cross", "l_room", "office", "pillar_hall", "warehouse"):
        assert n in names


@pytest.mark.parametrize("name", map_names())
def test_builtin_valid(name):
    a = builtin_map(name)
    assert isinstance(a, Polygon) and a.is_valid and a.area > 0
    assert a.exterior.is_ccw
    # same object twice
    assert builtin_map(name).equals_exact(a, 0.0)


def test_kurabayashi_geometry():
    a = builtin_map("kurabayashi1996")
    assert a.bounds == (0.0, 0.0, 200.0, 200.0)
    tri = Polygon([(62, 118), (98, 118), (80, 148)])
    sq = box(106, 62, 136, 92)
    assert a.area == pytest.approx(200 * 200 - tri.area - sq.area)
    holes = sorted(Polygon(h).area for h in a.interiors)
    assert holes == pytest.approx(sorted([tri.area, sq.area]))


def test_cross_is_five_squares():
    assert builtin_map("cross").area == pytest.approx(5 * 60 * 60)


def test_warehouse_has_30_shelves():
    a = builtin_map("warehouse")
    assert len(a.interiors) == 30 and a.bounds == (0.0, 0.0, 1200.0, 800.0)


def test_unknown_name_lists_names():
    with pytest.raises(ValueError, match="kurabayashi1996"):
        builtin_map("nope")
    with pytest.raises(ValueError, match="unknown map"):
        load_area("nope")


def test_wkt_and_geojson_files(tmp_path):
    a = builtin_map("kurabayashi1996")
    w = tmp_path / "a.wkt"
    w.write_text(a.wkt)
    assert load_area(str(w)).equals(a)
    assert load_area(w).equals(a)
    g = tmp_path / "a.geojson"
    g.write_text(json.dumps({"type": "Feature", "geometry": mapping(a), "properties": {}}))
    assert read_area_file(g).equals(a)
    fc = tmp_path / "fc.json"
    fc.write_text(json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "geometry": mapping(a), "properties": {}}]}))
    assert read_area_file(fc).equals(a)
    assert load_area(a.wkt).equals(a)


def test_bad_files(tmp_path):
    with pytest.raises(ValueError, match="cannot read"):
        read_area_file(tmp_path / "missing.wkt")
    bad = tmp_path / "bad.wkt"
    bad.write_text("POLYGON ((0 0, 1")
    with pytest.raises(ValueError, match="neither GeoJSON nor WKT"):
        read_area_file(bad)
    bj = tmp_path / "bad.json"
    bj.write_text("{not json")
    with pytest.raises(ValueError, match="not valid GeoJSON"):
        read_area_file(bj)
    two = tmp_path / "two.json"
    two.write_text(json.dumps({"type": "FeatureCollection", "features": []}))
    with pytest.raises(ValueError, match="exactly one Polygon"):
        read_area_file(two)
    multi = tmp_path / "multi.wkt"
    multi.write_text("MULTIPOLYGON (((0 0, 1 0, 1 1, 0 0)), ((5 5, 6 5, 6 6, 5 5)))")
    with pytest.raises(ValueError, match="2 parts"):
        read_area_file(multi)


@pytest.mark.filterwarnings("ignore:invalid value encountered")
def test_validate():
    with pytest.raises(TypeError, match="load_area"):
        validate_area("kurabayashi1996")
    with pytest.raises(ValueError, match="not a valid polygon"):
        validate_area(Polygon([(0, 0), (10, 10), (10, 0), (0, 10)]))
    with pytest.raises(ValueError, match="empty"):
        validate_area(Polygon())
    with pytest.raises(ValueError, match="non-finite"):
        validate_area(Polygon([(0, 0), (float("nan"), 0), (0, 1)]))
    cw = Polygon([(0, 0), (0, 1), (1, 1), (1, 0)])
    assert validate_area(cw).exterior.is_ccw
    assert shapely.equals(validate_area(cw), cw)


def test_layers_areas_and_planners_never_load_the_simulation():
    # areas sits below both packages and planners never imports sweep_env: neither
    # pays for pymunk, numba's compiler, gymnasium or pettingzoo
    code = ("import sys, areas, planners, planners.cli; "
            "planners.plan_sweep(areas.builtin_map('cross'), 2, 15.0); "
            "print(sorted(m for m in ('pymunk', 'numba', 'gymnasium', 'pettingzoo', 'sweep_env', 'baselines') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
