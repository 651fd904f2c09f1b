"""Hole-direction classifier of Zou et al. (paper 000, section III-A-2, Table 1).

The searching phase of paper 000 presses the peg on the hole surface at offsets on a grid
around the hole centre, records the wrist wrench and the peg position
``{Fx, Fy, Fz, Mx, My, Mz, Px, Py, Pz}``, labels every sample with one of four moves by the
paper's diagonal rules on ``(Px, Py)``, and trains a scikit-learn ``MLPClassifier`` on
``[Fx, Fy, Mx, My]`` (hidden layers (100, 50), Adam, ReLU). At search time the classifier maps
the live wrench to the next 0.5 mm move (:mod:`peginhole.control.search`).

This module holds everything of that pipeline that needs no simulator:

- :func:`direction_labels` -- the four labelling rules, vectorised, with a stated tie rule;
- :class:`DirectionDataset` -- the sample table, validated, saved as ``.npz`` or ``.csv``;
- :func:`train_direction_mlp` -- the classifier with a stratified held-out split;
- :func:`evaluate` -- Table 1 (per-label precision / recall / F1), accuracy, confusion matrix;
- :func:`learning_curve` -- held-out accuracy against the size of the training set
  (:func:`curve_below_split`: at the sizes a split allows);
- :func:`direction_field` -- predicted labels laid out on the collection grid.

Units are SI throughout: forces [N], moments [N m], positions [m].

Label codes and directions. ``Px, Py`` are the peg position relative to the hole centre
(paper: "the peg positions with respect to the hole center"), so each label is the move that
brings the peg towards the hole: *up* is +y, *down* is -y, *left* is -x, *right* is +x, all in
the base frame in which the wrench is expressed. The integer codes follow the order in which
the paper states the rules (0 up, 1 down, 2 left, 3 right); the authors' public search code
indexes its move table the same way (``move[0] = +y, move[1] = -y, move[2] = -x,
move[3] = +x``), so Table 1's label numbers are read in that order too.
"""

from __future__ import annotations

import hashlib
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from sklearn.exceptions import ConvergenceWarning
from sklearn.metrics import confusion_matrix, precision_recall_fscore_support
from sklearn.model_selection import train_test_split
from sklearn.neural_network import MLPClassifier
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import FunctionTransformer, StandardScaler

from peginhole.config import ParameterError, check_range
from peginhole.seeding import spawn_seeds
from peginhole.tables import markdown_table

# ----------------------------------------------------------------------------- label semantics
UP, DOWN, LEFT, RIGHT = 0, 1, 2, 3
LABEL_NAMES: tuple[str, ...] = ("up", "down", "left", "right")
N_LABELS = len(LABEL_NAMES)

COLUMNS: tuple[str, ...] = ("Fx", "Fy", "Fz", "Mx", "My", "Mz", "Px", "Py", "Pz")
"""Sample columns, paper 000 section III-A-2: wrench [N, N m] in the base frame, then the peg
position [m] relative to the hole centre."""
COLUMN_UNITS: tuple[str, ...] = ("N", "N", "N", "N m", "N m", "N m", "m", "m", "m")
FEATURES: tuple[str, ...] = ("Fx", "Fy", "Mx", "My")
"""The classifier's inputs (paper: "The input is [Fx, Fy, Mx, My]")."""
WRENCH_FEATURE_INDEX = (0, 1, 3, 4)
"""Positions of :data:`FEATURES` inside a wrench ``[Fx, Fy, Fz, Mx, My, Mz]``."""



