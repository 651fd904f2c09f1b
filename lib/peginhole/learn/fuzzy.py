"""The one fuzzy-inference mechanism of the package.

Every fuzzy system in the three papers is built from the same three pieces:

- :class:`TriangularSets` -- N triangular membership sets over one input. The centres
  ``c_0 < c_1 < ... < c_{N-1}`` span the input range; set ``k`` rises linearly from
  ``c_{k-1}`` to 1 at ``c_k`` and falls to 0 at ``c_{k+1}``. The two end sets are shoulders:
  an input outside ``[c_0, c_{N-1}]`` is clipped to the range, so it fully belongs to the
  nearest end set. Neighbouring triangles overlap so that, at any input, at most two sets
  fire and their memberships sum to exactly 1 (a "partition of unity").
- :class:`RuleBase` -- one rule per combination of per-input sets (a full grid,
  ``prod(N_i)`` rules). The firing strength of a rule is the product of its inputs'
  memberships (product t-norm), normalised so that the strengths of all rules sum to 1:
  ``phi_i = w_i / sum_j w_j`` (the normalised premise strength ``phi_i`` of paper 000,
  eqs. 3-5). Rules are numbered in C order: with two inputs, rule ``i * N_1 + j`` is
  "input 0 is set i AND input 1 is set j", i.e. row i, column j of a printed rule table.
- :class:`FuzzySystem` -- a rule base with one crisp consequent per rule, defuzzified by
  the weighted average ``y = sum_i phi_i c_i / sum_i phi_i`` (zero-order Takagi-Sugeno).
  Paper 000's two-layer reward (Table 2) is three of these; fuzzy Q-learning uses the rule
  base's ``phi`` directly (:mod:`peginhole.learn.fql`).
- :class:`MamdaniSystem` -- the same premises with min t-norm, output *sets* per rule, min
  implication, max aggregation and centroid defuzzification (scikit-fuzzy's defaults, used
  by the public code of paper 001 for its gain map). With crisp consequents at the output
  sets' centres, :class:`FuzzySystem` is the weighted-average defuzzification the paper
  itself describes (section III-B step 3); notebook 03 shows both.

Because the sets are a partition of unity and the t-norm is the product, the weighted
average is multilinear interpolation of the consequent grid between the set centres: a
rule base whose consequents are a linear function of the centres reproduces that function
exactly everywhere inside the range. That is what the tests check.

Everything is vectorised over leading batch dimensions; the only Python loops run over
*inputs* (two for every system in these papers), never over rules or samples.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from peginhole.config import ParameterError, finite_array

__all__ = ["FuzzySystem", "MamdaniSystem", "RuleBase", "TriangularSets"]


class TriangularSets:
    """N triangular membership sets over one input, shoulders at both ends.

    Args:
        centres: strictly increasing set centres ``c_0 < ... < c_{N-1}`` (N >= 2), in the
            input's own unit. ``c_0`` and ``c_{N-1}`` are the ends of the input range.
        name: the input's name, used in error messages.
        labels: optional names of the sets (e.g. ``("VB", "B", "N", "G", "VG")``).
    """

    def __init__(self, centres: Sequence[float], *, name: str = "x",
                 labels: Sequence[str] | None = None) -> None:
        c = np.asarray(centres, dtype=float)
        if c.ndim != 1 or c.size < 2:
            raise ParameterError(
                f"{name}: centres must be a 1-D sequence of at least 2 numbers, got {centres!r}")
        if not np.all(np.isfinite(c)):
            raise ParameterError(f"{name}: centres must be finite, got {centres!r}")
        if not np.all(np.diff(c) > 0):
            raise ParameterError(f"{name}: centres must be strictly increasing, got {centres!r}")
        if labels is not None:
            labels = tuple(labels)
            if len(labels) != c.size:
                raise ParameterError(f"{name}: {len(labels)} labels for {c.size} sets")
        self.name = name
        self.centres = c
        self.centres.flags.writeable = False
        self.labels = labels
        self._width = np.diff(c)

    @classmethod
    def uniform(cls, lo: float, hi: float, n: int = 5, *, name: str = "x",
                labels: Sequence[str] | None = None) -> TriangularSets:
        """``n`` equally spaced sets whose end centres are ``lo`` and ``hi``."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
            raise ParameterError(f"{name}: number of sets n = {n!r} must be an integer >= 2")
        if not (np.isfinite(lo) and np.isfinite(hi)) or not lo < hi:
            raise ParameterError(f"{name}: range [{lo!r}, {hi!r}] must be finite with lo < hi")
        return cls(np.linspace(lo, hi, int(n)), name=name, labels=labels)

    @property
    def n(self) -> int:
        """Number of sets."""
        return int(self.centres.size)

    @property
    def range(self) -> tuple[float, float]:
        """The input range ``(c_0, c_{N-1})``; inputs outside are clipped to it."""
        return float(self.centres[0]), float(self.centres[-1])

    def index(self, label: str) -> int:
        """Position of the set called ``label``."""
        if self.labels is None or label not in self.labels:
            raise ParameterError(f"{self.name}: no set called {label!r} (sets: {self.labels})")
        return self.labels.index(label)

    def __call__(self, x: np.ndarray | float) -> np.ndarray:
        """Memberships of ``x`` in every set, shape ``x.shape + (N,)``; each row sums to 1."""
        x = finite_array(x, self.name)
        c = self.centres
        xc = np.clip(x, c[0], c[-1])
        # k = left centre of the interval holding x; the last centre belongs to the last interval
        k = np.clip(np.searchsorted(c, xc, side="right") - 1, 0, c.size - 2)
        t = (xc - c[k]) / self._width[k]
        mu = np.zeros(x.shape + (c.size,))
        np.put_along_axis(mu, k[..., None], (1.0 - t)[..., None], axis=-1)
        np.put_along_axis(mu, k[..., None] + 1, t[..., None], axis=-1)
        return mu

    def __repr__(self) -> str:
        return f"TriangularSets({self.name!r}, centres={self.centres.tolist()})"


