"""ROS map_server maps: the pixel rules, the exact staircase, the options, bad input, a building floor."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import shapely
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image
from shapely.affinity import rotate, translate
from shapely.geometry import Point, Polygon, box

from areas import load_area
from areas.raster import GridFrame, free_faces, grid_area
from areas.rosmap import (
    FREE,
    OCCUPIED,
    UNKNOWN,
    load_rosmap,
    read_rosmap,
    synthetic_floor_image,
    synthetic_floor_map,
    write_rosmap,
)

RES = 0.05


def pixel_boxes(mask: np.ndarray, res: float = 1.0, origin=(0.0, 0.0)):
    """The squares of the True pixels in the map frame (row 0 at the top), drawn independently."""
    rows = mask.shape[0]
    i, j = np.nonzero(mask)
    return shapely.box(origin[0] + j * res, origin[1] + (rows - 1 - i) * res,
                       origin[0] + (j + 1) * res, origin[1] + (rows - i) * res)


def components4(mask: np.ndarray) -> list[set]:
    """4-connected components by flood fill (the test's own labelling)."""
    seen = np.zeros_like(mask, dtype=bool)
    comps = []
    for start in zip(*np.nonzero(mask), strict=True):
        if seen[start]:
            continue
        stack, comp = [start], set()
        seen[start] = True
        while stack:
            i, j = stack.pop()
            comp.add((i, j))
            for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
                if 0 <= a < mask.shape[0] and 0 <= b < mask.shape[1] and mask[a, b] and not seen[a, b]:
                    seen[a, b] = True
                    stack.append((a, b))
        comps.append(comp)
    return comps


def two_rooms() -> tuple[np.ndarray, list[tuple[int, int, int, int]]]:
    """60 x 100 px: two rooms joined by a doorway, three pillars; returns the image and the pillars (r0, r1, c0, c1)."""
    img = np.full((60, 100), UNKNOWN, np.uint8)
    img[5:55, 5:95] = OCCUPIED
    img[7:53, 7:93] = FREE
    img[7:53, 49:52] = OCCUPIED             # the dividing wall
    img[25:35, 49:52] = FREE                # its doorway
    pillars = [(15, 19, 20, 24), (40, 44, 30, 36), (20, 23, 70, 73)]
    for r0, r1, c0, c1 in pillars:
        img[r0:r1, c0:c1] = OCCUPIED
    return img, pillars


@pytest.fixture
def rooms_yaml(tmp_path) -> Path:
    img, _ = two_rooms()
    return write_rosmap(tmp_path / "rooms.yaml", img, resolution=RES, origin=(-2.0, 3.0, 0.0))


# -- the exact staircase --------------------------------------------------------------------

def test_rooms_area_and_holes_are_the_drawn_ones(rooms_yaml):
    img, pillars = two_rooms()
    area = load_rosmap(rooms_yaml)
    free = img == FREE
    assert area.area == pytest.approx(free.sum() * RES**2, rel=1e-12)
    # the free space is exactly the union of the free pixels' squares
    assert shapely.symmetric_difference(area, shapely.union_all(pixel_boxes(free, RES, (-2.0, 3.0)))).area < 1e-12
    # one hole per pillar, each exactly the pillar's square
    rows = img.shape[0]
    drawn = sorted((box(-2 + c0 * RES, 3 + (rows - r1) * RES, -2 + c1 * RES, 3 + (rows - r0) * RES)
                    for r0, r1, c0, c1 in pillars), key=lambda b: b.bounds)
    holes = sorted((Polygon(h) for h in area.interiors), key=lambda b: b.bounds)
    assert len(holes) == len(drawn)
    for h, d in zip(holes, drawn, strict=True):
        assert shapely.symmetric_difference(h, d).area < 1e-12
    assert area.exterior.is_ccw and area.is_valid


def test_pgm_is_binary_p5_and_png_reads_the_same(tmp_path):
    img, _ = two_rooms()
    pgm = write_rosmap(tmp_path / "a.yaml", img, resolution=RES)
    png = write_rosmap(tmp_path / "b.yaml", img, resolution=RES, image_format="png")
    assert (tmp_path / "a.pgm").read_bytes()[:2] == b"P5"
    assert load_rosmap(pgm).equals(load_rosmap(png))


def test_row_zero_is_the_top_of_the_map(tmp_path):
    img = np.full((20, 30), FREE, np.uint8)
    img[2:4, 10:12] = OCCUPIED  # near row 0: near the TOP
    area = load_rosmap(write_rosmap(tmp_path / "m.yaml", img, resolution=1.0), min_feature=0)
    (hole,) = area.interiors
    assert Polygon(hole).bounds == (10.0, 16.0, 12.0, 18.0)


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 14), st.integers(1, 14), st.floats(0.2, 0.9), st.integers(0, 2**31 - 1))
def test_faces_are_the_4_connected_components_exactly(rows, cols, p, seed):
    mask = np.random.default_rng(seed).random((rows, cols)) < p
    faces = free_faces(mask)
    comps = components4(mask)
    assert len(faces) == len(comps)
    assert sorted(f.area for f in faces) == sorted(float(len(c)) for c in comps)
    for f in faces:
        assert f.is_valid
    if comps:
        union = shapely.union_all(pixel_boxes(mask))
        assert shapely.symmetric_difference(shapely.union_all(faces), union).area == 0.0


