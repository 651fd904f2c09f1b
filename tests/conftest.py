"""Shared fixtures."""

from __future__ import annotations

import os

# Notebook kernels and loky workers inherit this: no GUI backend anywhere in the tests.
os.environ.setdefault("MPLBACKEND", "Agg")