class RuleBase:
    """A full grid of rules over several inputs (product t-norm, normalised strengths).

    Args:
        inputs: one :class:`TriangularSets` per input, in the order the state vector
            lists them.
    """

    def __init__(self, inputs: Sequence[TriangularSets]) -> None:
        inputs = tuple(inputs)
        if not inputs or not all(isinstance(s, TriangularSets) for s in inputs):
            raise ParameterError("inputs must be a non-empty sequence of TriangularSets")
        self.inputs = inputs
        self.shape = tuple(s.n for s in inputs)
        self.n_rules = int(np.prod(self.shape))

    @property
    def n_inputs(self) -> int:
        return len(self.inputs)

    def firing(self, x: np.ndarray | Sequence[float]) -> np.ndarray:
        """Normalised firing strengths ``phi``, shape ``x.shape[:-1] + (n_rules,)``.

        ``x`` has the inputs on its last axis (``x[..., k]`` is input ``k``).
        """
        x = np.asarray(x, dtype=float)
        if x.ndim == 0 or x.shape[-1] != self.n_inputs:
            raise ParameterError(
                f"state must have {self.n_inputs} inputs "
                f"({', '.join(s.name for s in self.inputs)}) on its last axis, got shape {x.shape}")
        w = self.inputs[0](x[..., 0])
        for k in range(1, self.n_inputs):
            mu = self.inputs[k](x[..., k])
            w = (w[..., :, None] * mu[..., None, :]).reshape(x.shape[:-1] + (-1,))
        # with partition-of-unity sets the sum is already 1 up to rounding; normalising makes
        # phi exact for eqs. 3-5 and keeps the contract if other set shapes are ever added
        return w / w.sum(axis=-1, keepdims=True)

    def rule_index(self, *set_indices: int) -> int:
        """Number of the rule "input 0 is set i0 AND input 1 is set i1 ..." (C order)."""
        return int(np.ravel_multi_index(set_indices, self.shape))

    def __repr__(self) -> str:
        return f"RuleBase({', '.join(s.name for s in self.inputs)}; {self.n_rules} rules)"


