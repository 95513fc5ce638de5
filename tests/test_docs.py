"""The API reference site (``make docs``): every public name is on it, and it builds strictly.

The public names come from the packages as Python sees them (``__all__``, or the classes and
functions a module defines), independently of ``docs/gen_reference.py``, which makes the pages
with griffe; the build's inventory (``objects.inv``) says what the site really renders.
"""

from __future__ import annotations

import importlib
import inspect
import os
import pkgutil
import subprocess
import sys
import zlib
from functools import cache
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("anchoring", "belief", "planning", "sensors", "experiments")
NOTEBOOKS = sorted((ROOT / "experiments" / "notebooks").glob("*.ipynb"))


@cache
def _docs_module(name: str) -> ModuleType:
    """A module of ``docs/`` (the site's tooling, not a package), imported as mkdocs does."""
    if str(ROOT / "docs") not in sys.path:
        sys.path.insert(0, str(ROOT / "docs"))
    return importlib.import_module(name)


def _gen_reference() -> ModuleType:
    return _docs_module("gen_reference")


def _modules_on_disk() -> list[str]:
    found = []
    for package in PACKAGES:
        found.append(package)
        path = [str(ROOT / package)]
        for info in pkgutil.walk_packages(path, prefix=f"{package}."):
            if not any(part.startswith("_") for part in info.name.split(".")):
                found.append(info.name)
    return sorted(found)


def _public_names(module: ModuleType) -> list[str]:
    """``__all__``, or else the public classes and functions the module defines."""
    if hasattr(module, "__all__"):
        return list(module.__all__)
    return [
        name
        for name, obj in vars(module).items()
        if not name.startswith("_")
        and (inspect.isclass(obj) or inspect.isfunction(obj))
        and obj.__module__ == module.__name__
    ]


@cache
def _pages() -> dict[str, list[str]]:
    """Each module with a page, and the names that page renders."""
    gen = _gen_reference()
    return {m.path: gen.module_page(m)[1] for m in gen.public_modules()}


def _rendered_paths() -> set[str]:
    return {f"{module}.{name}" for module, names in _pages().items() for name in names}


def test_every_public_module_has_a_page() -> None:
    assert sorted(_pages()) == _modules_on_disk()


def test_every_public_name_is_rendered_on_some_page() -> None:
    rendered: set[int] = set()
    for path in _rendered_paths():
        module, name = path.rsplit(".", 1)
        rendered.add(id(getattr(importlib.import_module(module), name)))
    missing = [
        f"{module}.{name}"
        for module in _pages()
        for name in _public_names(importlib.import_module(module))
        if id(getattr(importlib.import_module(module), name)) not in rendered
    ]
    assert not missing, f"public names no page renders: {missing}"


def test_pages_render_what_they_define_and_link_what_they_re_export() -> None:
    gen = _gen_reference()
    pages = gen.reference_pages()
    percept = pages["reference/anchoring/percept.md"]
    assert "::: anchoring.percept" in percept and '"Percept"' in percept
    package = pages["reference/anchoring/index.md"]
    assert "members: false" in package
    assert "| [`Percept`][anchoring.percept.Percept] | `anchoring.percept` |" in package
    assert "* [anchoring.percept](anchoring/percept.md)" in pages["reference/SUMMARY.md"]


def _inventory(path: Path) -> set[str]:
    """The object names of a Sphinx inventory (four header lines, then zlib)."""
    body = path.read_bytes().split(b"\n", 4)[4]
    return {line.split(" ", 1)[0] for line in zlib.decompress(body).decode().splitlines()}


def test_the_site_builds_strictly_with_every_page(tmp_path: Path) -> None:
    site = tmp_path / "site"
    env: dict[str, Any] = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(site)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    inventory = _inventory(site / "objects.inv")
    assert not _rendered_paths() - inventory
    for note in ("anchoring", "belief", "planning", "recovery", "sensors", "faults"):
        assert (site / f"{note}.html").is_file()
    for notebook in NOTEBOOKS:
        page = (site / "notebooks" / f"{notebook.stem}.html").read_text()
        assert "data:image/png;base64," in page, f"{notebook.name} is rendered without its figures"


@pytest.mark.parametrize(
    ("role", "scope", "html"),
    [
        (  # a name in the scope of the docstring, through the module's imports
            ":class:`Percept`",
            "anchoring.anchors",
            '<autoref identifier="anchoring.percept.Percept"><code>Percept</code></autoref>',
        ),
        (  # a re-export: the link goes to where it is defined; ~ shows the last part
            ":func:`~belief.formulate`",
            "planning",
            '<autoref identifier="belief.hypotheses.formulate"><code>formulate</code></autoref>',
        ),
        (  # an explicit title, over two lines
            ":meth:`drop\n <belief.landmarks.LandmarkMap.drop>`",
            "belief",
            '<autoref identifier="belief.landmarks.LandmarkMap.drop"><code>drop</code></autoref>',
        ),
        (  # a dataclass field has no heading: the link goes to its class
            ":attr:`~anchoring.percept.Percept.measurement`",
            "planning.recovery.robot",
            '<autoref identifier="anchoring.percept.Percept"><code>measurement</code></autoref>',
        ),
        (  # outside our packages: optional, drawn as code
            ":class:`numpy.random.Generator`",
            "sensors",
            '<autoref identifier="numpy.random.Generator" optional>'
            "<code>numpy.random.Generator</code></autoref>",
        ),
        (  # ours but not rendered (not in __all__): optional too
            ":data:`VOXEL`",
            "sensors.pointcloud",
            '<autoref identifier="sensors.pointcloud.VOXEL" optional><code>VOXEL</code></autoref>',
        ),
        ("Usage::", "experiments.bench_planner", "Usage:"),
    ],
)
def test_sphinx_roles_become_links_of_the_site(role: str, scope: str, html: str) -> None:
    assert _docs_module("sphinx_roles").convert(role, scope) == html
