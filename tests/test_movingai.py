"""MovingAI .map grid benchmark maps: the format, the terrains, the options, bad files."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon, box

from areas import load_area
from areas.movingai import BLOCKED, PASSABLE, load_movingai, read_movingai

ROOMS = [
    "..........@.........",
    "..@@......@.........",
    "..@@......@....T....",
    "..........@.........",
    "....................",  # the doorway between the rooms
    "GGGGG.....@...SSSS..",
    "..........@@@@@@@@@@",
    "..........OOOOOOOOOO",
]


def write_map(path, rows, *, height=None, width=None, kind="octile"):
    h = len(rows) if height is None else height
    w = len(rows[0]) if width is None else width
    path.write_text(f"type {kind}\nheight {h}\nwidth {w}\nmap\n" + "\n".join(rows) + "\n")
    return path


def test_cells_terrains_and_row_zero_at_the_top(tmp_path):
    p = write_map(tmp_path / "rooms.map", ROOMS)
    free = read_movingai(p)
    assert free.shape == (8, 20)
    expected = np.array([[c in PASSABLE for c in r] for r in ROOMS])
    assert (free == expected).all()
    area = load_movingai(p)
    assert area.area == float(expected.sum())
    # the 2 x 2 block (rows 1-2, columns 2-3) and the tree (row 2, column 15) are holes, row 0 at the top
    holes = sorted(Polygon(h).bounds for h in area.interiors)
    assert holes == [(2.0, 5.0, 4.0, 7.0), (15.0, 5.0, 16.0, 6.0)]
    assert area.bounds == (0.0, 0.0, 20.0, 8.0)


def test_every_terrain_character(tmp_path):
    for c in PASSABLE:
        assert read_movingai(write_map(tmp_path / "a.map", [c * 3] * 2)).all()
    for c in BLOCKED:
        cells = read_movingai(write_map(tmp_path / "b.map", ["..." + c + "..."]))
        assert cells.tolist() == [[True] * 3 + [False] + [True] * 3]


def test_cell_size_origin_and_load_area(tmp_path):
    p = write_map(tmp_path / "rooms.map", ROOMS)
    unit = load_movingai(p)
    big = load_area(str(p), cell_size=0.5, origin=(1000.0, -20.0))
    assert big.area == pytest.approx(unit.area * 0.25)
    assert big.bounds == (1000.0, -20.0, 1010.0, -16.0)
    shifted = shapely.affinity.translate(shapely.affinity.scale(unit, 0.5, 0.5, origin=(0, 0)), 1000.0, -20.0)
    assert shapely.symmetric_difference(big, shifted).area < 1e-9
    assert load_area(p).equals(unit)


def test_components_seed_and_specks(tmp_path):
    rows = [
        "....@@@@@@......",
        "....@@@@@@......",
        "....@@@@@@......",
        "....@@@@@@....@.",
    ]
    p = write_map(tmp_path / "two.map", rows)
    assert load_movingai(p).bounds == (10.0, 0.0, 16.0, 4.0)           # the larger part
    assert load_movingai(p, seed_point=(1.5, 2.5)).bounds == (0.0, 0.0, 4.0, 4.0)
    assert len(load_movingai(p).interiors) == 0                          # the rock touches the border
    with pytest.raises(ValueError, match="seed_point"):
        load_movingai(p, seed_point=(6.5, 2.5))
    q = write_map(tmp_path / "rock.map", ["......", "..T...", "......"])
    assert len(load_movingai(q).interiors) == 1                          # single trees are real by default
    assert len(load_movingai(q, min_feature=2).interiors) == 0


def test_inflate_and_smooth(tmp_path):
    p = write_map(tmp_path / "rooms.map", ROOMS)
    exact = load_movingai(p)
    inflated = load_movingai(p, inflate=0.25)
    assert shapely.symmetric_difference(inflated, exact.buffer(-0.25, quad_segs=16)).area < 1e-9
    smooth = load_movingai(p, smooth=True)
    assert shapely.difference(smooth, exact).area < 1e-12
    # a diagonal wall of single cells smooths to a straight chord
    diag = [("." * (8 - k)) + ("@" * k) for k in range(8)]
    d = write_map(tmp_path / "diag.map", diag)
    assert len(load_movingai(d, smooth=True).exterior.coords) < len(load_movingai(d).exterior.coords) / 2


def test_wrong_options_are_type_errors(tmp_path):
    p = write_map(tmp_path / "rooms.map", ROOMS)
    with pytest.raises(TypeError, match="unknown option.*resolution.*for a MovingAI"):
        load_area(p, resolution=0.05)
    with pytest.raises(ValueError, match="cell_size"):
        load_movingai(p, cell_size=0)


@pytest.mark.parametrize("text, message", [
    ("height 2\nwidth 2\nmap\n..\n..\n", "no 'type' line"),
    ("type octile\nwidth 2\nmap\n..\n..\n", "no 'height' line"),
    ("type octile\nheight 2\nwidth 2\n..\n..\n", "line 4: expected 'type T'"),
    ("type octile\nheight 2\nwidth 2\n", "no 'map' line"),
    ("type octile\nheight two\nwidth 2\nmap\n..\n..\n", "field 'height' must be a positive integer"),
    ("type octile\nheight 2\nwidth 0\nmap\n..\n..\n", "field 'width' must be a positive integer"),
    ("type octile\nheight 3\nwidth 2\nmap\n..\n..\n", "field 'height' says 3 rows, the map has 2"),
    ("type octile\nheight 2\nwidth 3\nmap\n...\n..\n", "line 6: field 'width' says 3 cells, the row has 2"),
    ("type octile\nheight 2\nwidth 2\nmap\n..\n.x\n", "line 6, column 2: 'x' is not a MovingAI terrain"),
    ("type octile\nheight 2\nwidth 2\nmap\n@@\nTT\n", "no free cell"),
])
def test_bad_files_name_the_file_and_the_line(tmp_path, text, message):
    p = tmp_path / "bad.map"
    p.write_text(text)
    with pytest.raises(ValueError, match="bad.map") as info:
        load_movingai(p)
    assert message in str(info.value)


def test_missing_file(tmp_path):
    with pytest.raises(ValueError, match="cannot read MovingAI map.*nowhere.map"):
        load_area(str(tmp_path / "nowhere.map"))


def test_windows_line_ends(tmp_path):
    p = tmp_path / "crlf.map"
    p.write_bytes(b"type octile\r\nheight 2\r\nwidth 3\r\nmap\r\n...\r\n.@.\r\n")
    area = load_movingai(p)
    assert area.area == 5.0 and area.equals(shapely.difference(box(0, 0, 3, 2), box(1, 0, 2, 1)).normalize())
