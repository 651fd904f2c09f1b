"""A toy contact model: an analytic stand-in for the simulator's F/T reading, for the
classifier and search tests (paper 000, III-A-2 and IV-A)."""

import numpy as np

from peginhole.learn.direction_mlp import DirectionDataset, grid_offsets

MM = 1e-3  # [m]


def toy_wrench(xy, rng, noise=0.05):
    """An analytic stand-in for the simulator's F/T reading at peg offsets ``xy`` [m].

    The plate pushes up on the peg with Fz at a contact point displaced from the peg axis
    away from the hole, so the moment about the axis is ``r x F`` with ``r`` ∝ the offset:
    ``M = c * (p x Fz e_z) = c * Fz * (Py, -Px, 0)``. Friction adds small random Fx, Fy. Noise is
    relative to the signal's scale (``noise`` × the largest moment on the ±10 mm grid).
    """
    xy = np.atleast_2d(xy)
    fz = 15.0                           # [N] contact force target
    c = 0.2                             # [-] contact-point shift per unit offset
    mx = c * fz * xy[:, 1]              # [N m]
    my = -c * fz * xy[:, 0]             # [N m]
    scale = c * fz * 10 * MM            # [N m] moment at a 10 mm offset
    n = xy.shape[0]
    w = np.zeros((n, 6))
    w[:, 0] = rng.normal(0.0, 0.3, n)   # [N] friction, no direction information
    w[:, 1] = rng.normal(0.0, 0.3, n)
    w[:, 2] = fz + rng.normal(0.0, 0.2, n)
    w[:, 3] = mx + rng.normal(0.0, noise * scale, n)
    w[:, 4] = my + rng.normal(0.0, noise * scale, n)
    w[:, 5] = rng.normal(0.0, 1e-3, n)
    return w


def toy_dataset(rng, half_range=10 * MM, spacing=0.5 * MM, noise=0.05):
    xy = grid_offsets(half_range, spacing)
    pos = np.column_stack([xy, np.full(len(xy), -1 * MM)])
    return DirectionDataset.from_samples(toy_wrench(xy, rng, noise), pos, meta={"noise": noise})
