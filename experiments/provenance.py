"""What a results directory must record to be reproducible: ``config.json``.

The arguments, the seed, the versions of Python and of every engine, the git
commit (and whether the tree had uncommitted changes), and the machine.
Written atomically; contents are deterministic for a given checkout and
arguments except the ``host`` block, which describes the machine.
"""

from __future__ import annotations

import json
import platform
import subprocess
from collections.abc import Mapping
from importlib import metadata
from pathlib import Path
from typing import Any

from experiments.runner import atomic_write_text

__all__ = ["git_state", "provenance", "write_config"]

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
