"""Names shared by every part of the package (no imports from the rest of it).

``AXES`` orders the six Cartesian axes of a wrench, a twist, an impedance gain or a pose error:
three translations then three rotations, in the tool frame unless a function says otherwise.
"""

from __future__ import annotations

AXES = ("x", "y", "z", "rx", "ry", "rz")  # translations [m, N] then rotations [rad, N m]

__all__ = ["AXES"]