class FuzzySystem:
    """A rule base with crisp consequents, defuzzified by the weighted average.

    Args:
        rule_base: the premises.
        consequents: one value per rule, either flat ``(n_rules,)`` in rule order or as a
            grid of shape ``rule_base.shape`` (row = set of input 0, column = set of
            input 1, as a printed rule table). A trailing axis gives vector outputs.
        name: the output's name, used in error messages and ``repr``.
    """

    def __init__(self, rule_base: RuleBase, consequents: np.ndarray | Sequence, *,
                 name: str = "y") -> None:
        c = np.asarray(consequents, dtype=float)
        if c.shape[:rule_base.n_inputs] == rule_base.shape:
            c = c.reshape((rule_base.n_rules,) + c.shape[rule_base.n_inputs:])
        if c.ndim == 0 or c.shape[0] != rule_base.n_rules:
            raise ParameterError(
                f"{name}: consequents of shape {np.shape(consequents)} do not match "
                f"{rule_base.n_rules} rules (grid {rule_base.shape})")
        if not np.all(np.isfinite(c)):
            raise ParameterError(f"{name}: consequents must be finite")
        self.rule_base = rule_base
        self.consequents = c
        self.consequents.flags.writeable = False
        self.name = name

    def __call__(self, x: np.ndarray | Sequence[float]) -> np.ndarray:
        """Defuzzified output ``sum_i phi_i(x) c_i`` (``phi`` already sums to 1)."""
        phi = self.rule_base.firing(x)
        return np.tensordot(phi, self.consequents, axes=([-1], [0]))

    def __repr__(self) -> str:
        return f"FuzzySystem({self.name!r}, {self.rule_base!r})"



class MamdaniSystem:
    """Min/max inference with output sets and centroid defuzzification.

    For input ``x``: rule ``i`` fires with ``w_i = min_k mu_{k, i_k}(x_k)`` (min t-norm, as
    scikit-fuzzy's ``&``); it clips its output set at ``w_i`` (min implication); the clipped
    sets are combined by ``max``; the output is the centroid of that aggregate over a grid of
    ``resolution`` points spanning the output sets' range.

    Args:
        inputs: one :class:`TriangularSets` per input.
        output: the output sets (their range is the output's universe).
        rules: per rule, the index of its output set; flat ``(n_rules,)`` in rule order or a
            grid of shape ``(N_0, N_1, ...)`` (rows = sets of input 0, as a printed table).
        resolution: number of universe points for the centroid (>= 3).
        name: the output's name.
    """

    def __init__(self, inputs: Sequence[TriangularSets], output: TriangularSets,
                 rules: np.ndarray | Sequence, *, resolution: int = 201, name: str = "y") -> None:
        self.rule_base = RuleBase(inputs)
        if not isinstance(output, TriangularSets):
            raise ParameterError(f"{name}: output must be TriangularSets")
        r = np.asarray(rules)
        if r.shape == self.rule_base.shape:
            r = r.reshape(-1)
        if r.shape != (self.rule_base.n_rules,) or not np.issubdtype(r.dtype, np.integer) \
                or np.any(r < 0) or np.any(r >= output.n):
            raise ParameterError(f"{name}: rules must give one output set index in [0, {output.n - 1}] "
                                 f"for each of the {self.rule_base.n_rules} rules")
        if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer)) or resolution < 3:
            raise ParameterError(f"{name}: resolution = {resolution!r} must be an integer >= 3")
        self.output = output
        self.rules = r.astype(int)
        self.rules.flags.writeable = False
        self.name = name
        lo, hi = output.range
        self.universe = np.linspace(lo, hi, int(resolution))
        self._out_mu = output(self.universe).T  # (n_out_sets, resolution)

    def strengths(self, x: np.ndarray | Sequence[float]) -> np.ndarray:
        """Min t-norm firing strengths (not normalised), shape ``x.shape[:-1] + (n_rules,)``."""
        x = np.asarray(x, dtype=float)
        rb = self.rule_base
        if x.ndim == 0 or x.shape[-1] != rb.n_inputs:
            raise ParameterError(f"{self.name}: state must have {rb.n_inputs} inputs on its last axis, "
                                 f"got shape {x.shape}")
        w = rb.inputs[0](x[..., 0])
        for k in range(1, rb.n_inputs):
            mu = rb.inputs[k](x[..., k])
            w = np.minimum(w[..., :, None], mu[..., None, :]).reshape(x.shape[:-1] + (-1,))
        return w

    def __call__(self, x: np.ndarray | Sequence[float]) -> np.ndarray:
        """Centroid of the max-aggregated, min-clipped output sets."""
        w = self.strengths(x)
        n_out = self.output.n
        # strongest rule per output set (max aggregation of sets with equal shape)
        per_set = np.stack([np.max(np.where(self.rules == k, w, 0.0), axis=-1) for k in range(n_out)],
                           axis=-1)
        agg = np.max(np.minimum(per_set[..., :, None], self._out_mu), axis=-2)
        area = agg.sum(axis=-1)
        return (agg @ self.universe) / area

    def __repr__(self) -> str:
        return f"MamdaniSystem({self.name!r}, {self.rule_base!r})"
