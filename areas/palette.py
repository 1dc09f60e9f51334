"""The robot colours every plot, frame and video uses: one palette for the whole toolkit.

Robot ``i`` is drawn in ``robot_color(i)`` by the plan plots, the comparison plots and
the environment's frames alike. The first eight are the Okabe-Ito palette (distinct
for colour-blind readers); further robots step round the hue circle by the golden
ratio, so that any team size gets distinct colours.

Examples
--------
>>> robot_color(0)
'#0072B2'
>>> robot_rgb(0)
(0, 114, 178)
>>> robot_colors(2).tolist()
[[0, 114, 178], [213, 94, 0]]
"""

from __future__ import annotations

import colorsys

import numpy as np

__all__ = ["ROBOT_COLORS", "robot_color", "robot_colors", "robot_rgb"]

#: The Okabe-Ito palette: eight colours that stay distinct for colour-blind readers.
ROBOT_COLORS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000")


def robot_rgb(i: int) -> tuple[int, int, int]:
    """``(r, g, b)`` in 0..255 of robot ``i``."""
    i = int(i)
    if i < len(ROBOT_COLORS):
        h = ROBOT_COLORS[i].lstrip("#")
        return int(h[0:2], 16), int(h[2:4], 16), int(h[4:6], 16)
    hue = (0.13 + 0.618033988749895 * i) % 1.0
    r, g, b = colorsys.hsv_to_rgb(hue, 0.75, 0.85)
    return int(round(255 * r)), int(round(255 * g)), int(round(255 * b))


def robot_color(i: int) -> str:
    """Hex colour of robot ``i`` (for matplotlib)."""
    return "#{:02X}{:02X}{:02X}".format(*robot_rgb(i))


def robot_colors(n: int) -> np.ndarray:
    """The colours of robots ``0 .. n-1`` as an ``(n, 3)`` uint8 array (for frames)."""
    return np.array([robot_rgb(i) for i in range(int(n))], dtype=np.uint8).reshape(-1, 3)