# -- the frame: origin, yaw, far from 0 -------------------------------------------------------

def test_origin_and_yaw_rotate_about_the_origin(tmp_path):
    img, _ = two_rooms()
    base = load_rosmap(write_rosmap(tmp_path / "a.yaml", img, resolution=RES))
    yaw = math.radians(30.0)
    turned = load_rosmap(write_rosmap(tmp_path / "b.yaml", img, resolution=RES, origin=(4.0, -1.5, yaw)))
    expected = translate(rotate(base, yaw, origin=(0, 0), use_radians=True), 4.0, -1.5)
    assert turned.area == pytest.approx(base.area, rel=1e-12)
    assert turned.hausdorff_distance(expected) < 1e-9
    assert shapely.symmetric_difference(turned, expected).area < 1e-9
    # a quarter turn: the image's bottom edge runs along +y from the origin
    quarter = load_rosmap(write_rosmap(tmp_path / "c.yaml", img, resolution=RES, origin=(0.0, 0.0, math.pi / 2)))
    minx, miny, maxx, maxy = quarter.bounds
    assert (minx, miny, maxx, maxy) == pytest.approx((-53 * RES, 7 * RES, -7 * RES, 93 * RES), abs=1e-9)


def test_far_origin_gives_the_same_polygon_shifted(tmp_path):
    img, _ = two_rooms()
    base = load_rosmap(write_rosmap(tmp_path / "a.yaml", img, resolution=RES))
    x0, y0 = 500000.0, 4000000.0
    far = load_rosmap(write_rosmap(tmp_path / "b.yaml", img, resolution=RES, origin=(x0, y0, 0.0)))
    back = translate(far, -x0, -y0)
    assert far.is_valid and len(far.interiors) == len(base.interiors)
    assert shapely.get_num_coordinates(far) == shapely.get_num_coordinates(base)
    assert back.hausdorff_distance(base) < 1e-8
    assert far.area == pytest.approx(base.area, rel=1e-9)
    # the seed point works in the far frame too
    left = load_rosmap(tmp_path / "b.yaml", seed_point=(x0 + 1.0, y0 + 1.5), inflate=0.2)
    assert left.covers(Point(x0 + 1.0, y0 + 1.5))


# -- the map_server pixel rules -----------------------------------------------------------------

def cells_of(tmp_path, img, **fields) -> np.ndarray:
    fmt = "png" if img.ndim == 3 else "pgm"
    return read_rosmap(write_rosmap(tmp_path / "m.yaml", img, resolution=1.0, image_format=fmt, **fields)).cells


