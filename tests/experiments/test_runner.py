from __future__ import annotations

import importlib
import json
import os
import stat
import sys
import textwrap
from pathlib import Path

import pytest

from experiments.provenance import write_config
from experiments.runner import (
    ResumeMismatch,
    TrialSpec,
    TrialStore,
    atomic_write_text,
    make_executor,
    run_trials,
    write_csv,
)

TRIAL_MODULE = """
def trial(spec):
    rng = spec.rng()
    draws = rng.integers(0, 1000, size=3).tolist()
    return {"row": spec.params["row"], "mode": spec.params["mode"], "draws": draws,
            "success": bool(draws[0] % 2)}
"""


@pytest.fixture
def trial_fn(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):  # type: ignore[no-untyped-def]
    # a real module on the path, so that worker processes (fork, spawn, Dask) can import it
    mod_dir = tmp_path / "mods"
    mod_dir.mkdir()
    (mod_dir / "runner_trialmod.py").write_text(textwrap.dedent(TRIAL_MODULE))
    monkeypatch.syspath_prepend(str(mod_dir))
    monkeypatch.setenv("PYTHONPATH", str(mod_dir))
    sys.modules.pop("runner_trialmod", None)
    return importlib.import_module("runner_trialmod").trial


def specs(n: int = 6) -> list[TrialSpec]:
    out = []
    for rep in range(n):
        for mode in ("paper", "probabilistic"):
            out.append(TrialSpec(f"r/{rep:04d}/{mode}", (0, rep), 7, {"row": "r", "mode": mode}))
    return out


def run(trial_fn, out: Path, executor=None) -> list[dict]:  # type: ignore[no-untyped-def]
    store = TrialStore(out, {"seed": 7, "n": 6})
    rows = run_trials(trial_fn, specs(), store, executor=executor)
    write_csv(out / "trials.csv", rows)
    return rows


def test_modes_share_the_random_world_and_rows_are_in_spec_order(trial_fn, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    rows = run(trial_fn, tmp_path / "a")
    assert [r["trial_id"] for r in rows] == [s.trial_id for s in specs()]
    assert rows[0]["draws"] == rows[1]["draws"]  # same key, other mode: common random numbers
    assert rows[0]["draws"] != rows[2]["draws"]


def test_process_pool_gives_byte_identical_files(trial_fn, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    run(trial_fn, tmp_path / "serial")
    with make_executor(workers=2) as ex:
        run(trial_fn, tmp_path / "pool", ex)
    assert (tmp_path / "serial/trials.csv").read_bytes() == (
        tmp_path / "pool/trials.csv"
    ).read_bytes()


@pytest.mark.dask
def test_dask_local_cluster_gives_byte_identical_files(trial_fn, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    run(trial_fn, tmp_path / "serial")
    with make_executor(workers=2, dask="local") as ex:
        run(trial_fn, tmp_path / "dask", ex)
    assert (tmp_path / "serial/trials.csv").read_bytes() == (
        tmp_path / "dask/trials.csv"
    ).read_bytes()


def test_resume_skips_finished_trials_and_drops_a_torn_line(trial_fn, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    full = run(trial_fn, tmp_path / "full")
    part = tmp_path / "part"
    store = TrialStore(part, {"seed": 7, "n": 6})
    for row in full[:5]:
        store.add(row)
    store.close()
    with open(part / "trials.jsonl", "a") as f:
        f.write('{"trial_id": "r/0002/prob')  # killed mid-write
    calls: list[str] = []

    def counting(spec: TrialSpec) -> dict:
        calls.append(spec.trial_id)
        return trial_fn(spec)

    rows = run_trials(counting, specs(), TrialStore(part, {"seed": 7, "n": 6}))
    assert calls == [s.trial_id for s in specs()[5:]]
    write_csv(part / "trials.csv", rows)
    assert (part / "trials.csv").read_bytes() == (tmp_path / "full/trials.csv").read_bytes()
    lines = (part / "trials.jsonl").read_text().splitlines()
    assert len(lines) == len(specs()) and all(json.loads(x) for x in lines)


def test_resume_refuses_another_configuration(tmp_path: Path) -> None:
    TrialStore(tmp_path, {"seed": 7})
    with pytest.raises(ResumeMismatch, match="seed: 7 != 8"):
        TrialStore(tmp_path, {"seed": 8})


def test_duplicate_ids_and_rows_are_refused(tmp_path: Path) -> None:
    store = TrialStore(tmp_path, {})
    s = TrialSpec("x", (0,), 1)
    with pytest.raises(ValueError, match="unique"):
        run_trials(lambda spec: {}, [s, s], store)
    store.add({"trial_id": "y"})
    with pytest.raises(ValueError, match="twice"):
        store.add({"trial_id": "y"})


@pytest.mark.parametrize(("umask", "mode"), [(0o022, 0o644), (0o027, 0o640), (0o077, 0o600)])
def test_results_files_get_the_mode_of_a_plain_open(  # type: ignore[no-untyped-def]
    trial_fn, tmp_path: Path, umask: int, mode: int
) -> None:
    old = os.umask(umask)
    try:
        out = tmp_path / "out"
        run(trial_fn, out)  # trials.jsonl, run.json, trials.csv
        write_config(out / "config.json", {"seed": 7})
        atomic_write_text(out / "summary.md", "| a |\n|---|\n")
        atomic_write_text(out / "summary.md", "| b |\n|---|\n")  # replacing keeps the mode
    finally:
        os.umask(old)
    files = {p.name: stat.S_IMODE(p.stat().st_mode) for p in out.iterdir() if p.name != ".lock"}
    assert {"trials.jsonl", "run.json", "trials.csv", "config.json", "summary.md"} <= set(files)
    assert files == dict.fromkeys(files, mode)


def test_atomic_write_leaves_no_temporary_files(tmp_path: Path) -> None:
    atomic_write_text(tmp_path / "f.txt", "hello\n")
    assert [p.name for p in tmp_path.iterdir()] == ["f.txt"]
    write_csv(tmp_path / "t.csv", [{"a": 1.0 / 3, "b": [1, 2]}, {"a": 2}])
    assert (tmp_path / "t.csv").read_text() == 'a,b\n0.333333333333,"[1, 2]"\n2,\n'


def test_write_csv_writes_numpy_scalars_as_numbers(tmp_path: Path) -> None:
    import numpy as np

    rows = [{"a": np.float64(0.1), "b": np.float32(0.5), "c": np.int64(3), "d": np.bool_(True)}]
    write_csv(tmp_path / "t.csv", rows)
    assert (tmp_path / "t.csv").read_text() == "a,b,c,d\n0.1,0.5,3,True\n"
