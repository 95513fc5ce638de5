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
    "sensors": {"anchoring", "belief", "sensors"},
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


def _modules(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), str(path))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return names


def test_the_general_planner_never_imports_the_recovery_application() -> None:
    """DESIGN.md: ``planning/recovery/`` sits on top of the planner, never below it."""
    bad = {
        str(p.relative_to(ROOT)): sorted(
            m for m in _modules(p) if m == "planning.recovery" or m.startswith("planning.recovery.")
        )
        for p in (ROOT / "planning").rglob("*.py")
        if "recovery" not in p.relative_to(ROOT / "planning").parts
    }
    assert not {k: v for k, v in bad.items() if v}


def test_the_rooms_are_where_the_design_puts_them() -> None:
    for moved in (
        "recovery.py",
        "executor.py",
        "toplevel.py",
        "formulation.py",
        "robot.py",
        "record.py",
        "noise.py",
        "instances.py",
    ):
        assert not (ROOT / "planning" / moved).exists(), moved
    for module in ("loop", "executor", "toplevel", "formulation", "robot", "domain"):
        assert (ROOT / "planning" / "recovery" / f"{module}.py").exists(), module
    assert (ROOT / "belief" / "record.py").exists()
    assert (ROOT / "belief" / "sensor_model.py").exists()
    assert (ROOT / "belief" / "models" / "default.sensors").exists()


def test_sensors_take_only_the_sensor_model_from_belief() -> None:
    """DESIGN.md: the simulator's default noise comes from belief's tables, nothing else of it."""
    used = {
        str(p.relative_to(ROOT)): sorted(m for m in _modules(p) if m.split(".")[0] == "belief")
        for p in (ROOT / "sensors").rglob("*.py")
    }
    assert {m for ms in used.values() for m in ms} <= {"belief.sensor_model"}, used
    assert (ROOT / "experiments" / "bench" / "instances.py").exists()
