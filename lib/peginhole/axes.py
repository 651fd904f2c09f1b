"""Names shared by every part of the package (no imports from the rest of it).

``AXES`` orders the six Cartesian axes of a wrench, a twist, an impedance gain or a pose error:
three translations then three rotations, in the tool frame unless a function says otherwise.
``MOVES`` are the four lateral moves of the hole search (paper 000), one row per label.
"""

from __future__ import annotations

import numpy as np

AXES = ("x", "y", "z", "rx", "ry", "rz")  # translations [m, N] then rotations [rad, N m]

MOVES = np.array([[0.0, 1.0], [0.0, -1.0], [-1.0, 0.0], [1.0, 0.0]])
"""The four moves of the hole search: unit xy move [-] in the base frame of up (+y), down (-y),
left (-x) and right (+x), indexed by the label code of :mod:`peginhole.learn.direction_mlp`."""
MOVES.setflags(write=False)

__all__ = ["AXES", "MOVES"]