# ----------------------------------------------------------------------------- ALGO LOGIC: labels
def direction_labels(px, py) -> np.ndarray:
    """Label each peg offset with the move towards the hole (paper 000, section III-A-2).

    The paper's four rules, with ``P`` the peg position relative to the hole centre:

    - ``Py <  Px and Py <  -Px``  -> move up    (0)
    - ``Py >= Px and Py >= -Px``  -> move down  (1)
    - ``Py > -Px and Py <   Px``  -> move left  (2)
    - ``Py >  Px and Py <  -Px``  -> move right (3)

    Tie rule. As written, the rules give the two upper diagonals ``Py = |Px|`` and the centre
    to *down* and leave the two lower diagonals ``Py = -|Px| < 0`` unlabelled. We keep the
    paper's rules wherever they decide, and give the lower diagonals to *up* -- the mirror image
    (y -> -y) of the paper's own choice of a vertical move on the upper diagonals. So on every
    diagonal the vertical move wins, and the centre ``(0, 0)`` is *down*. Every point gets
    exactly one label.

    Args:
        px, py: peg offsets [m] (any broadcast-compatible shapes), finite.

    Returns:
        Integer labels (``int64``) of the broadcast shape.
    """
    px = np.asarray(px, dtype=float)
    py = np.asarray(py, dtype=float)
    if not (np.all(np.isfinite(px)) and np.all(np.isfinite(py))):
        raise ParameterError("px, py must be finite (got NaN or inf)")
    px, py = np.broadcast_arrays(px, py)
    ax = np.abs(px)
    labels = np.empty(px.shape, dtype=np.int64)
    # the paper's rules rewritten with |Px|; the order of assignment implements the tie rule
    labels[px > np.abs(py)] = LEFT
    labels[px < -np.abs(py)] = RIGHT
    labels[py <= -ax] = UP                 # paper: strict; the lower diagonals join up
    labels[py >= ax] = DOWN                # paper's rule, incl. upper diagonals and centre
    return labels


def grid_offsets(half_range: float = 0.010, spacing: float = 0.0002) -> np.ndarray:
    """The collection grid of paper 000: offsets within ±``half_range`` in ``spacing`` steps.

    The paper's grid is ±10 mm at 0.2 mm (101 × 101 points). Nodes are integer multiples of
    ``spacing``, so the grid is exactly symmetric and its diagonals satisfy ``Py = ±Px``
    exactly (which the tie rule of :func:`direction_labels` then decides).

    Args:
        half_range: half width of the square grid [m], > 0.
        spacing: distance between neighbouring nodes [m], > 0; ``half_range`` must be a
            whole multiple of it.

    Returns:
        ``(n*n, 2)`` offsets ``[Px, Py]`` [m], row-major: ``Px`` varies fastest.
    """
    if not (np.isfinite(half_range) and half_range > 0):
        raise ParameterError(f"half_range = {half_range!r} must be > 0 [m]")
    if not (np.isfinite(spacing) and spacing > 0):
        raise ParameterError(f"spacing = {spacing!r} must be > 0 [m]")
    k = half_range / spacing
    n_half = int(round(k))
    if n_half < 1 or abs(k - n_half) > 1e-9 * max(1.0, k):
        raise ParameterError(
            f"half_range = {half_range!r} must be a whole positive multiple of spacing = {spacing!r}")
    ticks = np.arange(-n_half, n_half + 1) * spacing
    gx, gy = np.meshgrid(ticks, ticks)
    return np.column_stack([gx.ravel(), gy.ravel()])


