"""Tile coding: sparse binary features over a box of continuous inputs.

Paper 001 (Hou et al., section IV-B-2) learns its general value functions as linear
functions of tile-coded state features: "For every dimension of the state, ten tilings are
used and every dimension is hashed to a vector of 1024 dimensions" (after refs. [29], [30]).
This module is the one tile coder of the package (Sutton & Barto, *Reinforcement Learning:
An Introduction*, 2nd ed., section 9.5.4).

How an input becomes features
-----------------------------
Each input ``j`` has a range ``[low_j, high_j]`` divided into ``bins_j`` tiles of width
``w_j = (high_j - low_j) / bins_j``. A *tiling* is such a grid over a group of inputs;
``n_tilings`` copies of the grid are laid over each other, each displaced by a different
fraction of a tile width. For tiling ``k`` and input ``j`` the displacement is

    o_kj = ((k * u_j) mod n_tilings) / n_tilings      (in tile widths, in [0, 1))

with the *asymmetric displacement vector* ``u`` of Sutton & Barto (``u = 1, 3, 5, ...``, the
first odd numbers). An input ``x`` falls into tile ``floor((x_j - low_j) / w_j + o_kj)`` of
tiling ``k`` along input ``j``; every tiling has ``bins_j + 1`` tiles along input ``j`` so
that the displaced grids still cover the whole range, ``high_j`` included. Exactly one tile
per tiling is active, so a point activates ``n_tilings`` tiles per group, and two points
share more tiles the closer they are (a shift of ``m / n_tilings`` tile widths along one
input changes exactly ``m`` of the ``n_tilings`` tiles, for ``m < n_tilings``). Tiles are
half-open intervals ``[lo, hi)``; the top edge ``x = high`` is coded like a point just below
it, so in the undisplaced tiling (``k = 0``) the last tile along each input is never
active (a few unused features, in exchange for continuity at the edge).

One refinement of the textbook rule: Sutton & Barto ask for ``n_tilings`` a power of two,
so that every odd ``u_j`` is coprime with it and each input sees ``n_tilings`` distinct
displacements. The paper uses ten tilings; with ``u = 1, 3, 5, ...`` the third input
(``u = 5``) would then see only two distinct displacements (0 and 0.5). The displacement
vector here is therefore *the first odd numbers coprime with n_tilings*: ``1, 3, 5, 7, ...``
for a power of two (the textbook vector, unchanged) and ``1, 3, 7, 9, 11, 13`` for ten
tilings over six inputs.

Groups and hashing
------------------
By default all inputs are tiled jointly (one group). ``groups`` tiles subsets of inputs
separately, each group with its own ``n_tilings`` tilings and its own block of the feature
vector; :meth:`TileCoder.per_dimension` makes one group per input, which is one reading of
the paper's "for every dimension of the state, ten tilings ... every dimension is hashed to
a vector of 1024 dimensions" (the other reading, one joint tiling of all six inputs hashed
into 1024 entries, is ``TileCoder(low, high, bins, 10, memory_size=1024)``; see
``docs/gvf.md``).

``memory_size`` bounds the size of each group's block. When the group's tiles fit into it
(``n_tilings * prod(bins_j + 1) <= memory_size``) the indices are the exact, collision-free
tile numbers and the rest of the block stays unused. Otherwise the tile coordinates are
hashed into ``memory_size`` entries with a fixed integer hash: deterministic, independent of
the order in which points are visited (unlike the index hash table of Sutton's ``tiles3``,
which numbers tiles in order of first visit), and vectorised. Different tiles may then share
an entry (a hash collision); :meth:`TileCoder.dense` counts such an entry twice, so
``dense(x) @ w == w[indices(x)].sum()`` always holds.

Everything is vectorised over leading batch dimensions; Python loops run only over groups
and inputs. There is no randomness anywhere in this module.
"""

from __future__ import annotations

from collections.abc import Sequence
from math import gcd

import numpy as np

from peginhole.config import ParameterError

__all__ = ["TileCoder", "asymmetric_displacement"]

# splitmix64 constants (Steele, Lea & Flood 2014): a cheap integer hash with full avalanche,
# so neighbouring tile coordinates land on unrelated memory entries
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)


