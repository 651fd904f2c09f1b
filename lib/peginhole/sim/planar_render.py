"""RGB frames of the planar arm, peg and hole (PIL only): what an env's ``render()`` returns
and what notebook 04's animations are made of. No plotting stack is imported here, so an env
can render without loading matplotlib."""

from __future__ import annotations

import math

import numpy as np
from PIL import Image, ImageDraw

from peginhole.sim import planar


def render_arm(theta: np.ndarray, *, peg_width: float = planar.PEG_WIDTH,
               hole_width: float = planar.HOLE_WIDTH, size: tuple[int, int] = (320, 240),
               label: str = "") -> np.ndarray:
    """An RGB frame (``uint8``, H x W x 3) of the arm at joint angles ``theta``, the peg and
    the hole, drawn around the hole (the shoulder is off-frame to the upper left)."""
    W, H = size
    scale = W / 0.36  # [px/m]
    cx, cy = planar.HOLE_MOUTH[0] - 0.08, planar.HOLE_MOUTH[1] + 0.06  # view centre [m]

    def px(p):
        return (W / 2 + (p[0] - cx) * scale, H / 2 - (p[1] - cy) * scale)

    img = Image.new("RGB", (W, H), (255, 255, 255))
    d = ImageDraw.Draw(img)
    hx, hy = planar.HOLE_MOUTH
    w, dep = hole_width / 2, planar.HOLE_DEPTH
    block = (150, 150, 150)
    d.polygon([px((hx - 1, hy)), px((hx - w, hy)), px((hx - w, hy - dep - 1)), px((hx - 1, hy - dep - 1))], fill=block)
    d.polygon([px((hx + w, hy)), px((hx + 1, hy)), px((hx + 1, hy - dep - 1)), px((hx + w, hy - dep - 1))], fill=block)
    d.polygon([px((hx - w, hy - dep)), px((hx + w, hy - dep)), px((hx + w, hy - 1)), px((hx - w, hy - 1))], fill=block)
    a = np.cumsum(theta)
    pts = [np.zeros(2)]
    for i in range(3):
        pts.append(pts[-1] + planar.LINK_LENGTH[i] * np.array([math.cos(a[i]), math.sin(a[i])]))
    for p0, p1 in zip(pts[:-1], pts[1:]):
        d.line([px(p0), px(p1)], fill=(40, 40, 40), width=4)
    for p in pts[1:]:
        x, y = px(p)
        d.ellipse([x - 4, y - 4, x + 4, y + 4], fill=(200, 60, 60))
    u = np.array([math.cos(a[2]), math.sin(a[2])])
    n = np.array([-u[1], u[0]])
    tip, h = pts[3], peg_width / 2
    corners = [tip - h * n, tip - h * n + planar.PEG_LENGTH * u, tip + h * n + planar.PEG_LENGTH * u, tip + h * n]
    d.polygon([px(c) for c in corners], fill=(70, 130, 200), outline=(20, 40, 90))
    if label:
        d.text((6, 6), label, fill=(0, 0, 0))
    return np.asarray(img)