# ----------------------------------------------------------------------------- dataset
@dataclass(frozen=True, eq=False)
class DirectionDataset:
    """Samples ``{Fx, Fy, Fz, Mx, My, Mz, Px, Py, Pz}`` with their direction labels.

    Args:
        data: ``(n, 9)`` float array in the order of :data:`COLUMNS` (SI units), finite.
        labels: ``(n,)`` integer labels in ``0..3``; ``None`` labels the samples from
            ``Px, Py`` by :func:`direction_labels`.
        meta: free-form provenance (e.g. seed, grid spacing, noise model) saved with the data;
            values must be numbers or strings.

    Store the *commanded* grid offsets as ``Px, Py`` (or pass ``labels`` made from them): a
    measured position a few µm off the node would move diagonal samples across the tie rule
    of :func:`direction_labels`.
    """

    data: np.ndarray
    labels: np.ndarray | None = None
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        data = np.asarray(self.data)
        if data.ndim != 2 or data.shape[1] != len(COLUMNS):
            raise ParameterError(
                f"data must have shape (n, {len(COLUMNS)}) with columns {', '.join(COLUMNS)}; "
                f"got shape {data.shape}")
        if not np.issubdtype(data.dtype, np.number):
            raise ParameterError(f"data must be numeric, got dtype {data.dtype}")
        data = data.astype(float)
        bad = ~np.isfinite(data)
        if bad.any():
            row, col = np.argwhere(bad)[0]
            raise ParameterError(
                f"data has {int(bad.sum())} non-finite value(s), first at row {row} column {COLUMNS[col]}")
        if self.labels is None:
            labels = direction_labels(data[:, 6], data[:, 7])
        else:
            labels = np.asarray(self.labels)
            if labels.shape != (data.shape[0],):
                raise ParameterError(f"labels must have shape ({data.shape[0]},), got {labels.shape}")
            if labels.size and (not np.issubdtype(labels.dtype, np.integer)):
                if not np.all(np.isfinite(labels)) or np.any(labels != np.round(labels)):
                    raise ParameterError("labels must be integers in 0..3")
            labels = labels.astype(np.int64)
            if labels.size and (labels.min() < 0 or labels.max() >= N_LABELS):
                raise ParameterError(
                    f"labels must be in 0..{N_LABELS - 1}, got values {labels.min()}..{labels.max()}")
        for key, value in self.meta.items():
            if not isinstance(key, str) or not isinstance(value, (str, int, float, np.number)) \
                    or isinstance(value, bool):
                raise ParameterError(f"meta[{key!r}] = {value!r} must be a number or a string")
        data.setflags(write=False)
        labels.setflags(write=False)
        object.__setattr__(self, "data", data)
        object.__setattr__(self, "labels", labels)
        object.__setattr__(self, "meta", dict(self.meta))

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_samples(cls, wrench, position, labels=None, meta: dict | None = None) -> DirectionDataset:
        """Build from ``(n, 6)`` wrenches [N, N m] and ``(n, 3)`` peg positions [m]."""
        wrench = np.asarray(wrench, dtype=float)
        position = np.asarray(position, dtype=float)
        if wrench.ndim != 2 or wrench.shape[1] != 6:
            raise ParameterError(f"wrench must have shape (n, 6) [Fx, Fy, Fz, Mx, My, Mz], got {wrench.shape}")
        if position.shape != (wrench.shape[0], 3):
            raise ParameterError(f"position must have shape ({wrench.shape[0]}, 3) [Px, Py, Pz], got {position.shape}")
        return cls(np.hstack([wrench, position]), labels, meta or {})

    @classmethod
    def concatenate(cls, parts: Sequence[DirectionDataset], meta: dict | None = None) -> DirectionDataset:
        """Join datasets (e.g. grid rows collected in parallel), in order."""
        parts = list(parts)
        if not parts:
            raise ParameterError("parts must contain at least one dataset")
        return cls(np.vstack([p.data for p in parts]), np.concatenate([p.labels for p in parts]),
                   meta if meta is not None else parts[0].meta)

    # ------------------------------------------------------------------ views
    def __len__(self) -> int:
        return self.data.shape[0]

    def column(self, name: str) -> np.ndarray:
        """One column by name (see :data:`COLUMNS`)."""
        if name not in COLUMNS:
            raise ParameterError(f"column {name!r} is unknown (known: {', '.join(COLUMNS)})")
        return self.data[:, COLUMNS.index(name)]

    @property
    def wrench(self) -> np.ndarray:
        """``(n, 6)`` ``[Fx, Fy, Fz, Mx, My, Mz]`` [N, N m]."""
        return self.data[:, :6]

    @property
    def position(self) -> np.ndarray:
        """``(n, 3)`` ``[Px, Py, Pz]`` [m] relative to the hole centre."""
        return self.data[:, 6:]

    @property
    def features(self) -> np.ndarray:
        """``(n, 4)`` classifier inputs ``[Fx, Fy, Mx, My]``."""
        return self.data[:, list(WRENCH_FEATURE_INDEX)]

    def counts(self) -> np.ndarray:
        """Samples per label, indexed by label code."""
        return np.bincount(self.labels, minlength=N_LABELS)

    def digest(self) -> str:
        """A fingerprint of the samples and labels (to tie a model's split to its data)."""
        h = hashlib.sha1(np.ascontiguousarray(self.data).tobytes())
        h.update(np.ascontiguousarray(self.labels).tobytes())
        return h.hexdigest()

    def quadrant_means(self, columns: Sequence[str] = ("Mx", "My")) -> np.ndarray:
        """Mean of ``columns`` over the samples of each open quadrant of ``(Px, Py)``.

        Rows in the order (+,+), (-,+), (-,-), (+,-) (samples on an axis are left out), e.g.
        to check that the moments carry the direction of the hole, quadrant by quadrant.
        """
        px, py = self.column("Px"), self.column("Py")
        masks = [(px > 0) & (py > 0), (px < 0) & (py > 0), (px < 0) & (py < 0), (px > 0) & (py < 0)]
        values = np.column_stack([self.column(c) for c in columns])
        out = np.full((4, len(columns)), np.nan)
        for i, m in enumerate(masks):
            if m.any():
                out[i] = values[m].mean(axis=0)
        return out

    def subset(self, index) -> DirectionDataset:
        """The samples at ``index`` (integer indices or a boolean mask)."""
        return DirectionDataset(self.data[index], self.labels[index], self.meta)

    # ------------------------------------------------------------------ files
    def save(self, path) -> Path:
        """Write to ``.npz`` (one named array per column, plus ``label``) or ``.csv``.

        Both formats round-trip exactly: ``.npz`` stores float64 arrays; ``.csv`` writes every
        value with 17 significant digits. A reader opens them with ``np.load(path)["Fx"]`` or
        any CSV reader; the CSV header carries the units and the meta as ``# key = value``.
        """
        path = Path(path)
        suffix = path.suffix.lower()
        path.parent.mkdir(parents=True, exist_ok=True)
        if suffix == ".npz":
            arrays = {name: self.data[:, i] for i, name in enumerate(COLUMNS)}
            arrays["label"] = self.labels
            arrays["label_names"] = np.array(LABEL_NAMES)
            arrays["units"] = np.array(COLUMN_UNITS)
            for key, value in self.meta.items():
                arrays[f"meta__{key}"] = np.array(value)
            np.savez(path, **arrays)
        elif suffix == ".csv":
            lines = [f"# peginhole direction dataset; labels: "
                     + ", ".join(f"{i} = {n}" for i, n in enumerate(LABEL_NAMES)),
                     "# units: " + ", ".join(f"{c} [{u}]" for c, u in zip(COLUMNS, COLUMN_UNITS))]
            for key, value in self.meta.items():
                if isinstance(value, str) and ("\n" in value or "=" in key):
                    raise ParameterError(f"meta[{key!r}] cannot be written to CSV (newline or '=')")
                kind = "str" if isinstance(value, str) else ("int" if isinstance(value, (int, np.integer)) else "float")
                text = value if kind == "str" else (str(int(value)) if kind == "int" else repr(float(value)))
                lines.append(f"# meta {kind} {key} = {text}")
            lines.append(",".join(COLUMNS + ("label",)))
            table = np.column_stack([self.data, self.labels])
            np.savetxt(path, table, fmt=["%.17g"] * len(COLUMNS) + ["%d"], delimiter=",", header="\n".join(lines),
                       comments="")
        else:
            raise ParameterError(f"path = {str(path)!r} must end in .npz or .csv")
        return path

    @classmethod
    def load(cls, path) -> DirectionDataset:
        """Read a file written by :meth:`save` (validated like a fresh dataset)."""
        path = Path(path)
        if not path.exists():
            raise ParameterError(f"path = {str(path)!r} does not exist")
        suffix = path.suffix.lower()
        if suffix == ".npz":
            with np.load(path, allow_pickle=False) as f:
                missing = [c for c in COLUMNS + ("label",) if c not in f.files]
                if missing:
                    raise ParameterError(f"{path.name} lacks column(s) {', '.join(missing)}")
                data = np.column_stack([f[c] for c in COLUMNS])
                labels = f["label"]
                meta = {}
                for key in f.files:
                    if key.startswith("meta__"):
                        value = f[key].item()
                        meta[key[len("meta__"):]] = value
        elif suffix == ".csv":
            meta, header = {}, None
            with path.open() as f:  # the comment lines (meta among them), the header, then the rows
                for line in f:
                    if line.startswith("# meta "):
                        kind, rest = line[len("# meta "):].rstrip("\n").split(" ", 1)
                        key, text = rest.split(" = ", 1)
                        meta[key] = {"str": str, "int": int, "float": float}[kind](text)
                    elif not line.startswith("#") and line.strip():
                        header = line.strip().split(",")
                        break
                if header != list(COLUMNS) + ["label"]:
                    raise ParameterError(
                        f"{path.name} header must be {','.join(COLUMNS)},label; got {header}")
                table = np.loadtxt(f, delimiter=",", ndmin=2).reshape(-1, len(header))
            data, labels = table[:, :-1], table[:, -1]
        else:
            raise ParameterError(f"path = {str(path)!r} must end in .npz or .csv")
        return cls(data, labels, meta)


