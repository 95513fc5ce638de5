"""Every module imports, and the top-level packages are this project's own.

Other distributions on the package index use the names ``anchoring``, ``belief``,
``planning`` and ``experiments``; a wrong install would shadow ours silently.
"""

from __future__ import annotations

import importlib
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ["anchoring", "belief", "planning", "sensors", "experiments"]


def _modules() -> list[str]:
    names = []
    for pkg in PACKAGES:
        names.append(pkg)
        mod = importlib.import_module(pkg)
        for info in pkgutil.walk_packages(mod.__path__, prefix=f"{pkg}."):
            names.append(info.name)
    return names


@pytest.mark.parametrize("package", PACKAGES)
def test_package_is_ours(package: str) -> None:
    mod = importlib.import_module(package)
    assert mod.__file__ is not None
    assert Path(mod.__file__).resolve().is_relative_to(ROOT / package)


@pytest.mark.parametrize("name", _modules())
def test_module_imports(name: str) -> None:
    importlib.import_module(name)


def test_anchoring_imports_only_numpy() -> None:
    code = (
        "import sys, anchoring; heavy = {'gtsam', 'filterpy', 'open3d', 'scipy', 'matplotlib'};"
        "print(sorted(heavy & set(sys.modules)))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