def expected_cells(v, *, negate=False, occ=0.65, free=0.196, scale=False, opaque=None):
    p = v / 255.0 if negate else (255.0 - v) / 255.0
    out = np.full(v.shape, -1, int)
    if scale:
        out = np.rint(1 + 98 * (p - free) / (occ - free)).astype(int)
    out[p < free] = 0
    out[p > occ] = 100
    if scale and opaque is not None:
        out[~opaque] = -1
    return out


GREYS = np.arange(256, dtype=np.uint8).reshape(16, 16)


@pytest.mark.parametrize("negate", [0, 1])
def test_trinary_rule_every_grey_level(tmp_path, negate):
    cells = cells_of(tmp_path, GREYS, negate=negate)
    assert (cells == expected_cells(GREYS.astype(float), negate=bool(negate))).all()
    assert set(np.unique(cells)) == {-1, 0, 100}
    # map_saver's levels: 254 free, 0 occupied, 205 unknown (p = 0.196078 > free_thresh 0.196)
    v = {254: 0, 0: 100, 205: -1} if not negate else {254: 100, 0: 0}
    for grey, cell in v.items():
        assert cells.reshape(-1)[grey] == cell


def test_thresholds_are_strict(tmp_path):
    occ = (255.0 - 100.0) / 255.0   # grey 100 sits exactly on occupied_thresh
    free = (255.0 - 230.0) / 255.0  # grey 230 exactly on free_thresh
    cells = cells_of(tmp_path, GREYS, occupied_thresh=occ, free_thresh=free).reshape(-1)
    assert cells[100] == -1 and cells[99] == 100
    assert cells[230] == -1 and cells[231] == 0


def test_scale_mode_in_between_values_and_transparency(tmp_path):
    rgba = np.zeros((16, 16, 4), np.uint8)
    rgba[..., :3] = GREYS[..., None]
    rgba[..., 3] = 255
    rgba[0, :4, 3] = 128                     # four half-transparent pixels
    cells = cells_of(tmp_path, rgba, mode="scale")
    opaque = rgba[..., 3] == 255
    assert (cells == expected_cells(GREYS.astype(float), scale=True, opaque=opaque)).all()
    assert ((cells > 0) & (cells < 100)).any()   # scale mode keeps in-between values, which are not free
    assert (cells[0, :4] == -1).all()


def test_trinary_mode_averages_alpha_in(tmp_path):
    rgba = np.zeros((1, 4, 4), np.uint8)
    rgba[0, :, :3] = 254
    rgba[0, :, 3] = [255, 200, 100, 0]
    cells = cells_of(tmp_path, rgba)
    mean = (3 * 254.0 + rgba[0, :, 3]) / 4
    assert cells[0].tolist() == expected_cells(mean).tolist()
    assert cells[0, 0] == 0 and cells[0, 3] == -1  # white but fully transparent: mean 190.5, unknown


def test_colour_pixels_use_the_mean_of_the_channels(tmp_path):
    rgb = np.zeros((1, 3, 3), np.uint8)
    rgb[0, 0] = (255, 255, 240)   # mean 250: free
    rgb[0, 1] = (255, 0, 0)       # mean 85: p = 0.667 > 0.65, occupied
    rgb[0, 2] = (255, 255, 0)     # mean 170: unknown
    assert cells_of(tmp_path, rgb)[0].tolist() == [0, 100, -1]


def test_raw_mode_uses_values_as_they_are(tmp_path):
    cells = cells_of(tmp_path, GREYS, mode="raw", negate=1).reshape(-1)  # negate does not apply in raw mode
    assert cells[:101].tolist() == list(range(101))
    assert (cells[101:] == -1).all()
    raw = np.full((10, 10), 255, np.uint8)  # unknown everywhere
    raw[2:8, 2:8] = 0                        # free
    raw[4, 4] = 50                           # a probability cell: not free
    area = load_rosmap(write_rosmap(tmp_path / "r.yaml", raw, resolution=1.0, mode="raw"), min_feature=0)
    assert area.area == 35.0 and len(area.interiors) == 1


