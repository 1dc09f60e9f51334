"""Tests of the pygame renderer and video writer (sweep_env.render)."""

from __future__ import annotations

import os
import sys

import numpy as np
import pytest
import shapely

from areas import builtin_map
from areas.palette import robot_colors
from sweep_env.render import (
    FAILED,
    HEADER_PX,
    DependencyNotInstalled,
    Renderer,
    write_video,
)

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

R = 15.0
FAR = np.array([[190.0, 10.0], [190.0, 10.0], [10.0, 190.0]])  # robots parked in corners


@pytest.fixture
def area():
    return builtin_map("kurabayashi1996")


@pytest.fixture
def renderer(area):
    r = Renderer(area, sweep_radius=R, n_robots=3, width_px=240)
    yield r
    r.close()


def _pixel(frame, renderer, xy):
    """The frame's colour at map point ``xy``."""
    col, row = np.rint(renderer.to_pixels(np.asarray(xy, dtype=float))).astype(int)
    return tuple(int(v) for v in frame[row + HEADER_PX, col])


def _frame(renderer):
    return renderer.render(FAR, np.zeros(3), 3.0)


def test_frame_shape_dtype_and_aspect(area):
    r = Renderer(area, sweep_radius=R, n_robots=3, width_px=300)
    frame = r.render(FAR, np.zeros(3), 4.0, "coverage 0.00")
    assert frame.dtype == np.uint8
    assert frame.shape == (r.height, 300, 3) == (r.map_height + HEADER_PX, 300, 3)
    assert r.map_height == 300  # square map, square picture
    wide = Renderer(builtin_map("office"), sweep_radius=R, n_robots=1, width_px=300)
    # office is 300 x 200 with equal padding on all sides
    assert wide.map_height == round((200 + 18) / (300 + 18) * 300)
    # The text band is drawn (not the background colour everywhere).
    band = frame[:HEADER_PX]
    assert len(np.unique(band.reshape(-1, 3), axis=0)) > 2


def test_area_layer_matches_contains_xy(renderer, area):
    inside = renderer.layers()["inside"]
    jj, ii = np.mgrid[0 : renderer.map_height, 0 : renderer.width]
    x = renderer._x0 + (ii + 0.5) / renderer.scale
    y = renderer._y1 - (jj + 0.5) / renderer.scale
    assert np.array_equal(inside, shapely.contains_xy(area, x, y))


def test_swept_pixel_coloured_and_unswept_not(renderer):
    frame = _frame(renderer)
    assert _pixel(frame, renderer, (40.0, 40.0)) == tuple(renderer.floor_color)
    renderer.add_sweeps(np.array([[30.0, 40.0], [30.0, 170.0], [150.0, 170.0]]),
                        np.array([[100.0, 40.0], [30.0, 170.0], [150.0, 170.0]]))
    frame = _frame(renderer)
    inside_capsule = (60.0, 40.0 + 0.6 * R)  # off the trail, within the radius
    outside = (60.0, 40.0 + 1.5 * R)
    beyond_end = (100.0 + 1.4 * R, 40.0)
    assert _pixel(frame, renderer, inside_capsule) == tuple(renderer.tints[0])
    assert _pixel(frame, renderer, (60.0, 40.0)) == tuple(renderer.colors[0])  # the trail
    assert _pixel(frame, renderer, outside) == tuple(renderer.floor_color)
    assert _pixel(frame, renderer, beyond_end) == tuple(renderer.floor_color)
    # A robot that did not move swept its disc (first call: nothing was marked before).
    assert _pixel(frame, renderer, (30.0 + 0.5 * R, 170.0)) == tuple(renderer.tints[1])
    # Obstacles are drawn as walls, never as swept.
    assert _pixel(frame, renderer, (121.0, 77.0)) == tuple(renderer.wall_color)


def test_overlap_colour_where_two_robots_swept(renderer):
    # Robot 0 left to right, robot 1 bottom to top: they cross at (100, 100).
    renderer.add_sweeps(np.array([[40.0, 100.0], [100.0, 30.0], [10.0, 190.0]]),
                        np.array([[160.0, 100.0], [100.0, 170.0], [10.0, 190.0]]))
    frame = _frame(renderer)
    assert _pixel(frame, renderer, (100.0 + 0.5 * R, 100.0 + 0.5 * R)) == tuple(
        renderer.overlap_color
    )
    assert _pixel(frame, renderer, (150.0, 100.0 + 0.5 * R)) == tuple(renderer.tints[0])
    assert _pixel(frame, renderer, (100.0 + 0.5 * R, 40.0)) == tuple(renderer.tints[1])
    # The colours are distinct, so the overlap is visible.
    colours = {tuple(c) for c in renderer.tints} | {tuple(renderer.overlap_color),
                                                   tuple(renderer.floor_color)}
    assert len(colours) == 5