def asymmetric_displacement(n_inputs: int, n_tilings: int) -> np.ndarray:
    """The first ``n_inputs`` odd integers coprime with ``n_tilings`` (see module docstring).

    For a power-of-two ``n_tilings`` this is Sutton & Barto's ``1, 3, 5, ...``.
    """
    _check_count("n_inputs", n_inputs)
    _check_count("n_tilings", n_tilings)
    u: list[int] = []
    k = 1
    while len(u) < n_inputs:
        if gcd(k, n_tilings) == 1:
            u.append(k)
        k += 2
    return np.array(u, dtype=np.int64)


class TileCoder:
    """Several displaced tilings over a box of continuous inputs (Sutton & Barto 9.5.4).

    Args:
        low, high: per-input range ends (``low_j < high_j``), in the inputs' own units. A
            scalar applies to every input only if ``bins`` or the other end gives the count.
        bins: tiles per input across its range (an integer >= 1, or one per input).
        n_tilings: number of displaced tilings per group (the paper: 10).
        groups: tuples of input positions tiled jointly, each with its own tilings and
            feature block; default: one group of all inputs.
        memory_size: entries per group block; hashed if the group's tiles do not fit.
            ``None`` = exactly the group's tile count (never hashed).
        out_of_range: ``"raise"`` (default) rejects an input outside ``[low_j, high_j]``
            with a one-line error; ``"clip"`` clips it to the range (for sensor signals
            that may overshoot a normalisation range).
        names: optional input names, used in error messages (default ``x[0], x[1], ...``).
    """

    def __init__(self, low: Sequence[float] | float, high: Sequence[float] | float,
                 bins: Sequence[int] | int, n_tilings: int = 8, *,
                 groups: Sequence[Sequence[int]] | None = None,
                 memory_size: int | None = None, out_of_range: str = "raise",
                 names: Sequence[str] | None = None) -> None:
        _check_count("n_tilings", n_tilings)
        lo = np.atleast_1d(np.asarray(low, dtype=float))
        hi = np.atleast_1d(np.asarray(high, dtype=float))
        b = np.atleast_1d(np.asarray(bins))
        d = max(lo.size, hi.size, b.size)
        for name, arr in (("low", lo), ("high", hi), ("bins", b)):
            if arr.ndim != 1 or arr.size not in (1, d):
                raise ParameterError(
                    f"{name} has {arr.size} entries but the inputs number {d}: give one per "
                    f"input or a single value")
        lo, hi = np.broadcast_to(lo, (d,)).copy(), np.broadcast_to(hi, (d,)).copy()
        b = np.broadcast_to(b, (d,)).copy()
        if names is None:
            names = tuple(f"x[{j}]" for j in range(d))
        else:
            names = tuple(str(n) for n in names)
            if len(names) != d:
                raise ParameterError(f"names has {len(names)} entries for {d} inputs")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise ParameterError(f"low and high must be finite, got low={lo.tolist()}, "
                                 f"high={hi.tolist()}")
        bad = np.flatnonzero(~(lo < hi))
        if bad.size:
            j = int(bad[0])
            raise ParameterError(f"range of {names[j]} must have low < high, got "
                                 f"[{lo[j]!r}, {hi[j]!r}]")
        if b.dtype.kind not in "iu" or np.any(b < 1):
            raise ParameterError(f"bins must be integers >= 1, got {b.tolist()}")
        if out_of_range not in ("raise", "clip"):
            raise ParameterError(f"out_of_range = {out_of_range!r} is not allowed: choose "
                                 f"from ['raise', 'clip']")
        if memory_size is not None:
            _check_count("memory_size", memory_size)
        groups = self._check_groups(groups, d)

        self.low, self.high = lo, hi
        self.bins = b.astype(np.int64)
        self.n_tilings = int(n_tilings)
        self.names = names
        self.out_of_range = out_of_range
        self.memory_size = None if memory_size is None else int(memory_size)
        self.groups = groups
        for arr in (self.low, self.high, self.bins):
            arr.flags.writeable = False

        # per group: displacements (n_tilings, d_g) in tile widths, tiles per tiling, block
        self._offsets: list[np.ndarray] = []
        self._strides: list[np.ndarray] = []
        self._tiles_per_tiling: list[int] = []
        self._hashed: list[bool] = []
        self._block_start: list[int] = []
        self._gidx = [np.array(g, dtype=np.intp) for g in groups]
        self._gbins = [self.bins[list(g)] for g in groups]
        self._k = np.arange(self.n_tilings, dtype=np.int64)
        self._s_top = np.nextafter(self.bins.astype(float), 0.0)
        start = 0
        k = np.arange(self.n_tilings, dtype=np.int64)[:, None]
        for g in groups:
            u = asymmetric_displacement(len(g), self.n_tilings)
            self._offsets.append(((k * u[None, :]) % self.n_tilings) / self.n_tilings)
            sizes = self.bins[list(g)] + 1
            # C-order strides of the (bins + 1)-per-input grid of one tiling
            self._strides.append(np.concatenate([np.cumprod(sizes[::-1])[::-1][1:], [1]]))
            n_tiles = int(np.prod(sizes))
            self._tiles_per_tiling.append(n_tiles)
            direct = self.n_tilings * n_tiles
            hashed = self.memory_size is not None and direct > self.memory_size
            self._hashed.append(hashed)
            self._block_start.append(start)
            start += direct if self.memory_size is None else self.memory_size
        self.n_features = start

    @classmethod
    def per_dimension(cls, low: Sequence[float], high: Sequence[float],
                      bins: Sequence[int] | int, n_tilings: int = 10, *,
                      memory_size: int | None = 1024, out_of_range: str = "raise",
                      names: Sequence[str] | None = None) -> TileCoder:
        """One group per input: the paper's "for every dimension ... ten tilings ... hashed
        to a vector of 1024 dimensions" (section IV-B-2), read as separate 1-D tilings."""
        d = max(np.size(low), np.size(high), np.size(bins))
        return cls(low, high, bins, n_tilings, groups=[(j,) for j in range(d)],
                   memory_size=memory_size, out_of_range=out_of_range, names=names)

    @property
    def n_inputs(self) -> int:
        return int(self.low.size)

    @property
    def n_active(self) -> int:
        """Active tiles per point: one per tiling per group."""
        return self.n_tilings * len(self.groups)

    @property
    def hashed(self) -> tuple[bool, ...]:
        """Per group: are its tiles hashed into ``memory_size`` entries (collisions possible)?"""
        return tuple(self._hashed)

    def displacement(self, group: int = 0) -> np.ndarray:
        """Displacements of every tiling of ``group``, shape ``(n_tilings, len(group))``,
        in tile widths (fractions in ``[0, 1)``)."""
        return self._offsets[group].copy()

    # ALGO LOGIC: tile indices
    def indices(self, x: np.ndarray | Sequence[float]) -> np.ndarray:
        """Active feature indices, shape ``x.shape[:-1] + (n_active,)`` (int64).

        Entry ``g * n_tilings + k`` is the active tile of tiling ``k`` of group ``g``;
        unhashed indices of different tilings and groups never coincide.
        """
        s = self._scaled(x)
        out = np.empty(s.shape[:-1] + (self.n_active,), dtype=np.int64)
        for gi in range(len(self.groups)):
            # coords[..., k, j]: tile of tiling k along input g[j]
            coords = np.floor(s[..., None, self._gidx[gi]] + self._offsets[gi]).astype(np.int64)
            # the scaled input is < bins and the offsets are < 1; the clip only guards
            # against rounding, it never moves a point by a whole tile
            np.clip(coords, 0, self._gbins[gi], out=coords)
            block = slice(gi * self.n_tilings, (gi + 1) * self.n_tilings)
            if self._hashed[gi]:
                out[..., block] = self._block_start[gi] + _hash(coords, self.memory_size)
            else:
                tile = coords @ self._strides[gi]
                out[..., block] = (self._block_start[gi] + self._k * self._tiles_per_tiling[gi]
                                   + tile)
        return out

    __call__ = indices

    def dense(self, x: np.ndarray | Sequence[float]) -> np.ndarray:
        """Dense feature vector(s), shape ``x.shape[:-1] + (n_features,)``.

        Entry ``i`` counts how many active tiles map to feature ``i`` (1 for every active
        feature unless two tiles collide in a hashed block), so ``dense(x) @ w`` equals
        ``w[indices(x)].sum(-1)``.
        """
        idx = self.indices(x)
        flat = idx.reshape(-1, self.n_active)
        out = np.zeros((flat.shape[0], self.n_features))
        rows = np.repeat(np.arange(flat.shape[0]), self.n_active)
        np.add.at(out, (rows, flat.ravel()), 1.0)
        return out.reshape(idx.shape[:-1] + (self.n_features,))

    # boilerplate: validation
    def _scaled(self, x: np.ndarray | Sequence[float]) -> np.ndarray:
        """``x`` in tile widths from ``low`` (``0 .. bins``), after validation."""
        try:
            a = np.asarray(x, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError(f"tile coder input must be an array of numbers, got "
                                 f"{x!r}") from None
        if a.ndim == 0 or a.shape[-1] != self.n_inputs:
            raise ParameterError(f"tile coder input must have {self.n_inputs} inputs on its "
                                 f"last axis, got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            bad = np.argwhere(~np.isfinite(a))[0]
            raise ParameterError(f"{self.names[bad[-1]]} must be finite, got "
                                 f"{float(a[tuple(bad)])!r}")
        if self.out_of_range == "clip":
            a = np.clip(a, self.low, self.high)
        else:
            outside = (a < self.low) | (a > self.high)
            if np.any(outside):
                bad = np.argwhere(outside)[0]
                j = int(bad[-1])
                raise ParameterError(
                    f"{self.names[j]} = {float(a[tuple(bad)])!r} is outside its tile-coding "
                    f"range [{float(self.low[j])!r}, {float(self.high[j])!r}] "
                    f"(use out_of_range='clip' to clip)")
        s = (a - self.low) / (self.high - self.low) * self.bins
        # tiles are half-open [lo, hi); the top edge x = high joins the tiles just below it
        # in every tiling, instead of opening a tile of zero width of its own in the
        # undisplaced tiling (which clipped, saturated signals would otherwise all land in)
        return np.minimum(s, self._s_top)

    @staticmethod
    def _check_groups(groups: Sequence[Sequence[int]] | None,
                      d: int) -> tuple[tuple[int, ...], ...]:
        if groups is None:
            return (tuple(range(d)),)
        out = []
        for g in groups:
            try:
                g = tuple(int(j) for j in g)
            except (TypeError, ValueError):
                raise ParameterError(f"groups must be sequences of input positions, got "
                                     f"{groups!r}") from None
            if not g or any(not 0 <= j < d for j in g) or len(set(g)) != len(g):
                raise ParameterError(f"group {g!r} must list distinct input positions in "
                                     f"[0, {d - 1}]")
            out.append(g)
        if not out:
            raise ParameterError("groups must not be empty")
        return tuple(out)

    def __repr__(self) -> str:
        return (f"TileCoder({self.n_inputs} inputs, bins={self.bins.tolist()}, "
                f"n_tilings={self.n_tilings}, groups={len(self.groups)}, "
                f"n_features={self.n_features}, hashed={self.hashed})")


def _hash(coords: np.ndarray, memory_size: int) -> np.ndarray:
    """Hash ``coords[..., k, :]`` (tiling ``k``'s tile coordinates) into ``[0, memory_size)``.

    The tiling number is hashed in too, so the same coordinates in two tilings (which are
    different tiles) land on unrelated entries.
    """
    k = np.arange(coords.shape[-2], dtype=np.uint64)[:, None]
    h = np.broadcast_to(k, coords.shape[:-1] + (1,))[..., 0].astype(np.uint64)
    for j in range(coords.shape[-1]):
        h = _splitmix(h ^ (coords[..., j].astype(np.uint64) * _GOLDEN))
    return (h % np.uint64(memory_size)).astype(np.int64)


def _splitmix(z: np.ndarray) -> np.ndarray:
    # uint64 array arithmetic wraps modulo 2**64, which is what the hash wants
    z = z + _GOLDEN
    z = (z ^ (z >> np.uint64(30))) * _MIX1
    z = (z ^ (z >> np.uint64(27))) * _MIX2
    return z ^ (z >> np.uint64(31))


def _check_count(name: str, value: object) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ParameterError(f"{name} = {value!r} must be an integer >= 1")