def test_unknown_cells_are_not_free(tmp_path):
    img = np.full((20, 20), FREE, np.uint8)
    img[:, 12:] = UNKNOWN
    area = load_rosmap(write_rosmap(tmp_path / "m.yaml", img, resolution=1.0))
    assert area.bounds == (0.0, 0.0, 12.0, 20.0) and area.area == 240.0


def test_sixteen_bit_image(tmp_path):
    img = np.full((8, 8), 65535, np.uint16)
    img[3:6, 3:6] = 0
    Image.fromarray(img).save(tmp_path / "m.png")
    (tmp_path / "m.yaml").write_text("image: m.png\nresolution: 1.0\norigin: [0, 0, 0]\n")
    area = load_rosmap(tmp_path / "m.yaml")
    assert area.area == 55.0 and len(area.interiors) == 1


@pytest.mark.parametrize("mode", ["P", "1", "LA"])
def test_palette_bilevel_and_grey_alpha_images(tmp_path, mode):
    img = np.full((6, 6), FREE, np.uint8)
    img[2:5, 2:5] = OCCUPIED
    Image.fromarray(img).convert(mode).save(tmp_path / "m.png")
    (tmp_path / "m.yaml").write_text("image: m.png\nresolution: 1.0\norigin: [0, 0, 0]\n")
    area = load_rosmap(tmp_path / "m.yaml")
    assert area.area == 27.0 and len(area.interiors) == 1


# -- the options ---------------------------------------------------------------------------------

def test_specks_dropped_walls_kept(tmp_path):
    img = np.full((40, 40), FREE, np.uint8)
    img[5, 5] = OCCUPIED                      # a 1 px noise speck
    img[10, 10] = UNKNOWN                     # an unknown speck
    img[20:22, 20:22] = OCCUPIED              # 2 x 2: still a speck at min_feature 3
    img[30:33, 5:8] = OCCUPIED                # 3 x 3: a feature
    img[8, 25:38] = OCCUPIED                  # a 1 px wide wall, 13 px long: kept
    img[38, 38] = FREE
    path = write_rosmap(tmp_path / "m.yaml", img, resolution=RES)
    cleaned = load_rosmap(path)
    assert len(cleaned.interiors) == 2
    assert cleaned.area == pytest.approx((img == FREE).sum() * RES**2 + (1 + 1 + 4) * RES**2, rel=1e-12)
    assert len(load_rosmap(path, min_feature=0).interiors) == 5
    assert len(load_rosmap(path, min_feature=4).interiors) == 1  # the 3 x 3 block goes too; the wall stays
    # a free speck inside unknown space is never the component kept
    img2 = np.full((30, 30), UNKNOWN, np.uint8)
    img2[2:28, 2:20] = FREE
    img2[10, 25] = FREE
    p2 = write_rosmap(tmp_path / "n.yaml", img2, resolution=1.0)
    with pytest.raises(ValueError, match="not in the free space"):
        load_rosmap(p2, seed_point=(25.5, 19.5))
    assert load_rosmap(p2, seed_point=(25.5, 19.5), min_feature=0).area == 1.0


def test_seed_point_picks_the_component(tmp_path):
    img = np.full((30, 60), OCCUPIED, np.uint8)
    img[2:28, 2:20] = FREE                    # the smaller room
    img[2:28, 25:58] = FREE                   # the larger one
    path = write_rosmap(tmp_path / "m.yaml", img, resolution=RES, origin=(1.0, 1.0, 0.0))
    assert load_rosmap(path).area == pytest.approx(26 * 33 * RES**2)
    small = load_rosmap(path, seed_point=(1.0 + 10 * RES, 1.0 + 15 * RES))
    assert small.area == pytest.approx(26 * 18 * RES**2)
    with pytest.raises(ValueError, match=r"seed_point .* not in the free space.*nearest free region is 0.1 map units"):
        load_rosmap(path, seed_point=(1.0 + 22 * RES, 1.0 + 15 * RES))  # in the wall between them