def test_same_robot_again_is_not_overlap(renderer):
    starts = np.array([[40.0, 40.0], [10.0, 190.0], [10.0, 190.0]])
    ends = np.array([[100.0, 40.0], [10.0, 190.0], [10.0, 190.0]])
    renderer.add_sweeps(starts, ends)
    renderer.add_sweeps(ends, starts)  # back over its own track
    renderer.add_sweeps(starts, ends)  # and jumping back to the start
    frame = _frame(renderer)
    assert _pixel(frame, renderer, (70.0, 40.0 + 0.5 * R)) == tuple(renderer.tints[0])


def test_reset_clears_sweeps_and_trails(renderer):
    renderer.add_sweeps(np.array([[40.0, 40.0]] * 3), np.array([[100.0, 40.0]] * 3))
    renderer.reset()
    frame = _frame(renderer)
    assert _pixel(frame, renderer, (60.0, 40.0)) == tuple(renderer.floor_color)
    layers = renderer.layers()
    assert (layers["first"] == -1).all() and not layers["multi"].any()
    assert (layers["trail"] == -1).all()


def _random_walk(n, steps, seed):
    rng = np.random.default_rng(seed)
    pos = rng.uniform(30, 170, (n, 2))
    head = rng.uniform(0, 2 * np.pi, n)
    out = []
    for _ in range(steps):
        head += rng.normal(0, 0.3, n)
        new = np.clip(pos + 2.5 * np.c_[np.cos(head), np.sin(head)], 16, 184)
        out.append((pos, new))
        pos = new
    return out


def test_swept_layers_equal_brute_force(area):
    """Every block centre within the radius of a swept segment, and only those, is swept."""
    r = Renderer(area, sweep_radius=R, n_robots=3, width_px=200)
    steps = _random_walk(3, 300, seed=1)
    # Straight runs too.
    steps += [(np.array([[20.0 + k, 30.0], [20.0 + k, 60.0], [20.0, 20.0]]),
               np.array([[21.0 + k, 30.0], [21.0 + k, 60.0], [20.0, 20.0]])) for k in range(150)]
    for a, b in steps:
        r.add_sweeps(a, b)
    layers = r.layers()
    q = r.block
    jj, ii = np.mgrid[0 : r._sh, 0 : r._sw]
    p = np.stack([r._x0 + (q * ii + (q - 1) / 2 + 0.5) / r.scale,
                  r._y1 - (q * jj + (q - 1) / 2 + 0.5) / r.scale], axis=-1)
    first = np.full(jj.shape, -1)
    multi = np.zeros(jj.shape, dtype=bool)
    for a, b in steps:
        for i in range(3):
            d = b[i] - a[i]
            t = np.clip(((p - a[i]) @ d) / max(d @ d, 1e-300), 0.0, 1.0)
            hit = np.sum((p - (a[i] + t[..., None] * d)) ** 2, axis=-1) <= R * R
            multi |= hit & (first >= 0) & (first != i)
            first[hit & (first < 0)] = i
    got_first = layers["first"][::q, ::q]
    assert np.array_equal(got_first >= 0, first >= 0)
    assert np.array_equal(layers["multi"][::q, ::q], multi)
    single = (first >= 0) & ~multi
    assert np.array_equal(got_first[single], first[single])
    # Each block is q x q frame pixels of one value.
    assert np.array_equal(np.repeat(np.repeat(got_first, q, 0), q, 1)[: r.map_height, : r.width],
                          layers["first"])


def test_frame_does_not_depend_on_when_it_is_drawn(area):
    steps = _random_walk(2, 400, seed=3)
    a = Renderer(area, sweep_radius=R, n_robots=2, width_px=160)
    b = Renderer(area, sweep_radius=R, n_robots=2, width_px=160)
    for k, (s, e) in enumerate(steps):
        a.add_sweeps(s, e)
        b.add_sweeps(s, e)
        if k % 37 == 0:
            b.render(e, np.zeros(2), 4.0)
    pos = steps[-1][1]
    assert np.array_equal(a.render(pos, np.zeros(2), 4.0, "x"), b.render(pos, np.zeros(2), 4.0, "x"))


