"""Typed, validated notebook parameters.

Each notebook has one papermill ``parameters`` cell of literals only, mirrored by a
dataclass deriving from :class:`NotebookConfig` (CleanRL's ``Args`` style: one attribute
docstring per field). The next cell builds the config with
``cfg = MyConfig.from_namespace(globals())``; a bad value stops the run there with a
one-line :class:`ParameterError` that names the parameter and its allowed range.

Budgets for ``quick=True`` are declared once per notebook in ``QUICK`` (a class variable):
with ``quick`` set, every budget still at its full default takes its quick value, while a
value passed explicitly (``-p seeds 3``) is kept.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar


class ParameterError(ValueError):
    """A notebook or API parameter is out of range or of the wrong type (one-line message)."""


def bounded(default: Any, lo: float | None = None, hi: float | None = None, *,
            choices: tuple | None = None) -> Any:
    """A dataclass field with an allowed closed range ``[lo, hi]`` or a set of ``choices``.

    For a list default the range applies to every item.
    """
    meta = {"lo": lo, "hi": hi, "choices": choices}
    if isinstance(default, (list, dict, set)):
        return field(default_factory=lambda: type(default)(default), metadata=meta)
    return field(default=default, metadata=meta)


def check_number(name: str, value: Any, *, integer: bool = False) -> None:
    """Raise :class:`ParameterError` unless ``value`` is a finite real number (an integer when
    ``integer``); ``True``/``False`` and strings are not numbers."""
    kind = numbers.Integral if integer else numbers.Real
    if isinstance(value, bool) or not isinstance(value, kind):
        raise ParameterError(f"{name} = {value!r} must be {'an integer' if integer else 'a number'}")
    if not math.isfinite(value):
        raise ParameterError(f"{name} = {value!r} must be finite")


def check_range(name: str, value: float, lo: float | None = None, hi: float | None = None) -> None:
    """Raise :class:`ParameterError` unless ``value`` is a finite number with ``lo <= value <= hi``
    (either bound optional)."""
    check_number(name, value)
    if (lo is not None and value < lo) or (hi is not None and value > hi):
        raise ParameterError(f"{name} = {value!r} is out of range: allowed {_range_text(lo, hi)}")


def finite_array(x, name: str):
    """``x`` as a float array, or a one-line :class:`ParameterError` naming it if any entry is
    not a finite number."""
    import numpy as np

    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} = {x!r} must be a number or an array of numbers") from None
    if not np.all(np.isfinite(a)):
        if a.ndim == 0:
            raise ParameterError(f"{name} must be finite, got {x!r}")
        n_bad = np.count_nonzero(~np.isfinite(a))
        raise ParameterError(f"{name} must be finite (it has {n_bad} non-finite entries)")
    return a


def check_positive(name: str, value) -> None:
    """A one-line :class:`ParameterError` unless ``value`` is a finite number > 0."""
    import numpy as np

    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not np.isfinite(value) or value <= 0:
        raise ParameterError(f"{name} = {value!r} must be a positive number")


def fixed_vector(x, name: str, n: int, what: str = "") -> "np.ndarray":
    """``x`` as a new float array of shape ``(n,)`` with finite entries, or a one-line
    :class:`ParameterError` naming it (``what`` lists the entries, e.g. ``"x, y, z"``)."""
    a = finite_array(x, name)
    if a.shape != (n,):
        entries = f" ({what})" if what else ""
        raise ParameterError(f"{name} must have shape ({n},){entries}, got shape {a.shape}")
    return a.copy()


def _range_text(lo: float | None, hi: float | None) -> str:
    if lo is not None and hi is not None:
        return f"[{lo}, {hi}]"
    if lo is not None:
        return f">= {lo}"
    return f"<= {hi}"


def _coerce(name: str, value: Any, annotation: Any) -> Any:
    """Check ``value`` against a field annotation; ints are accepted for floats."""
    origin = typing.get_origin(annotation)
    if annotation is bool:
        if not isinstance(value, bool):
            raise ParameterError(f"{name} = {value!r} must be True or False")
        return value
    if annotation is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParameterError(f"{name} = {value!r} must be an integer")
        return value
    if annotation is float:
        check_number(name, value)
        return float(value)
    if annotation is str:
        if not isinstance(value, str):
            raise ParameterError(f"{name} = {value!r} must be a string")
        return value
    if origin in (tuple, list):
        if not isinstance(value, (tuple, list)):
            raise ParameterError(f"{name} = {value!r} must be a list")
        args = typing.get_args(annotation)
        item = args[0] if args else Any
        if item is not Any:
            value = [_coerce(f"{name}[{i}]", v, item) for i, v in enumerate(value)]
        return tuple(value) if origin is tuple else list(value)
    return value


RUN_SETTINGS = ("n_jobs", "out_dir", "cache_dir")
"""Config fields that choose where a run writes and how many processes it uses, never what it
computes: the runner sets them, and they are left out of cache keys and of the ledger."""


@dataclass
class NotebookConfig:
    """Parameters every notebook shares. Subclasses add their own, one docstring each."""

    quick: bool = False
    """reduced budgets (``QUICK``) for a fast pipeline check; results go to build/quick"""
    n_jobs: int = bounded(1, 1, 64)
    """processes for independent seeds inside this notebook (joblib/loky)"""
    out_dir: str = ""
    """where claims and figures go; empty: results/ (full) or build/quick/results (quick)"""
    cache_dir: str = ""
    """joblib cache for expensive stages; empty: .cache/joblib (full) or build/quick/cache"""

    QUICK: ClassVar[dict[str, Any]] = {}

    @classmethod
    def from_namespace(cls, namespace: Mapping[str, Any]):
        """Build and validate the config from a notebook's globals (or any mapping)."""
        names = [f.name for f in dataclasses.fields(cls)]
        kwargs = {n: namespace[n] for n in names if n in namespace}
        return cls.create(**kwargs)

    @classmethod
    def create(cls, **kwargs: Any):
        """Validated construction; unknown names raise :class:`ParameterError`."""
        fields = {f.name: f for f in dataclasses.fields(cls)}
        unknown = sorted(set(kwargs) - set(fields))
        if unknown:
            raise ParameterError(
                f"unknown parameter {unknown[0]!r} for {cls.__name__} (known: {', '.join(fields)})")
        hints = typing.get_type_hints(cls)
        values = {}
        for name, f in fields.items():
            default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
            value = kwargs.get(name, default)
            values[name] = _coerce(name, value, hints[name])
        if values.get("quick"):
            for name, quick_value in cls.QUICK.items():
                f = fields[name]
                default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
                if values[name] == _coerce(name, default, hints[name]):
                    values[name] = _coerce(name, quick_value, hints[name])
        for name, f in fields.items():
            _check_metadata(name, values[name], f.metadata)
        cfg = cls(**values)
        cfg.check()
        return cfg

    def check(self) -> None:
        """Cross-field checks of a subclass (raise :class:`ParameterError`)."""

    def as_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    def result_dict(self) -> dict[str, Any]:
        """The fields that decide what a run computes: :meth:`as_dict` without
        :data:`RUN_SETTINGS` (cache keys and the ledger's record of a run use this)."""
        return {k: v for k, v in self.as_dict().items() if k not in RUN_SETTINGS}

    def describe(self) -> str:
        """A one-line summary of the budget, for the notebook's log."""
        skip = {"out_dir", "cache_dir"}
        return ", ".join(f"{k}={v}" for k, v in self.as_dict().items() if k not in skip)


