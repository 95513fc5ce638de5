"""What a results directory must record to be reproducible: ``config.json``, the code version.

The arguments, the seed, the versions of Python and of every engine, the git
commit (and whether the tree had uncommitted changes), and the machine.
Written atomically; contents are deterministic for a given checkout and
arguments except the ``host`` block, which describes the machine.

:func:`code_version` names the code that made a result (every row of a
results store carries it): ``git describe --always --dirty`` of the checkout,
or the package version where there is no git, plus a hash of the source files.
"""

from __future__ import annotations

import hashlib
import json
import platform
import subprocess
from collections.abc import Mapping
from importlib import metadata
from pathlib import Path
from typing import Any

from experiments.runner import atomic_write_text

__all__ = ["code_version", "git_state", "provenance", "source_hash", "write_config"]

PACKAGES = ("anchoring", "belief", "planning", "sensors", "experiments")
"""The distribution's packages, whose files :func:`source_hash` reads."""

ENGINES = (
    "anchor-recovery",
    "numpy",
    "scipy",
    "gtsam",
    "filterpy",
    "open3d-cpu",
    "open3d",
    "matplotlib",
    "tqdm",
    "dask",
    "distributed",
)

ROOT = Path(__file__).resolve().parents[1]


def git_state(root: Path = ROOT) -> dict[str, Any]:
    """The checkout's commit and dirty flag (``None`` outside a git checkout)."""
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = bool(
            subprocess.run(
                ["git", "status", "--porcelain", "--untracked-files=no"],
                cwd=root,
                capture_output=True,
                text=True,
                check=True,
            ).stdout.strip()
        )
    except (OSError, subprocess.CalledProcessError):
        return {"commit": None, "dirty": None}
    return {"commit": commit, "dirty": dirty}


def source_hash(root: Path = ROOT) -> str:
    """A short hash of the packages' files (paths and bytes; caches and notebooks left out)."""
    h = hashlib.sha256()
    for pkg in PACKAGES:
        for path in sorted((root / pkg).rglob("*")):
            rel = path.relative_to(root).as_posix()
            if (
                not path.is_file()
                or "__pycache__" in path.parts
                or path.suffix in (".pyc", ".ipynb")
                or ".ipynb_checkpoints" in path.parts
            ):
                continue
            h.update(rel.encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()[:12]


def code_version(root: Path = ROOT) -> str:
    """The code version: ``git describe`` (or the package version) and the source hash.

    ``git describe --always --dirty`` when ``root`` is the top of a git
    checkout, else ``anchor-recovery VERSION``; then ``+src.HASH`` of
    :func:`source_hash`, so that uncommitted changes give another version too.
    """
    described = ""
    try:
        top = subprocess.run(
            ["git", "rev-parse", "--show-toplevel"],
            cwd=root, capture_output=True, text=True, check=True, timeout=30,
        ).stdout.strip()  # fmt: skip
        if top and Path(top).resolve() == root.resolve():
            described = subprocess.run(
                ["git", "describe", "--always", "--dirty"],
                cwd=root, capture_output=True, text=True, check=True, timeout=30,
            ).stdout.strip()  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        described = ""
    if not described:
        try:
            described = f"anchor-recovery {metadata.version('anchor-recovery')}"
        except metadata.PackageNotFoundError:
            described = "anchor-recovery (version unknown)"
    return f"{described}+src.{source_hash(root)}"


def provenance() -> dict[str, Any]:
    """Versions, git state and host of this run."""
    versions = {}
    for name in ENGINES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return {
        "python": platform.python_version(),
        "versions": versions,
        "git": git_state(),
        "host": {
            "machine": platform.machine(),
            "system": platform.system(),
            "processor": platform.processor(),
        },
    }


def write_config(path: Path, arguments: Mapping[str, Any], **extra: Any) -> dict[str, Any]:
    """Write ``config.json`` (arguments, extra fields, provenance); return its content."""
    content = {"arguments": dict(arguments), **extra, **provenance()}
    atomic_write_text(path, json.dumps(content, indent=2, sort_keys=True, default=str) + "\n")
    return content