# ----------------------------------------------------------------------------- ALGO LOGIC: classifier
@dataclass(frozen=True)
class MLPSettings:
    """Classifier settings. The first three are the paper's; the rest it does not state."""

    hidden_layer_sizes: tuple[int, ...] = (100, 50)
    """paper: "two hidden layers of size [100,50]" """
    activation: str = "relu"
    """paper: "activation is ReLU" """
    solver: str = "adam"
    """paper: "the solver is Adam" """
    standardise: bool = True
    """z-score the inputs with training-set statistics (not in the paper; the authors' search
    code standardises its inputs with a stored mean and std, and forces [N] and moments [N m]
    differ by about an order of magnitude)"""
    test_fraction: float = 0.25
    """held-out fraction, stratified by label (the paper does not state its split)"""
    max_iter: int = 500
    """Adam epochs cap (scikit-learn default is 200; the paper does not state it)"""
    alpha: float = 1e-4
    """L2 penalty (scikit-learn default)"""
    learning_rate_init: float = 1e-3
    """Adam step size (scikit-learn default)"""

    def check(self) -> None:
        if not self.hidden_layer_sizes or any(int(h) < 1 for h in self.hidden_layer_sizes):
            raise ParameterError(f"hidden_layer_sizes = {self.hidden_layer_sizes!r} must be positive integers")
        if self.activation not in ("relu", "tanh", "logistic", "identity"):
            raise ParameterError(f"activation = {self.activation!r} is not allowed: choose relu, tanh, logistic, identity")
        if self.solver not in ("adam", "sgd", "lbfgs"):
            raise ParameterError(f"solver = {self.solver!r} is not allowed: choose adam, sgd, lbfgs")
        check_range("test_fraction", self.test_fraction, 0.05, 0.9)
        check_range("max_iter", self.max_iter, 1)
        check_range("alpha", self.alpha, 0.0)
        if not self.learning_rate_init > 0:
            raise ParameterError(f"learning_rate_init = {self.learning_rate_init!r} must be > 0")


