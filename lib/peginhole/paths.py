"""Locations inside the repository, independent of the current working directory.

The package is installed editable from ``lib/``, so the repository root is two levels above
this file. Every path the notebooks, the runner and the tests use is derived here.
"""

from __future__ import annotations

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]
NOTEBOOKS_DIR = REPO_ROOT / "notebooks"
DATA_DIR = REPO_ROOT / "data"
RESULTS_DIR = REPO_ROOT / "results"
CACHE_DIR = REPO_ROOT / ".cache" / "joblib"
BUILD_DIR = REPO_ROOT / "build"
QUICK_DIR = BUILD_DIR / "quick"
CLAIMS_YAML = DATA_DIR / "paper_claims.yaml"


def results_dir(quick: bool, out_dir: str | Path = "") -> Path:
    """Where a run writes claims and figures: ``results/`` for full runs, the git-ignored
    ``build/quick/results`` for quick runs, or ``out_dir`` when given."""
    if out_dir:
        return Path(out_dir).resolve()
    return (QUICK_DIR / "results") if quick else RESULTS_DIR


def cache_dir(quick: bool, cache: str | Path = "") -> Path:
    """Where expensive stages are cached (joblib.Memory); git-ignored."""
    if cache:
        return Path(cache).resolve()
    return (QUICK_DIR / "cache") if quick else CACHE_DIR
