"""The fuzzy gain map of paper 001 (Hou et al., section III-B, Table I): six fuzzy inferences,
each from two normalised force/moment predictions to one proportional gain ``K_p`` of eq. (12).

Built from the package's one fuzzy mechanism (:mod:`peginhole.learn.fuzzy`): five triangular
input sets NB, NS, ZE, PS, PB with centres -1, -0.5, 0, 0.5, 1 (each reaching its neighbours'
centres), 25 rules, three output sets L, M, H with centres 0, max/2, max over [0, max].

Two defuzzifications:

- ``"weighted_average"`` (the paper, section III-B step 3: ``K_p = Θᵀ Φ``, the rules' outputs
  weighted by their normalised firing strengths): each rule's output is the centre of its set,
  product t-norm (:class:`~peginhole.learn.fuzzy.FuzzySystem`).
- ``"centroid"`` (the authors' public code, scikit-fuzzy defaults: min t-norm, min
  implication, max aggregation, centroid; :class:`~peginhole.learn.fuzzy.MamdaniSystem`).

The rule tables are the paper's Fig. 5, which is not in our copy of the text; they are taken
from the authors' public code (``robot0102/rl-peg-in-hole-assembly-webots``, its scikit-fuzzy
gain map, as summarised in the papers' notes) and are reference data, cited here as the
code's. Where the code and the paper differ:

- the code feeds the FLS the measured, normalised wrench; the paper feeds it the GVF
  predictions ``V_π(s_t | ϖ)`` (this module takes whichever six numbers it is given);
- the code's input order for K_p^rx is (V_Fy, V_Mx) and for K_p^ry (V_Fx, V_My); Table I
  prints (V_Mx, V_Fy) and (V_My, V_Fx). The tables are not symmetric, so the order matters;
  we keep the code's, with its rows as the first input;
- the code defuzzifies by centroid, the paper by weighted average (both offered);
- the paper calls the output sets "NS, ZE, PS"; the code calls them L, M, H (same sets).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from peginhole.axes import AXES
from peginhole.config import ParameterError
from peginhole.learn.fuzzy import FuzzySystem, MamdaniSystem, RuleBase, TriangularSets

__all__ = ["DEFUZZIFICATIONS", "GAIN_INPUTS", "GAIN_MAX", "INPUT_LABELS", "OUTPUT_LABELS",
           "RULE_TABLES", "WRENCH_CHANNELS", "FuzzyGainMap", "rule_grid"]

WRENCH_CHANNELS = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")  # order of the six predictions
INPUT_LABELS = ("NB", "NS", "ZE", "PS", "PB")
OUTPUT_LABELS = ("L", "M", "H")
DEFUZZIFICATIONS = ("weighted_average", "centroid")

# Table I: output range [0, max] of each gain [mm/N for x, y, z; deg/(N m) for rx, ry, rz]
GAIN_MAX = (0.015, 0.015, 0.02, 0.015, 0.015, 0.015)

# Inputs of each inference (rows, columns of its rule table), the authors' code's order
GAIN_INPUTS = {"x": ("Fx", "My"), "y": ("Fy", "Mx"), "z": ("Fx", "Fy"),
               "rx": ("Fy", "Mx"), "ry": ("Fx", "My"), "rz": ("Mz", "Mx")}

# Rule tables of the authors' public code (robot0102/rl-peg-in-hole-assembly-webots):
# rows = first input NB..PB, columns = second input NB..PB. K_p^y uses K_p^x's table,
# K_p^ry uses K_p^rx's table (as the code does).
_TABLE_X = ("M H H L L",
            "M M M L L",
            "L L L L L",
            "L L M M M",
            "L L H H M")
_TABLE_Z = ("L L L L L",
            "L M H M L",
            "L H H H L",
            "L M H M L",
            "L L L L L")
_TABLE_RX = ("L L L L L",
             "H L L L L",
             "H L L L H",
             "L L L L H",
             "L L L L L")
_TABLE_RZ = ("L H H H L",
             "L L L L L",
             "L L L L L",
             "L L L L L",
             "L H H H L")
RULE_TABLES = {"x": _TABLE_X, "y": _TABLE_X, "z": _TABLE_Z, "rx": _TABLE_RX, "ry": _TABLE_RX,
               "rz": _TABLE_RZ}


def rule_grid(axis: str) -> np.ndarray:
    """The rule table of ``axis``'s gain as a (5, 5) array of output-set indices (L=0, M=1, H=2)."""
    if axis not in RULE_TABLES:
        raise ParameterError(f"axis = {axis!r} is not allowed: choose from {list(AXES)}")
    return np.array([[OUTPUT_LABELS.index(v) for v in row.split()] for row in RULE_TABLES[axis]])