def test_inflate_grows_obstacles_like_a_costmap(tmp_path, rooms_yaml):
    img, pillars = two_rooms()
    d = 0.12
    exact = load_rosmap(rooms_yaml)
    inflated = load_rosmap(rooms_yaml, inflate=d)
    assert inflated.within(exact)
    expected = exact.buffer(-d, quad_segs=16)
    assert shapely.symmetric_difference(inflated, expected).area < 1e-9
    obstacles = shapely.union_all(pixel_boxes(img != FREE, RES, (-2.0, 3.0)))
    # d from every obstacle, less the chord error of a 16-segment quarter circle at a corner
    assert d * math.cos(math.pi / 64) - 1e-9 <= inflated.distance(obstacles) <= d + 1e-9
    # inflated enough, the doorway (10 px = 0.5 m) closes and the larger room is kept
    closed = load_rosmap(rooms_yaml, inflate=0.26)
    assert closed.bounds[0] > -2.0 + 50 * RES
    with pytest.raises(ValueError, match="no free space is left after inflate"):
        load_rosmap(rooms_yaml, inflate=2.0)


def test_smooth_stays_in_the_free_pixels_within_a_pixel(tmp_path):
    img = np.full((80, 80), UNKNOWN, np.uint8)
    yy, xx = np.mgrid[:80, :80]
    img[(yy - 40) ** 2 + (xx - 40) ** 2 < 35**2] = FREE                        # a round room
    img[((yy - 40) ** 2 + (xx - 30) ** 2 < 6**2) | ((xx - yy) ** 2 < 8) & (xx > 50)] = OCCUPIED  # a pillar, a slant
    path = write_rosmap(tmp_path / "m.yaml", img, resolution=RES, origin=(3.0, 4.0, 0.3))
    stair = load_rosmap(path)
    smooth = load_rosmap(path, smooth=True)
    assert smooth.is_valid
    assert shapely.difference(smooth, stair).area < 1e-12       # never leaves the free pixels
    assert stair.hausdorff_distance(smooth) <= math.sqrt(2) * RES + 1e-9
    assert smooth.area > stair.area - 0.5 * (stair.exterior.length + stair.interiors[0].length) * RES
    assert shapely.get_num_coordinates(smooth) < 0.6 * shapely.get_num_coordinates(stair)


def test_smooth_straightens_ragged_walls_and_staircases():
    free = np.ones((30, 60), bool)
    free[25:, :] = False                      # a wall along the bottom...
    free[24, [3, 8, 9, 14, 30, 31, 32, 50]] = False   # ...with ragged pixels on its face
    for k in range(20):                       # a 45 degree wall, one pixel a step
        free[k, 40 + k:] = False
    stair = grid_area(free, GridFrame(1.0))
    smooth = grid_area(free, GridFrame(1.0), smooth=True)
    assert shapely.difference(smooth, stair).area == 0.0
    assert stair.hausdorff_distance(smooth) <= 1.0
    assert len(smooth.exterior.coords) <= 8 < len(stair.exterior.coords) / 5


# -- load_area ------------------------------------------------------------------------------------

def test_load_area_dispatch_and_options(rooms_yaml, tmp_path):
    assert load_area(str(rooms_yaml)).equals(load_rosmap(rooms_yaml))
    assert load_area(rooms_yaml, inflate=0.1).equals(load_rosmap(rooms_yaml, inflate=0.1))
    yml = tmp_path / "copy.yml"
    yml.write_text(rooms_yaml.read_text())
    assert load_area(yml).area == load_rosmap(rooms_yaml).area
    with pytest.raises(TypeError, match="unknown option.*cell_size.*takes seed_point"):
        load_area(rooms_yaml, cell_size=2.0)
    for spec in ("cross", "POLYGON ((0 0, 1 0, 1 1, 0 0))", box(0, 0, 1, 1)):
        with pytest.raises(TypeError, match="apply to grid map files"):
            load_area(spec, inflate=0.1)


