"""The results store cannot mix: a lock on the directory, the run's identity on every row, typed
errors naming the file and line for corrupt or fabricated rows."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from experiments.runner import (
    EXIT_STORE,
    CorruptStore,
    ResumeMismatch,
    StoreLocked,
    TrialSpec,
    TrialStore,
    config_hash,
    run_trials,
)
from experiments.watchdog import ProcessPool

FP = {"seed": 7, "n": 3}


def trial(spec: TrialSpec) -> dict[str, object]:
    return {"x": spec.key[0], "y": 0.5}


SPECS = [TrialSpec(f"t{i}", (i,), 7) for i in range(3)]


def fill(d: Path, **kw: object) -> list[str]:
    with TrialStore(d, FP, required=["x"], **kw) as store:  # type: ignore[arg-type]
        run_trials(trial, SPECS, store)
    return (d / "trials.jsonl").read_text().splitlines()


def test_every_row_carries_the_runs_identity_and_a_checksum(tmp_path: Path) -> None:
    lines = fill(tmp_path, code="v1+src.abc")
    rows = [json.loads(x) for x in lines]
    assert [r["run"] for r in rows] == [
        {"seed": 7, "config": config_hash(FP), "code": "v1+src.abc"}
    ] * 3
    assert all(len(r["check"]) == 16 for r in rows)
    meta = json.loads((tmp_path / "run.json").read_text())
    assert meta["identity"]["code"] == "v1+src.abc" and meta["fingerprint"] == FP
    # the rows a run gets back are its own fields only
    with TrialStore(tmp_path, FP, code="v1+src.abc") as store:
        assert store.rows(["t0"]) == [{"trial_id": "t0", "x": 0, "y": 0.5}]


def test_a_second_run_on_the_same_directory_is_refused(tmp_path: Path) -> None:
    store = TrialStore(tmp_path, FP)
    with pytest.raises(StoreLocked, match=r"is in use by another run \(pid \d+\); wait for it"):
        TrialStore(tmp_path, FP)
    store.close()
    TrialStore(tmp_path, FP).close()  # free again
    # another process holds it
    code = (
        "import sys, time; from experiments.runner import TrialStore; "
        f"s = TrialStore({str(tmp_path)!r}, {FP!r}); print('locked', flush=True); time.sleep(30)"
    )
    with subprocess.Popen(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, text=True
    ) as holder:
        try:
            assert holder.stdout is not None and holder.stdout.readline().strip() == "locked"
            with pytest.raises(StoreLocked, match=f"pid {holder.pid}"):
                TrialStore(tmp_path, FP)
        finally:
            holder.kill()
    TrialStore(tmp_path, FP).close()  # a killed run leaves no stale lock


def test_forked_workers_do_not_keep_the_lock(tmp_path: Path) -> None:
    store = TrialStore(tmp_path, FP)
    with ProcessPool(1).start(trial):  # a worker forked while the store is open
        store.close()
        TrialStore(tmp_path, FP).close()


def test_a_resume_refuses_another_seed_config_or_code(tmp_path: Path) -> None:
    fill(tmp_path, code="v1")
    with pytest.raises(ResumeMismatch, match=r"holds trials of another run \(code: 'v1' != 'v2'\)"):
        TrialStore(tmp_path, FP, code="v2")
    with pytest.raises(ResumeMismatch, match=r"seed: 7 != 8"):
        TrialStore(tmp_path, {**FP, "seed": 8}, code="v1")
    # without run.json, every row still says whose it is
    (tmp_path / "run.json").unlink()
    with pytest.raises(
        ResumeMismatch, match=r"trials.jsonl line 1 was written by another run \("
    ) as e:
        TrialStore(tmp_path, {**FP, "seed": 8}, code="v1")
    assert "seed: 7 != 8" in str(e.value) and "--restart" in str(e.value)
    # unless told to start over
    lines = fill(tmp_path, code="v2", restart=True)
    assert len(lines) == 3 and all(json.loads(x)["run"]["code"] == "v2" for x in lines)


def _corrupt(tmp_path: Path, edit) -> CorruptStore:  # type: ignore[no-untyped-def]
    lines = fill(tmp_path, code="v1")
    lines = edit(lines)
    (tmp_path / "trials.jsonl").write_text("\n".join(lines) + "\n")
    with pytest.raises(CorruptStore) as e, TrialStore(tmp_path, FP, required=["x"], code="v1") as s:
        run_trials(trial, SPECS, s)
    assert e.value.path == tmp_path / "trials.jsonl"
    assert str(e.value).startswith(f"{tmp_path / 'trials.jsonl'} line {e.value.line}: ")
    assert "\n" not in str(e.value)
    return e.value


def _set(line: str, **kw: object) -> str:
    return json.dumps({**json.loads(line), **kw}, sort_keys=True)


def _fabricate(line: str, drop: str = "", **kw: object) -> str:
    """A row edited and given a fresh checksum, as a forger who read the code would."""
    from experiments.runner import _checksum

    row = {**json.loads(line), **kw}
    row.pop(drop, None)
    row["check"] = _checksum(row)
    return json.dumps(row, sort_keys=True)


@pytest.mark.parametrize(
    ("edit", "line", "message"),
    [
        (lambda ls: [ls[0], "{not json", ls[2]], 2, "not a valid JSON row"),
        (lambda ls: [ls[0], "", ls[2]], 2, "not a valid JSON row"),
        (lambda ls: [ls[0], "[1, 2]", ls[2]], 2, "not a JSON object"),
        (
            lambda ls: [ls[0], ls[1].replace('"y": 0.5', '"y": NaN'), ls[2]],
            2,
            "NaN is not a number",
        ),
        (lambda ls: [ls[0], ls[1].replace('"y": 0.5', '"y": Infinity'), ls[2]], 2, "Infinity"),
        (
            lambda ls: [ls[0], _fabricate(ls[1], x=None).replace(', "x": null', ""), ls[2]],
            2,
            "missing",
        ),
        (lambda ls: [ls[0], _set(ls[1], x=41), ls[2]], 2, "checksum does not match"),
        (lambda ls: [*ls, ls[1]], 4, "trial 't1' is recorded twice (first on line 2)"),
        (lambda ls: [*ls, _fabricate(ls[0], trial_id="t9")], 4, "'t9' is not one of this run's"),
    ],
)
def test_a_corrupt_or_fabricated_row_is_a_typed_error_naming_the_file_and_line(
    tmp_path: Path,
    edit,
    line: int,
    message: str,  # type: ignore[no-untyped-def]
) -> None:
    e = _corrupt(tmp_path, edit)
    assert e.line == line and message in str(e)


def test_a_broken_run_json_is_a_typed_error(tmp_path: Path) -> None:
    fill(tmp_path, code="v1")
    (tmp_path / "run.json").write_text('{"identity": ')
    with pytest.raises(CorruptStore, match=r"run.json: not valid JSON"):
        TrialStore(tmp_path, FP, code="v1")
    (tmp_path / "run.json").write_text('{"seed": 7}')  # the format before the identity
    with pytest.raises(ResumeMismatch, match="another version of this library"):
        TrialStore(tmp_path, FP, code="v1")


def test_a_torn_last_line_is_still_dropped(tmp_path: Path) -> None:
    lines = fill(tmp_path, code="v1")
    (tmp_path / "trials.jsonl").write_text("\n".join(lines[:2]) + "\n" + lines[2][:20])
    with TrialStore(tmp_path, FP, code="v1") as store:
        assert store.done() == {"t0", "t1"}
        assert run_trials(trial, SPECS, store)[2] == {"trial_id": "t2", "x": 2, "y": 0.5}


def test_a_row_without_the_required_fields_is_never_written(tmp_path: Path) -> None:
    with (
        TrialStore(tmp_path, FP, required=["x", "z"]) as store,
        pytest.raises(ValueError, match="row without z"),
    ):
        store.add({"trial_id": "t0", "x": 1})
    assert not (tmp_path / "trials.jsonl").exists()


@pytest.mark.open3d
def test_the_commands_refuse_with_one_line_and_exit_4(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from experiments import faults, provenance

    args = ["--quick", "--no-progress", "--workers", "1", "--rows", "a2", "--kinds", "none"]
    out = ["--out", str(tmp_path)]
    assert faults.main([*args, *out]) in (0, 1)
    capsys.readouterr()
    # a resume on another commit
    monkeypatch.setattr(provenance, "code_version", lambda root=None: "v0.0.0-other+src.0")
    assert faults.main([*args, *out]) == EXIT_STORE
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "holds trials of another run (code: " in err
    # told to start over
    assert faults.main([*args, *out, "--restart"]) in (0, 1)
    rows = [json.loads(x) for x in (tmp_path / "trials.jsonl").read_text().splitlines()]
    assert {r["run"]["code"] for r in rows} == {"v0.0.0-other+src.0"} and len(rows) == 2
    config = json.loads((tmp_path / "config.json").read_text())
    assert config["run"]["code"] == "v0.0.0-other+src.0"
    # another run holds the folder
    capsys.readouterr()
    with (
        TrialStore(tmp_path, {"held": True}, code="x", restart=False) if False else _held(tmp_path)
    ):
        assert faults.main([*args, *out]) == EXIT_STORE
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "is in use by another run" in err
    # a fabricated row
    lines = (tmp_path / "trials.jsonl").read_text().splitlines()
    (tmp_path / "trials.jsonl").write_text("\n".join([*lines, lines[0]]) + "\n")
    assert faults.main([*args, *out]) == EXIT_STORE
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "trials.jsonl line 3: trial " in err and "recorded twice" in err


class _held:
    """Hold ``--out``'s lock as another run would (an open file description with the flock)."""

    def __init__(self, d: Path) -> None:
        self.d = d

    def __enter__(self) -> None:
        import fcntl
        import os

        self.fd = os.open(self.d / ".lock", os.O_RDWR)
        fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)

    def __exit__(self, *exc: object) -> None:
        import os

        os.close(self.fd)
