"""The five packages are typed for downstream users: py.typed in each, mypy --strict for all."""

from __future__ import annotations

import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CONFIG = tomllib.loads((ROOT / "pyproject.toml").read_text())
PACKAGES = CONFIG["tool"]["hatch"]["build"]["targets"]["wheel"]["packages"]


def test_every_package_of_the_wheel_ships_py_typed() -> None:
    assert sorted(PACKAGES) == ["anchoring", "belief", "experiments", "planning", "sensors"]
    assert [p for p in PACKAGES if not (ROOT / p / "py.typed").is_file()] == []


def test_mypy_is_strict_for_every_package() -> None:
    mypy = CONFIG["tool"]["mypy"]
    assert mypy["strict"] is True
    assert set(PACKAGES) <= set(mypy["files"])
    loosened = [
        o for o in mypy.get("overrides", []) if set(o) - {"module", "ignore_missing_imports"}
    ]
    assert not loosened, f"per-module overrides that relax strict: {loosened}"