# -- bad input --------------------------------------------------------------------------------------

def write_yaml(tmp_path, name="bad.yaml", **fields) -> Path:
    img = np.full((10, 10), FREE, np.uint8)
    Image.fromarray(img).save(tmp_path / "ok.pgm")
    doc = {"image": "ok.pgm", "resolution": 0.05, "origin": [0, 0, 0], "negate": 0,
           "occupied_thresh": 0.65, "free_thresh": 0.196}
    doc.update(fields)
    doc = {k: v for k, v in doc.items() if v is not ...}
    p = tmp_path / name
    p.write_text(yaml.safe_dump(doc))
    return p


@pytest.mark.parametrize("fields, field", [
    ({"resolution": ...}, "resolution"),
    ({"resolution": -0.05}, "resolution"),
    ({"resolution": "fine"}, "resolution"),
    ({"image": ...}, "image"),
    ({"image": "missing.pgm"}, "image"),
    ({"origin": ...}, "origin"),
    ({"origin": [0, 0, 0, 0]}, "origin"),
    ({"origin": [0, "x", 0]}, "origin"),
    ({"occupied_thresh": 1.5}, "occupied_thresh"),
    ({"free_thresh": -0.1}, "free_thresh"),
    ({"free_thresh": 0.9, "occupied_thresh": 0.5}, "free_thresh"),
    ({"mode": "ternary"}, "mode"),
    ({"negate": 2}, "negate"),
])
def test_bad_fields_name_the_file_and_the_field(tmp_path, fields, field):
    p = write_yaml(tmp_path, **fields)
    with pytest.raises(ValueError, match=rf"bad\.yaml.*field '{field}'"):
        load_rosmap(p)


def test_bad_files(tmp_path):
    (tmp_path / "garbage.pgm").write_bytes(b"this is not an image")
    p = write_yaml(tmp_path, image="garbage.pgm")
    with pytest.raises(ValueError, match=r"bad\.yaml.*field 'image'.*garbage\.pgm.*cannot be read"):
        load_rosmap(p)
    with pytest.raises(ValueError, match="cannot read ROS map file.*nowhere.yaml"):
        load_area(str(tmp_path / "nowhere.yaml"))
    (tmp_path / "broken.yaml").write_text("image: [unclosed\n")
    with pytest.raises(ValueError, match="broken.yaml.*not valid YAML"):
        load_rosmap(tmp_path / "broken.yaml")
    (tmp_path / "list.yaml").write_text("- 1\n- 2\n")
    with pytest.raises(ValueError, match="list.yaml.*a mapping"):
        load_rosmap(tmp_path / "list.yaml")


def test_no_free_space(tmp_path):
    img = np.full((10, 10), UNKNOWN, np.uint8)
    p = write_rosmap(tmp_path / "dark.yaml", img, resolution=0.05)
    with pytest.raises(ValueError, match=r"dark\.yaml.*field 'free_thresh'.*no free pixel.*100 unknown"):
        load_rosmap(p)
    img[3, 3] = FREE  # one free speck: nothing left at min_feature 3
    p = write_rosmap(tmp_path / "speck.yaml", img, resolution=0.05)
    with pytest.raises(ValueError, match=r"speck\.yaml.*smaller than min_feature"):
        load_rosmap(p)


