"""The design card's arrows: anchoring <- belief <- planning <- experiments, sensors beside."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ALLOWED = {
    "anchoring": {"anchoring"},
    "belief": {"anchoring", "belief"},
    "planning": {"anchoring", "belief", "planning"},
    "sensors": {"anchoring", "sensors"},
    "experiments": {"anchoring", "belief", "planning", "sensors", "experiments"},
}
OURS = set(ALLOWED)


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), str(path))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names & OURS


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_package_imports_only_what_the_design_allows(package: str) -> None:
    bad = {
        str(p.relative_to(ROOT)): sorted(_imports(p) - ALLOWED[package])
        for p in (ROOT / package).rglob("*.py")
        if _imports(p) - ALLOWED[package]
    }
    assert not bad
