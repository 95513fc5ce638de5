"""The site's generated pages, written by mkdocs-gen-files during ``mkdocs build``.

* ``reference/``: the API reference, one page per public module (:mod:`gen_reference`);
* ``notebooks/``: ``experiments/notebooks/*.ipynb`` copied as they are, which mkdocs-jupyter
  renders with the outputs they were committed with (it executes nothing). The notebooks stay
  beside the code they exercise.
"""

from __future__ import annotations

import sys
from pathlib import Path

import mkdocs_gen_files

DOCS = Path(__file__).resolve().parent
NOTEBOOKS = DOCS.parent / "experiments" / "notebooks"
sys.path.insert(0, str(DOCS))
import gen_reference  # noqa: E402  (beside this file, not a package)

for path, text in gen_reference.reference_pages().items():
    with mkdocs_gen_files.open(path, "w") as page:
        page.write(text)

nav = []
for notebook in sorted(NOTEBOOKS.glob("*.ipynb")):
    path = f"notebooks/{notebook.name}"
    with mkdocs_gen_files.open(path, "wb") as copy:
        copy.write(notebook.read_bytes())
    mkdocs_gen_files.set_edit_path(path, notebook)
    nav.append(f"* [{notebook.stem}]({notebook.name})")
with mkdocs_gen_files.open("notebooks/SUMMARY.md", "w") as summary:
    summary.write("\n".join(nav) + "\n")