def test_grid_area_checks_its_options():
    free = np.ones((4, 4), bool)
    with pytest.raises(ValueError, match="inflate"):
        grid_area(free, GridFrame(1.0), inflate=-1.0)
    with pytest.raises(ValueError, match="min_feature"):
        grid_area(free, GridFrame(1.0), min_feature=-1)
    with pytest.raises(TypeError, match="smooth"):
        grid_area(free, GridFrame(1.0), smooth="yes")
    with pytest.raises(TypeError, match="seed_point"):
        grid_area(free, GridFrame(1.0), seed_point=3.0)
    with pytest.raises(TypeError, match="boolean"):
        grid_area(free.astype(int), GridFrame(1.0))


# -- a building floor, end to end ---------------------------------------------------------------------

def isolated(mask: np.ndarray) -> np.ndarray:
    """Pixels of ``mask`` whose eight neighbours are all outside it."""
    p = np.pad(mask, 1)
    n = sum(np.roll(np.roll(p, a, 0), b, 1) for a in (-1, 0, 1) for b in (-1, 0, 1) if (a, b) != (0, 0))
    return mask & (n[1:-1, 1:-1] == 0)


def test_building_floor_polygon(tmp_path):
    img = synthetic_floor_image()
    assert img.shape == (500, 800)
    path = synthetic_floor_map(tmp_path / "floor.yaml", origin=(-12.5, 30.0, 0.0))
    area = load_rosmap(path)
    specks = isolated(img != FREE)
    assert specks.sum() == 300
    main = max(components4(img == FREE), key=len)
    assert area.area == pytest.approx((len(main) + specks.sum()) * RES**2, rel=1e-12)
    assert len(area.interiors) == 12 + 2        # pillars and tables; the specks are filled
    assert area.within(box(-12.5, 30.0, -12.5 + 40.0, 30.0 + 25.0))


@pytest.mark.slow
def test_building_floor_plans_end_to_end(tmp_path):
    """16 m x 10 m of rooms at 5 cm pixels (the 40 m x 25 m floor is benchmarks/rosmap_planning.py's)."""
    from planners import plan_sweep

    yaml_path = synthetic_floor_map(tmp_path / "floor.yaml", width=16.0, height=10.0, specks=60,
                                    origin=(350.0, -120.0, 0.0))
    area = load_area(str(yaml_path))
    plan = plan_sweep(area, 3, 0.25)
    assert plan.diagnostics["coverage"] >= 0.999
    assert plan.diagnostics["repairs"] == {}
    free = area.buffer(-0.25 + 1e-6, quad_segs=16)
    for p in plan.paths:
        assert free.covers(p)
    files = plan.to_nav2(tmp_path / "nav2")
    assert [f.name for f in files] == ["robot_0.yaml", "robot_1.yaml", "robot_2.yaml"]


@pytest.mark.parametrize("origin", [(0.0, 0.0, 0.0), (500000.0, 4000000.0, 0.0)])
def test_metre_scale_floor_swept_to_99_percent_in_the_env(tmp_path, origin):
    """A real-scale occupancy grid (12 m x 8 m, 5 cm pixels: rooms, doorways, a pillared hall, specks,
    an unexplored room), also at a UTM-like origin: planned for 3 robots of r = 0.25 m and run in the
    environment at its default speed (4/3 r per second) by the planned team to >= 99 %."""
    from baselines.episode import run_episode
    from baselines.spec import RunSpec

    yaml_path = synthetic_floor_map(tmp_path / "floor.yaml", width=12.0, height=8.0, specks=30, origin=origin)
    rec = run_episode(RunSpec("planned", str(yaml_path), n_robots=3, radius=0.25, seed=0, max_time=400.0))
    assert rec["status"] == "ok"
    assert rec["coverage"] >= 0.99 and rec["completion_time"] is not None
    assert rec["completion_time"] <= 1.15 * rec["planned_time"]
    assert rec["repairs"] == {}
    starts = np.asarray(rec["start_positions"])
    assert (starts >= np.asarray(origin[:2])).all() and (starts <= np.asarray(origin[:2]) + (12.0, 8.0)).all()
