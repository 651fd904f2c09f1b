"""A recorded-map probe for the search loop: ``probe(xy) -> (wrench, drop)`` read off a
collection over the plate (:func:`peginhole.control.collection.collect_dataset`) instead of
the live simulator.

:class:`MapProbe` stands in for :class:`peginhole.control.search.SimProbe` where many searches
are needed (the many-start comparison of strategies that the 3D simulator cannot afford); it adds
the measurement-error model's sensor terms to every reading.

Units: SI (m, N, N m).
"""

from __future__ import annotations

import math

import numpy as np

from peginhole.config import ParameterError
from peginhole.control.force_loop import MM
from peginhole.control.measurement import MeasurementErrors
from peginhole.control.search import DROP_THRESHOLD
from peginhole.learn import direction_mlp as dm

FELL_DEPTH = 1.0 * MM  # [m] a collection point whose tip settled this far below the plate top fell into the hole


class MapProbe:
    """A cheap ``probe(xy) -> (wrench, drop)`` read off a collection over the plate.

    The wrench is bilinear between the four nodes around ``xy`` (clamped at the grid's edge)
    plus the measurement-error model's sensor terms: a fresh draw of the reading noise, so that
    a revisit does not repeat a reading exactly, and an offset per search, the tare's residual at
    :meth:`reset` plus the drift over ``errors.seconds_per_point`` per reading since. The peg
    "drops" (``drop = 2 * DROP_THRESHOLD``) where the nearest node is one at which the peg fell
    into the hole during that collection (tip more than :data:`FELL_DEPTH` below the plate
    top), else ``drop = 0``.

    It stands in for :class:`SimProbe` in the many-start strategy comparison, where the 3D
    simulator would need hours. Built on an ideal collection (error model at 0x) whose nodes are
    the search lattice (spacing = search step, starts on nodes), every reading of a
    four-direction search is the simulator's own press at that node (a peck search presses
    afresh after every move) plus the sensor's errors; what it leaves out is the tool's tilt,
    which changes the press itself (a few micrometres across the face at 1x). The notebook
    checks it against the simulator on common starts. Use a collection *independent* of the
    classifier's training data.

    Args:
        dataset: a :class:`DirectionDataset` on a square grid (e.g. from :func:`collect_dataset`).
        spacing: its node spacing [m].
        rng: the caller's generator for the added errors.
        errors: the measurement-error model whose sensor terms are added (default: 1x).
    """

    def __init__(self, dataset: dm.DirectionDataset, spacing: float, rng: np.random.Generator,
                 errors: MeasurementErrors = MeasurementErrors()):
        px, py = dataset.column("Px"), dataset.column("Py")
        ix, iy = np.round(px / spacing).astype(int), np.round(py / spacing).astype(int)
        nx, ny = ix.max() - ix.min() + 1, iy.max() - iy.min() + 1
        if nx * ny != len(dataset):
            raise ParameterError(f"dataset must be a full square grid of spacing {spacing!r} m "
                                 f"({nx} x {ny} nodes expected, got {len(dataset)} samples)")
        self.spacing = float(spacing)
        self.x0, self.y0 = ix.min() * spacing, iy.min() * spacing
        self.shape = (ny, nx)
        self.wrench = np.empty((ny, nx, 6))
        self.wrench[iy - iy.min(), ix - ix.min()] = dataset.wrench
        self.fell = np.zeros((ny, nx), bool)
        self.fell[iy - iy.min(), ix - ix.min()] = dataset.column("Pz") < -FELL_DEPTH
        self.rng = rng
        self.errors = errors
        self.noise = errors.reading_noise
        self.step_drift = errors.drift * math.sqrt(errors.seconds_per_point)
        self.offset = np.zeros(6)
        self._started = False

    def reset(self) -> None:
        """A new search: the sensor is tared afresh (the next reading carries the tare's residual)."""
        self._started = False

    def node(self, xy) -> tuple[float, float]:
        """Fractional node coordinates (column, row) of ``xy`` [m], clamped to the grid."""
        cx = np.clip((xy[0] - self.x0) / self.spacing, 0, self.shape[1] - 1)
        cy = np.clip((xy[1] - self.y0) / self.spacing, 0, self.shape[0] - 1)
        return float(cx), float(cy)

    def in_hole(self, xy) -> bool:
        cx, cy = self.node(xy)
        return bool(self.fell[int(round(cy)), int(round(cx))])

    def __call__(self, xy) -> tuple[np.ndarray, float]:
        cx, cy = self.node(np.asarray(xy, float))
        i0, j0 = min(int(cy), self.shape[0] - 2), min(int(cx), self.shape[1] - 2)
        ty, tx = cy - i0, cx - j0
        w = ((1 - ty) * ((1 - tx) * self.wrench[i0, j0] + tx * self.wrench[i0, j0 + 1])
             + ty * ((1 - tx) * self.wrench[i0 + 1, j0] + tx * self.wrench[i0 + 1, j0 + 1]))
        if self._started:
            self.offset = self.offset + self.step_drift * self.rng.standard_normal(6)
        else:
            self.offset = self.noise / math.sqrt(self.errors.tare_readings) * self.rng.standard_normal(6)
            self._started = True
        w = w + self.offset + self.noise * self.rng.standard_normal(6)
        return w, (2 * DROP_THRESHOLD if self.fell[int(round(cy)), int(round(cx))] else 0.0)