def test_robots_drawn(renderer):
    pos = np.array([[60.0, 40.0], [150.0, 170.0], [40.0, 170.0]])
    frame = renderer.render(pos, np.array([0.0, np.pi / 2, np.pi]), 8.0)
    # Robot 0's body is in its colour; the heading tick (pointing along +x) is white.
    assert _pixel(frame, renderer, (60.0, 40.0 - 4.0)) == tuple(renderer.colors[0])
    assert _pixel(frame, renderer, (64.0, 40.0)) == (255, 255, 255)
    no_heading = renderer.render(pos, None, 8.0)
    assert _pixel(no_heading, renderer, (64.0, 40.0)) == tuple(renderer.colors[0])


def test_failed_robots_drawn_grey_with_a_cross(renderer):
    pos = np.array([[60.0, 40.0], [150.0, 170.0], [40.0, 170.0]])
    heads = np.array([0.0, np.pi / 2, np.pi])
    frame = renderer.render(pos, heads, 8.0, failed=np.array([False, True, False]))
    # the failed robot's body is grey, its centre on the cross (dark), no heading tick, no sweep circle
    assert _pixel(frame, renderer, (150.0 + 4.0, 170.0)) == FAILED
    assert _pixel(frame, renderer, (150.0, 170.0)) == (20, 20, 24)
    assert _pixel(frame, renderer, (150.0, 170.0 + 4.0)) == FAILED
    circle = [_pixel(frame, renderer, (150.0 + R * np.cos(t), 170.0 + R * np.sin(t)))
              for t in np.linspace(0, 2 * np.pi, 16, endpoint=False)]
    assert tuple(renderer.colors[1]) not in circle
    # the live robots as before
    assert _pixel(frame, renderer, (60.0, 40.0 - 4.0)) == tuple(renderer.colors[0])
    assert _pixel(frame, renderer, (64.0, 40.0)) == (255, 255, 255)
    alive = renderer.render(pos, heads, 8.0, failed=np.zeros(3, bool))
    assert np.array_equal(alive, renderer.render(pos, heads, 8.0))
    assert _pixel(alive, renderer, (150.0 + 4.0, 170.0)) == tuple(renderer.colors[1])


def test_env_draws_a_failed_robot_grey():
    import sweep_env

    env = sweep_env.parallel_env(area="kurabayashi1996", n_robots=2, sweep_radius=R, render_mode="rgb_array",
                                 failures={"robot_1": 0.2})
    env.reset(seed=0)
    while "robot_1" in env.agents:
        env.step({a: np.zeros(2, np.float32) for a in env.agents})
    frame = env.render()
    u = env.unwrapped
    r = u._ensure_renderer()
    at = u._pos[1] + (0.5 * u._rr, 0.0)
    assert _pixel(frame, r, at) == FAILED
    assert _pixel(frame, r, u._pos[0] + (0.5 * u._rr, 0.0)) == tuple(r.colors[0])
    env.close()