@dataclass(frozen=True, eq=False)
class DirectionModel:
    """A trained direction classifier with the split it was trained on.

    Attributes:
        pipeline: the fitted scikit-learn estimator (scaler + ``MLPClassifier``).
        train_index, test_index: sample indices of the stratified split of the training data.
        settings: the :class:`MLPSettings` used.
        seed: the caller's seed the split and the weights were derived from.
        data_digest: :meth:`DirectionDataset.digest` of the training data.
    """

    pipeline: object
    train_index: np.ndarray
    test_index: np.ndarray
    settings: MLPSettings
    seed: int
    data_digest: str

    @property
    def classifier(self):
        """The fitted ``MLPClassifier`` (e.g. for ``loss_curve_``, ``n_iter_``)."""
        return self.pipeline[-1]

    def predict_features(self, features) -> np.ndarray:
        """Labels for ``(n, 4)`` inputs ``[Fx, Fy, Mx, My]`` (or one ``(4,)`` row -> scalar)."""
        x = np.asarray(features, dtype=float)
        one = x.ndim == 1
        x = np.atleast_2d(x)
        if x.ndim != 2 or x.shape[1] != len(FEATURES):
            raise ParameterError(f"features must have {len(FEATURES)} columns {FEATURES}, got shape {np.shape(features)}")
        if not np.all(np.isfinite(x)):
            raise ParameterError("features must be finite (got NaN or inf)")
        y = self.pipeline.predict(x).astype(np.int64)
        return int(y[0]) if one else y

    def predict_wrench(self, wrench) -> np.ndarray:
        """Labels for ``(n, 6)`` wrenches ``[Fx, Fy, Fz, Mx, My, Mz]`` (one ``(6,)`` -> scalar)."""
        w = np.asarray(wrench, dtype=float)
        if w.shape[-1:] != (6,) or w.ndim > 2:
            raise ParameterError(f"wrench must have shape (6,) or (n, 6) [Fx, Fy, Fz, Mx, My, Mz], got {w.shape}")
        return self.predict_features(w[..., list(WRENCH_FEATURE_INDEX)])

    def __call__(self, wrench) -> int:
        """One wrench -> one label: the callable :class:`peginhole.control.search.MLPGuided` takes."""
        return self.predict_wrench(wrench)


