"""Rewrite a notebook's ``parameters`` cell from its config class: every field with its default
and, as its comment, the first line of the field's docstring (meaning and unit).

    python tools/sync_parameters.py notebooks/01_search_mlp.ipynb peginhole.experiments.search_mlp:Config

Only the cell's source changes (outputs and the other cells are left as they are);
tests/test_config.py checks that every notebook's cell is what this writes.
"""

from __future__ import annotations

import importlib
import json
import sys
from pathlib import Path

from peginhole.config import parameters_cell


def sync(notebook: Path, target: str) -> bool:
    module, name = target.split(":")
    cls = getattr(importlib.import_module(module), name)
    raw = notebook.read_text(encoding="utf-8")
    nb = json.loads(raw)
    cells = [c for c in nb["cells"] if "parameters" in c.get("metadata", {}).get("tags", [])]
    if len(cells) != 1:
        raise SystemExit(f"{notebook}: expected one cell tagged 'parameters', found {len(cells)}")
    source = parameters_cell(cls)
    new = source.splitlines(keepends=True)
    if cells[0]["source"] == new:
        return False
    cells[0]["source"] = new
    text = json.dumps(nb, indent=1, ensure_ascii=False)
    notebook.write_text(text + ("\n" if raw.endswith("\n") else ""), encoding="utf-8")
    return True


if __name__ == "__main__":
    if len(sys.argv) != 3:
        raise SystemExit(__doc__)
    changed = sync(Path(sys.argv[1]), sys.argv[2])
    print(f"{sys.argv[1]}: {'rewritten' if changed else 'already in sync'}")