class FuzzyGainMap:
    """The six fuzzy inferences of Table I: six normalised predictions → six gains ``K_p``.

    Args:
        defuzzification: ``"weighted_average"`` (the paper) or ``"centroid"`` (the code).
        gain_max: the output maxima of Table I (6), [mm/N, deg/(N m)].
        resolution: universe points of the centroid.

    Call it with an array ``(..., 6)`` of predictions ``[Fx, Fy, Fz, Mx, My, Mz]`` in
    [-1, 1] (values outside are clipped by the shoulder sets); returns ``(..., 6)`` gains in
    the order of ``peginhole.axes.AXES``.
    """

    def __init__(self, defuzzification: str = "weighted_average", *,
                 gain_max: Sequence[float] = GAIN_MAX, resolution: int = 201) -> None:
        if defuzzification not in DEFUZZIFICATIONS:
            raise ParameterError(f"defuzzification = {defuzzification!r} is not allowed: "
                                 f"choose from {list(DEFUZZIFICATIONS)}")
        gmax = np.asarray(gain_max, dtype=float)
        if gmax.shape != (6,) or not np.all(np.isfinite(gmax)) or np.any(gmax <= 0):
            raise ParameterError(f"gain_max must be 6 positive numbers, got {gain_max!r}")
        self.defuzzification = defuzzification
        self.gain_max = gmax
        self.systems = {}
        for k, axis in enumerate(AXES):
            a, b = GAIN_INPUTS[axis]
            sets = [TriangularSets.uniform(-1.0, 1.0, 5, name=f"V_{c}", labels=INPUT_LABELS) for c in (a, b)]
            out = TriangularSets.uniform(0.0, gmax[k], 3, name=f"Kp_{axis}", labels=OUTPUT_LABELS)
            grid = rule_grid(axis)
            if defuzzification == "weighted_average":
                self.systems[axis] = FuzzySystem(RuleBase(sets), out.centres[grid], name=f"Kp_{axis}")
            else:
                self.systems[axis] = MamdaniSystem(sets, out, grid, resolution=resolution, name=f"Kp_{axis}")
        self._cols = {axis: tuple(WRENCH_CHANNELS.index(c) for c in GAIN_INPUTS[axis]) for axis in AXES}

    def gain(self, axis: str, v_first: np.ndarray | float, v_second: np.ndarray | float) -> np.ndarray:
        """One inference: ``K_p^axis`` from its two inputs (see ``GAIN_INPUTS``)."""
        if axis not in self.systems:
            raise ParameterError(f"axis = {axis!r} is not allowed: choose from {list(AXES)}")
        x = np.stack(np.broadcast_arrays(np.asarray(v_first, float), np.asarray(v_second, float)), axis=-1)
        return self.systems[axis](x)

    def __call__(self, predictions: np.ndarray | Sequence[float]) -> np.ndarray:
        p = np.asarray(predictions, dtype=float)
        if p.ndim == 0 or p.shape[-1] != 6:
            raise ParameterError(f"predictions must have 6 entries (Fx..Mz) on the last axis, got shape {p.shape}")
        if not np.all(np.isfinite(p)):
            raise ParameterError("predictions must be finite")
        return np.stack([self.systems[axis](p[..., list(self._cols[axis])]) for axis in AXES], axis=-1)

    def __repr__(self) -> str:
        return f"FuzzyGainMap({self.defuzzification!r}, gain_max={self.gain_max.tolist()})"