def train_direction_mlp(dataset: DirectionDataset, *, seed: int,
                        settings: MLPSettings = MLPSettings()) -> DirectionModel:
    """Fit the paper's classifier on ``[Fx, Fy, Mx, My]`` (paper 000, section III-A-2).

    The data are split into a training and a held-out part stratified by label; both the split
    and the network's initial weights / minibatch order are drawn from ``seed`` (two child
    seeds of it), so the same seed and data give the same model. No global state is seeded.

    Args:
        dataset: the labelled samples; every label needs at least two samples.
        seed: non-negative integer seed of this fit.
        settings: :class:`MLPSettings`.
    """
    if not isinstance(dataset, DirectionDataset):
        raise ParameterError(f"dataset must be a DirectionDataset, got {type(dataset).__name__}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError(f"seed = {seed!r} must be a non-negative integer")
    settings.check()
    counts = dataset.counts()
    if np.any(counts < 2):
        raise ParameterError(
            f"every label needs >= 2 samples for a stratified split; counts per label {counts.tolist()}")
    split_seed, net_seed = spawn_seeds(int(seed), 2)
    index = np.arange(len(dataset))
    train_index, test_index = train_test_split(
        index, test_size=settings.test_fraction, stratify=dataset.labels, random_state=split_seed)
    train_index.sort()
    test_index.sort()
    pipeline = _fit(dataset.features[train_index], dataset.labels[train_index], net_seed, settings)
    train_index.setflags(write=False)
    test_index.setflags(write=False)
    return DirectionModel(pipeline, train_index, test_index, settings, int(seed), dataset.digest())


def _fit(features: np.ndarray, labels: np.ndarray, net_seed: int, settings: MLPSettings):
    mlp = MLPClassifier(hidden_layer_sizes=tuple(int(h) for h in settings.hidden_layer_sizes),
                        activation=settings.activation, solver=settings.solver,
                        alpha=settings.alpha, learning_rate_init=settings.learning_rate_init,
                        max_iter=settings.max_iter, random_state=net_seed)
    scaler = StandardScaler() if settings.standardise else FunctionTransformer()
    pipeline = make_pipeline(scaler, mlp)
    with warnings.catch_warnings():
        # reaching max_iter is reported through n_iter_ on the model, not as a warning
        warnings.simplefilter("ignore", ConvergenceWarning)
        pipeline.fit(features, labels)
    return pipeline


def learning_curve(model: DirectionModel, dataset: DirectionDataset, sizes: Sequence[int]) -> np.ndarray:
    """Held-out accuracy against training-set size: ``model``'s settings refitted on nested
    random subsets of its training split (``sizes`` samples each, the same initial weights),
    each evaluated on its held-out split; the last entry is ``model``'s own accuracy (the whole
    training split). Returns ``(len(sizes) + 1,)`` accuracies.

    The subsets are drawn from ``model.seed`` (a third child seed beside the split's and the
    weights'), so the curve is as reproducible as the model.
    """
    if dataset.digest() != model.data_digest:
        raise ParameterError("dataset must be the one the model was trained on")
    sizes = [int(n) for n in sizes]
    n_train = len(model.train_index)
    if any(n < N_LABELS or n >= n_train for n in sizes):
        raise ParameterError(f"sizes = {sizes} must lie in [{N_LABELS}, {n_train}) (the training split has "
                             f"{n_train} samples)")
    _, net_seed, subset_seed = spawn_seeds(model.seed, 3)
    order = np.random.default_rng(subset_seed).permutation(model.train_index)
    x_test, y_test = dataset.features[model.test_index], dataset.labels[model.test_index]
    out = []
    for n in sizes:
        pick = order[:n]
        fit = _fit(dataset.features[pick], dataset.labels[pick], net_seed, model.settings)
        out.append(float(np.mean(fit.predict(x_test) == y_test)))
    out.append(float(np.mean(model.predict_features(x_test) == y_test)))
    return np.array(out)


def curve_below_split(model: DirectionModel, dataset: DirectionDataset, sizes: Sequence[int]) -> dict:
    """:func:`learning_curve` at those of ``sizes`` below ``model``'s training split, and the
    whole split: ``{"sizes": [..., len(train split)], "accuracy": (len,)}``."""
    sizes = [int(n) for n in sizes if n < len(model.train_index)]
    return {"sizes": sizes + [len(model.train_index)], "accuracy": learning_curve(model, dataset, sizes)}


# ----------------------------------------------------------------------------- metrics
@dataclass(frozen=True)
class DirectionMetrics:
    """Table-1 metrics of a classifier on one set of samples.

    Attributes:
        precision, recall, f1, support: per label, indexed by label code.
        accuracy: fraction of samples labelled correctly.
        confusion: ``(4, 4)`` counts, rows = true label, columns = predicted label.
    """

    precision: np.ndarray
    recall: np.ndarray
    f1: np.ndarray
    support: np.ndarray
    accuracy: float
    confusion: np.ndarray

    @property
    def macro(self) -> tuple[float, float, float]:
        """Unweighted means of precision, recall and F1 over the four labels."""
        return float(self.precision.mean()), float(self.recall.mean()), float(self.f1.mean())

    def table1_rows(self, paper: np.ndarray | None = None) -> list[dict]:
        """Table 1 of paper 000 as one dict per label; with ``paper`` (precision, recall, F1
        per label, shape (4, 3)) the paper's values beside ours."""
        if paper is not None:
            paper = np.asarray(paper, dtype=float)
            if paper.shape != (N_LABELS, 3):
                raise ValueError(f"paper must have shape ({N_LABELS}, 3), got {paper.shape}")
        rows = []
        for k, name in enumerate(LABEL_NAMES):
            row = {"label": k, "move": name, "precision": float(self.precision[k]),
                   "recall": float(self.recall[k]), "f1": float(self.f1[k]),
                   "support": int(self.support[k])}
            if paper is not None:
                row.update(paper_precision=float(paper[k, 0]), paper_recall=float(paper[k, 1]),
                           paper_f1=float(paper[k, 2]))
            rows.append(row)
        return rows

    def table1_markdown(self, paper: np.ndarray | None = None, paper_accuracy: float | None = None) -> str:
        """Table 1 as a markdown table; with ``paper`` / ``paper_accuracy`` ours beside the paper's."""
        def cell(ours: float, theirs: float | None) -> str:
            return f"{ours:.2f}" if theirs is None else f"{ours:.2f} / {theirs:.2f}"

        vs = " (ours / paper)" if paper is not None else ""
        rows = [{"label": r["label"], "move": r["move"],
                 f"precision{vs}": cell(r["precision"], r.get("paper_precision")),
                 f"recall{vs}": cell(r["recall"], r.get("paper_recall")),
                 f"F1{vs}": cell(r["f1"], r.get("paper_f1")), "support": r["support"]}
                for r in self.table1_rows(paper)]
        rows.append({"label": "all", "move": "accuracy", f"precision{vs}": cell(self.accuracy, paper_accuracy),
                     f"recall{vs}": "", f"F1{vs}": "", "support": int(self.support.sum())})
        return markdown_table(rows)


def classification_metrics(true, predicted) -> DirectionMetrics:
    """Per-label precision / recall / F1, accuracy and confusion matrix of label arrays.

    A label that is never predicted has precision 0 (and F1 0), not NaN.
    """
    true = np.asarray(true)
    predicted = np.asarray(predicted)
    if true.shape != predicted.shape or true.ndim != 1 or true.size == 0:
        raise ParameterError(f"true and predicted must be equal-length non-empty 1-D arrays, "
                             f"got shapes {true.shape} and {predicted.shape}")
    labels = list(range(N_LABELS))
    p, r, f, s = precision_recall_fscore_support(true, predicted, labels=labels, zero_division=0)
    cm = confusion_matrix(true, predicted, labels=labels)
    return DirectionMetrics(p, r, f, s, float(np.mean(true == predicted)), cm)


def evaluate(model: DirectionModel, dataset: DirectionDataset, *, split: str = "test") -> DirectionMetrics:
    """Table-1 metrics of ``model`` on ``dataset``.

    Args:
        split: ``"test"`` (the held-out part of the data the model was trained on),
            ``"train"``, or ``"all"`` (every sample of ``dataset``, e.g. a fresh dataset).
    """
    if split not in ("test", "train", "all"):
        raise ParameterError(f"split = {split!r} is not allowed: choose test, train, all")
    if split == "all":
        index = np.arange(len(dataset))
    else:
        if dataset.digest() != model.data_digest:
            raise ParameterError(f"split = {split!r} needs the dataset the model was trained on; "
                                 "for other data use split='all'")
        index = model.test_index if split == "test" else model.train_index
    return classification_metrics(dataset.labels[index], model.predict_features(dataset.features[index]))


# ----------------------------------------------------------------------------- direction field
@dataclass(frozen=True)
class DirectionField:
    """Predicted and true labels laid out on the collection grid.

    Attributes:
        x, y: grid node coordinates [m] (``Px`` along columns, ``Py`` along rows).
        predicted: ``(ny, nx)`` most frequent predicted label per cell, ``-1`` where no sample.
        true: ``(ny, nx)`` label of the cell centre by :func:`direction_labels`.
        correct: ``(ny, nx)`` fraction of the cell's samples predicted correctly (NaN if empty).
        count: ``(ny, nx)`` samples per cell.
    """

    x: np.ndarray
    y: np.ndarray
    predicted: np.ndarray
    true: np.ndarray
    correct: np.ndarray
    count: np.ndarray

    def accuracy_by_radius(self, edges) -> tuple[np.ndarray, np.ndarray]:
        """Sample-weighted accuracy in radial bins ``edges`` [m]; returns (accuracy, samples)."""
        edges = np.asarray(edges, dtype=float)
        if edges.ndim != 1 or edges.size < 2 or np.any(np.diff(edges) <= 0):
            raise ParameterError("edges must be an increasing 1-D array of at least two radii [m]")
        gx, gy = np.meshgrid(self.x, self.y)
        r = np.hypot(gx, gy)
        hits = np.nan_to_num(self.correct) * self.count
        acc = np.full(edges.size - 1, np.nan)
        n = np.zeros(edges.size - 1, dtype=int)
        for i in range(edges.size - 1):
            inside = (r >= edges[i]) & (r < edges[i + 1])
            n[i] = int(self.count[inside].sum())
            if n[i]:
                acc[i] = float(hits[inside].sum() / n[i])
        return acc, n


def direction_field(model: DirectionModel, dataset: DirectionDataset, spacing: float) -> DirectionField:
    """Predict every sample of ``dataset`` and bin the predictions on a grid of ``spacing`` [m].

    Each sample goes to the grid node nearest its ``(Px, Py)``; with one sample per node (the
    collection grid) the field is the per-node prediction, with repeated samples it is the
    majority vote (ties to the lower label code).
    """
    if not (np.isfinite(spacing) and spacing > 0):
        raise ParameterError(f"spacing = {spacing!r} must be > 0 [m]")
    if len(dataset) == 0:
        raise ParameterError("dataset is empty")
    px, py = dataset.column("Px"), dataset.column("Py")
    ix = np.round(px / spacing).astype(np.int64)
    iy = np.round(py / spacing).astype(np.int64)
    x_ticks = np.arange(ix.min(), ix.max() + 1)
    y_ticks = np.arange(iy.min(), iy.max() + 1)
    if x_ticks.size * y_ticks.size > 4_000_000:
        raise ParameterError(f"spacing = {spacing!r} gives a grid of more than 4e6 cells")
    cx, cy = ix - ix.min(), iy - iy.min()
    predicted = model.predict_features(dataset.features)
    votes = np.zeros((y_ticks.size, x_ticks.size, N_LABELS), dtype=np.int64)
    np.add.at(votes, (cy, cx, predicted), 1)
    hits = np.zeros((y_ticks.size, x_ticks.size))
    np.add.at(hits, (cy, cx), (predicted == dataset.labels).astype(float))
    count = votes.sum(axis=-1)
    field_pred = np.where(count > 0, votes.argmax(axis=-1), -1)
    x, y = x_ticks * spacing, y_ticks * spacing
    gx, gy = np.meshgrid(x, y)
    with np.errstate(invalid="ignore", divide="ignore"):
        correct = np.where(count > 0, hits / np.maximum(count, 1), np.nan)
    return DirectionField(x, y, field_pred, direction_labels(gx, gy), correct, count)


__all__ = [
    "COLUMNS", "COLUMN_UNITS", "DOWN", "DirectionDataset", "DirectionField",
    "DirectionMetrics", "DirectionModel", "FEATURES", "LABEL_NAMES", "LEFT", "MLPSettings",
    "N_LABELS", "RIGHT", "UP", "WRENCH_FEATURE_INDEX",
    "classification_metrics", "direction_field", "direction_labels", "evaluate", "grid_offsets",
    "curve_below_split", "learning_curve", "train_direction_mlp",
]