def test_human_mode_headless(area, monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    r = Renderer(area, sweep_radius=R, n_robots=2, render_mode="human", width_px=120, fps=1000)
    r.add_sweeps(np.array([[40.0, 40.0], [60.0, 60.0]]), np.array([[80.0, 40.0], [60.0, 90.0]]))
    assert r.render(np.array([[80.0, 40.0], [60.0, 90.0]]), np.zeros(2), 5.0, "human") is None
    assert r.render(np.array([[80.0, 40.0], [60.0, 90.0]]), np.zeros(2), 5.0) is None
    r.close()
    r.close()  # closing twice is harmless


@pytest.mark.parametrize(
    "call, exc, words",
    [
        (lambda r: r.add_sweeps(np.zeros((2, 2)), np.zeros((3, 2))), ValueError, r"\(3, 2\)"),
        (lambda r: r.add_sweeps(np.full((3, 2), np.nan), np.zeros((3, 2))), ValueError, "finite"),
        (lambda r: r.render(np.zeros((3, 3)), None, 1.0), ValueError, "positions"),
        (lambda r: r.render(FAR, np.zeros(2), 1.0), ValueError, "headings"),
        (lambda r: r.render(FAR, None, -1.0), ValueError, "robot_radius"),
        (lambda r: r.render(FAR, None, "8"), TypeError, "robot_radius"),
        (lambda r: r.render(FAR, None, 1.0, info_text=3), TypeError, "info_text"),
        (lambda r: r.render(FAR, None, 1.0, failed=[True]), ValueError, "failed must be 3 booleans"),
        (lambda r: r.render(FAR, None, 1.0, failed=[0, 1, 0]), ValueError, "failed must be 3 booleans"),
    ],
)
def test_bad_calls(renderer, call, exc, words):
    with pytest.raises(exc, match=words):
        call(renderer)


@pytest.mark.parametrize(
    "kwargs, exc, words",
    [
        ({"sweep_radius": 0.0}, ValueError, "sweep_radius"),
        ({"n_robots": 0}, ValueError, "n_robots"),
        ({"n_robots": 2.0}, TypeError, "n_robots"),
        ({"render_mode": "ansi"}, ValueError, "render_mode"),
        ({"width_px": 8}, ValueError, "width_px"),
        ({"width_px": 320.0}, TypeError, "width_px"),
        ({"n_robots": 40000}, ValueError, "n_robots must be <= 32767"),
        ({"sweep_radius": float("nan")}, ValueError, "sweep_radius must be a finite number"),
        ({"sweep_radius": "15"}, TypeError, "sweep_radius"),
        ({"fps": 0}, ValueError, "fps"),
        ({"fps": True}, TypeError, "fps"),
    ],
)
def test_bad_construction(area, kwargs, exc, words):
    args = {"sweep_radius": R, "n_robots": 2, **kwargs}
    with pytest.raises(exc, match=words):
        Renderer(area, **args)


def test_missing_pygame_says_what_to_install(area, monkeypatch):
    monkeypatch.setitem(sys.modules, "pygame", None)  # makes `import pygame` fail
    with pytest.raises(ImportError, match=r'pip install "coopsweep\[render\]"') as info:
        Renderer(area, sweep_radius=R, n_robots=1)
    assert isinstance(info.value, DependencyNotInstalled)


def test_gif_written_and_readable(tmp_path, renderer):
    import imageio.v3 as iio

    frames = []
    for s, e in _random_walk(3, 4, seed=0):
        renderer.add_sweeps(s, e)
        frames.append(renderer.render(e, np.zeros(3), 4.0, "gif"))
    out = write_video(frames, tmp_path / "episode.gif", fps=10)
    assert out.exists() and out.stat().st_size > 0
    back = iio.imread(out, index=None)
    assert back.shape[0] == 4 and back.shape[1:3] == frames[0].shape[:2]


def test_mp4_written_and_readable(tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    import imageio.v3 as iio

    frames = [np.full((30, 41, 3), v, dtype=np.uint8) for v in range(0, 250, 25)]
    out = write_video(frames, tmp_path / "episode.mp4", fps=10)
    back = iio.imread(out, plugin="FFMPEG", index=None)
    assert back.shape == (10, 32, 48, 3)  # padded to multiples of 16
    assert abs(int(back[5, 10, 10, 0]) - 125) <= 8  # lossy, but the frame order is kept


def test_video_errors(tmp_path, monkeypatch):
    frame = np.zeros((8, 8, 3), dtype=np.uint8)
    with pytest.raises(ValueError, match=".gif or .mp4"):
        write_video([frame], tmp_path / "x.avi")
    with pytest.raises(ValueError, match="no frames"):
        write_video([], tmp_path / "x.gif")
    with pytest.raises(ValueError, match="frame 1"):
        write_video([frame, np.zeros((9, 8, 3), dtype=np.uint8)], tmp_path / "x.gif")
    with pytest.raises(ValueError, match="fps"):
        write_video([frame], tmp_path / "x.gif", fps=0)
    with pytest.raises(ValueError, match="does not exist"):
        write_video([frame], tmp_path / "missing" / "x.gif")
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    with pytest.raises(DependencyNotInstalled, match="imageio-ffmpeg"):
        write_video([frame], tmp_path / "x.mp4")
    monkeypatch.setitem(sys.modules, "imageio.v3", None)
    with pytest.raises(DependencyNotInstalled, match=r"coopsweep\[render\]"):
        write_video([frame], tmp_path / "x.gif")


def test_robot_colors_distinct():
    c = robot_colors(40)
    assert c.shape == (40, 3) and c.dtype == np.uint8
    assert len({tuple(x) for x in c}) == 40
