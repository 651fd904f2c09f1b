"""A regular grid of parameter vectors with trilinear (in general multilinear)
interpolation between the ``2^d`` neighbouring grid points (paper 002, Section IV-B:
"parameters of a policy at an arbitrary point is interpolated by 8 neighborhood grid
points"; Fig. 4).

The grid has ``n_points[d]`` points per dimension, evenly spaced over ``[lows[d], highs[d]]``
including both ends (paper 002: 11 points over x in [-75, 75] mm, y in [-30, 120] mm,
theta in [-30, 30] deg). Points outside the box are clamped to its faces, so the policy
holds its boundary value there. Everything is vectorised over a batch of query points.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np

from peginhole.config import ParameterError


class InterpGrid:
    """Multilinear interpolation on a regular grid (trilinear for ``d = 3``).

    Args:
        lows, highs: the box, one value per dimension (SI units).
        n_points: grid points per dimension (>= 2), including both ends.
    """

    def __init__(self, lows: Sequence[float], highs: Sequence[float], n_points: Sequence[int]):
        self.lows = np.asarray(lows, dtype=float)
        self.highs = np.asarray(highs, dtype=float)
        self.n_points = np.asarray(n_points, dtype=int)
        d = self.lows.size
        if self.highs.size != d or self.n_points.size != d:
            raise ParameterError("lows, highs and n_points must have one entry per dimension")
        if np.any(self.highs <= self.lows):
            raise ParameterError(f"highs must exceed lows, got lows={lows!r}, highs={highs!r}")
        if np.any(self.n_points < 2):
            raise ParameterError(f"n_points must be >= 2 per dimension, got {n_points!r}")
        self.dim = d
        self.spacing = (self.highs - self.lows) / (self.n_points - 1)
        self.n_nodes = int(np.prod(self.n_points))
        # flat index = sum(i_d * stride_d), C order
        self._strides = np.array([int(np.prod(self.n_points[k + 1:])) for k in range(d)])
        self._corners = np.array(list(itertools.product((0, 1), repeat=d)))  # (2^d, d)
        self._corner_offsets = self._corners @ self._strides

    def axes(self) -> list[np.ndarray]:
        """The grid coordinates along each dimension."""
        return [np.linspace(lo, hi, n) for lo, hi, n in zip(self.lows, self.highs, self.n_points)]

    def cell(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lower-corner cell index ``(m, d)`` and fractional position in the cell ``(m, d)``
        in ``[0, 1]``. A point exactly on a grid line belongs to the cell above it, except on
        the upper face, which belongs to the last cell with fraction 1."""
        points = np.atleast_2d(np.asarray(points, dtype=float))
        if points.shape[-1] != self.dim:
            raise ParameterError(f"points must have {self.dim} columns, got shape {points.shape}")
        u = (points - self.lows) / self.spacing
        u = np.clip(u, 0.0, self.n_points - 1)
        i0 = np.minimum(np.floor(u).astype(int), self.n_points - 2)
        return i0, u - i0

    def locate(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Flat node indices ``(m, 2^d)`` and interpolation weights ``(m, 2^d)`` (summing to 1)."""
        i0, frac = self.cell(points)
        base = i0 @ self._strides
        idx = base[:, None] + self._corner_offsets[None, :]
        # weight of a corner: product over dimensions of frac (corner bit 1) or 1 - frac (bit 0)
        c = self._corners[None, :, :]
        f = frac[:, None, :]
        weights = np.prod(np.where(c == 1, f, 1.0 - f), axis=-1)
        return idx, weights

    def interpolate(self, params: np.ndarray, points: np.ndarray,
                    which: np.ndarray | None = None) -> np.ndarray:
        """Interpolated parameter vectors at ``points``.

        Args:
            params: ``(n_nodes, k)`` one grid, or ``(G, n_nodes, k)`` several grids.
            points: ``(m, d)`` query points.
            which: with several grids, the grid of each point, ``(m,)`` integers.
        Returns:
            ``(m, k)``.
        """
        idx, weights = self.locate(points)
        params = np.asarray(params, dtype=float)
        if params.ndim == 2:
            vals = params[idx]  # (m, 2^d, k)
        else:
            if which is None:
                raise ParameterError("which is required with several grids")
            vals = params[np.asarray(which)[:, None], idx]
        return np.einsum("mc,mck->mk", weights, vals)

    def node_points(self) -> np.ndarray:
        """Coordinates of all nodes in flat-index order, ``(n_nodes, d)``."""
        mesh = np.meshgrid(*self.axes(), indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=-1)
