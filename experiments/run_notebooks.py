"""Run the notebooks of ``experiments/notebooks`` and write them back with their outputs.

Usage::

    python -m experiments.run_notebooks                         # every notebook
    python -m experiments.run_notebooks 02_paper_example_plan   # one (name or path)

Each notebook runs top to bottom in a fresh kernel of this interpreter (the project's venv), in
an empty temporary folder, and is written back in place with its outputs and without what
changes from one run of the same code to the next: the cells' execution timestamps, the Python
version, how the kernel happened to split a cell's printing into chunks. A notebook that raises
is not written. The site (``make docs``) shows the notebooks with these outputs, and
``tests/experiments/test_notebooks.py`` runs them again and checks that they still print what
was committed.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from experiments import cli
from experiments.runner import atomic_write_text

__all__ = ["NOTEBOOKS", "TIMEOUT", "clean", "errors", "execute", "main", "text_outputs"]

NOTEBOOKS = Path(__file__).resolve().parent / "notebooks"
"""Where the notebooks are."""
TIMEOUT = 600
"""The most seconds one cell may run."""
PROG = "python -m experiments.run_notebooks"


def clean(nb: Any) -> Any:
    """``nb`` without what differs between two runs of the same code (in place, and returned).

    The cells' execution timestamps and the kernel's Python version go, and consecutive
    chunks of one stream are merged (nbconvert's ``CoalesceStreamsPreprocessor``); the
    outputs and the execution counts stay.
    """
    from nbconvert.preprocessors import CoalesceStreamsPreprocessor

    # nbconvert and nbformat are not typed: their calls are ignored below.
    nb, _ = CoalesceStreamsPreprocessor().preprocess(nb, {})  # type: ignore[no-untyped-call]
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
    nb.metadata.get("language_info", {}).pop("version", None)
    return nb


def execute(path: Path) -> Any:
    """The notebook at ``path`` run top to bottom in a fresh kernel, :func:`clean`.

    The kernel talks to this process over local sockets in the temporary folder (over TCP it
    warns that the traffic is not encrypted). open3d imports dash, whose import in a kernel
    opens a comm to the frontend; this client, the frontend here, accepts it and ignores it
    rather than log a warning for it.
    """
    import nbformat
    from nbclient import NotebookClient
    from traitlets.config import Config

    nb = nbformat.read(path, as_version=4)  # type: ignore[no-untyped-call]
    with tempfile.TemporaryDirectory(prefix="notebook-") as cwd:
        config = Config({"KernelManager": {"transport": "ipc", "ip": str(Path(cwd, "kernel"))}})
        client = NotebookClient(
            nb,
            config=config,
            kernel_name="python3",
            timeout=TIMEOUT,
            resources={"metadata": {"path": cwd}},
        )
        client.comm_open_handlers["dash"] = lambda msg: None
        client.execute()
    return clean(nb)


def errors(nb: Any) -> list[str]:
    """The errors the notebook's cells raised, as ``cell N: Name: message``."""
    return [
        f"cell {i}: {out.ename}: {out.evalue}"
        for i, cell in enumerate(nb.cells)
        if cell.cell_type == "code"
        for out in cell.get("outputs", [])
        if out.output_type == "error"
    ]


def text_outputs(nb: Any) -> list[list[str]]:
    """What each code cell printed or displayed as text; a picture is ``<image/png>``."""
    cells = []
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        shown = []
        for out in cell.get("outputs", []):
            if out.output_type == "stream":
                shown.append(f"[{out.name}] {out.text}")
            elif out.output_type in ("display_data", "execute_result"):
                data = out.get("data", {})
                kind = next((k for k in ("text/markdown", "text/plain") if k in data), None)
                text = data[kind] if kind else ""
                shown.append("<image/png>" if "image/png" in data else text)
            else:
                shown.append(f"[{out.output_type}]")
        cells.append(shown)
    return cells


def _notebook(name: str) -> Path:
    path = Path(name)
    if not path.is_file():
        path = NOTEBOOKS / (name if name.endswith(".ipynb") else f"{name}.ipynb")
    if not path.is_file():
        known = ", ".join(p.stem for p in sorted(NOTEBOOKS.glob("*.ipynb")))
        raise cli.UsageError(f"no notebook {name!r} (the notebooks: {known})")
    return path


def _parser() -> argparse.ArgumentParser:
    p = cli.Parser(prog=PROG, description=__doc__.split("\n\n")[0] if __doc__ else None)
    p.add_argument(
        "notebooks",
        nargs="*",
        metavar="NOTEBOOK",
        help="a notebook's name (02_paper_example_plan) or path; default: every notebook",
    )
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the notebooks and write them back; returns the exit code (1: a notebook raised)."""
    return cli.run_command(PROG, _parser(), argv, _main)


def _main(args: argparse.Namespace) -> int:
    import nbformat

    paths = [_notebook(n) for n in args.notebooks] or sorted(NOTEBOOKS.glob("*.ipynb"))
    status = 0
    for path in paths:
        nb = execute(path)
        failed = errors(nb)
        if failed:
            print(f"{path}: not written, it raised: {'; '.join(failed)}", file=sys.stderr)
            status = 1
            continue
        atomic_write_text(path, nbformat.writes(nb) + "\n")  # type: ignore[no-untyped-call]
        print(f"wrote {path}")
    return status


if __name__ == "__main__":
    raise SystemExit(main())