def field_docs(cls: type) -> dict[str, str]:
    """The docstring written under each dataclass field of ``cls`` and its bases (read from the
    source: Python keeps no attribute docstrings)."""
    import ast
    import inspect
    import textwrap

    docs: dict[str, str] = {}
    for klass in reversed(cls.__mro__):
        if klass is object or not dataclasses.is_dataclass(klass):
            continue
        body = ast.parse(textwrap.dedent(inspect.getsource(klass))).body[0].body
        for node, after in zip(body, body[1:]):
            if (isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name)
                    and isinstance(after, ast.Expr) and isinstance(after.value, ast.Constant)
                    and isinstance(after.value.value, str)):
                docs[node.target.id] = inspect.cleandoc(after.value.value)
    return docs


def parameters_cell(cls: type) -> str:
    """The source of a notebook's ``parameters`` cell for config ``cls``: every field with its
    default as a literal and, as its comment, the first line of the field's docstring."""
    import json

    docs = field_docs(cls)
    defaults = cls()
    lines = []
    for f in dataclasses.fields(cls):
        value = getattr(defaults, f.name)
        literal = json.dumps(value) if isinstance(value, str) else repr(value)
        if isinstance(value, tuple):
            literal = repr(list(value))
        summary = docs.get(f.name, "").splitlines()[0] if docs.get(f.name) else ""
        if "=" in summary:  # papermill cannot parse a parameter line with "=" in its comment
            raise ValueError(f"{cls.__name__}.{f.name}: the docstring's first line may not contain '='")
        lines.append(f"{f.name} = {literal}" + (f"  # {summary}" if summary else ""))
    return "\n".join(lines)


def _check_metadata(name: str, value: Any, meta: Mapping[str, Any]) -> None:
    choices = meta.get("choices")
    if choices is not None:
        items = value if isinstance(value, (list, tuple)) else [value]
        for v in items:
            if v not in choices:
                raise ParameterError(f"{name} = {value!r} is not allowed: choose from {list(choices)}")
    lo, hi = meta.get("lo"), meta.get("hi")
    if lo is None and hi is None:
        return
    items = value if isinstance(value, (list, tuple)) else [value]
    if isinstance(value, (list, tuple)) and not value:
        raise ParameterError(f"{name} must not be empty")
    for v in items:
        check_range(name, v, lo, hi)


__all__ = ["NotebookConfig", "ParameterError", "bounded", "check_number", "check_range", "field", "finite_array",
           "field_docs", "fixed_vector", "parameters_cell"]
