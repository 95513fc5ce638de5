"""Every notebook under experiments/notebooks runs from top to bottom and prints what was committed.

The notebooks are committed with their outputs (the site shows them): a change that makes one
print something else fails here until ``python -m experiments.run_notebooks`` is run again.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from experiments.run_notebooks import NOTEBOOKS, errors, execute, text_outputs

PATHS = sorted(NOTEBOOKS.glob("*.ipynb"))
NOISE = ("Open3D", "WebVisualizer", "Traceback")


def test_there_are_notebooks() -> None:
    assert PATHS


@pytest.mark.notebook
@pytest.mark.parametrize("path", PATHS, ids=[p.stem for p in PATHS])
def test_notebook_runs_and_prints_what_was_committed(path: Path) -> None:
    import nbformat

    ran = execute(path)
    assert not errors(ran)
    shown = text_outputs(ran)
    assert not [s for cell in shown for s in cell if any(n in s for n in NOISE)]
    committed = text_outputs(nbformat.read(path, as_version=4))
    assert shown == committed, f"{path.name}: run python -m experiments.run_notebooks {path.stem}"


def test_the_quick_table_is_shown_once() -> None:
    import nbformat

    nb = nbformat.read(NOTEBOOKS / "04_quick_table1.ipynb", as_version=4)
    tables = [s for cell in text_outputs(nb) for s in cell if "| row | experiment |" in s]
    assert len(tables) == 1
