"""Nothing lost: an experiment killed with SIGKILL at random moments, then restarted, writes the
same bytes as an uninterrupted run, with every trial recorded exactly once."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from experiments.faults import KINDS, main

pytestmark = [
    pytest.mark.open3d,
    pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs SIGKILL"),
]
DETERMINISTIC = ("trials.csv", "summary.csv", "summary.md")
ARGS = ["--quick", "--workers", "1", "--no-progress"]


def _lines(path: Path) -> int:
    try:
        return path.read_bytes().count(b"\n")
    except FileNotFoundError:
        return 0


def test_sigkill_at_random_moments_then_resume_gives_identical_files(tmp_path: Path) -> None:
    full, killed = tmp_path / "full", tmp_path / "killed"
    code = main([*ARGS, "--out", str(full)])
    assert code in (0, 1)  # 1: the run's internal errors (tests/experiments/test_faults.py)
    n_trials = _lines(full / "trials.jsonl")
    assert n_trials == 2 * 2 * len(KINDS)  # --quick: rows a2 and c2, two modes, one rate

    rng = np.random.default_rng(8)  # the kill moments are seeded
    cmd = [sys.executable, "-m", "experiments", "faults", *ARGS, "--out", str(killed)]
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    kills = 0
    for _ in range(3):
        before = _lines(killed / "trials.jsonl")
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
        deadline = time.monotonic() + 60.0
        # wait until this run has recorded a trial, then kill it at a random moment
        while _lines(killed / "trials.jsonl") <= before and proc.poll() is None:
            assert time.monotonic() < deadline, "the run recorded nothing within 60 s"
            time.sleep(0.01)
        time.sleep(float(rng.uniform(0.0, 0.4)))
        if proc.poll() is not None:
            break
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        kills += 1
        partial = _lines(killed / "trials.jsonl")
        assert before < partial <= n_trials
    assert kills >= 1
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == code, done.stderr
    for name in DETERMINISTIC:
        assert (killed / name).read_bytes() == (full / name).read_bytes(), name
    ids = [
        json.loads(line)["trial_id"] for line in (killed / "trials.jsonl").read_text().splitlines()
    ]
    assert len(ids) == len(set(ids)) == n_trials  # none lost, none counted twice
    assert not list(killed.glob(".*.tmp"))  # atomic writes leave no temporary files


def _ctrl_c_as_in_a_terminal() -> None:
    """In the child: Ctrl-C at its default, as a command typed in a terminal has it.

    A test suite started in the background of a non-interactive shell (``make test &``) has
    SIGINT ignored, and an ignored signal stays ignored across exec: the run would finish
    undisturbed (exit 0; seen twice on 2026-12-21 before this was understood).
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_ctrl_c_is_one_line_130_and_the_same_command_resumes(tmp_path: Path) -> None:
    """Ctrl-C (SIGINT to the whole process group, as a terminal sends it, on a pool of two
    workers): one line saying what is kept, exit code 130, nothing half-written; the same
    command then finishes the run with the files of an uninterrupted one."""
    full, stopped = tmp_path / "full", tmp_path / "stopped"
    code = main([*ARGS, "--out", str(full)])
    n_trials = _lines(full / "trials.jsonl")
    args = ["--quick", "--workers", "2", "--no-progress", "--out", str(stopped)]
    cmd = [sys.executable, "-m", "experiments", "faults", *args]
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
        start_new_session=True,  # its own process group, which the "terminal" signals
        preexec_fn=_ctrl_c_as_in_a_terminal,
    )  # fmt: skip
    deadline = time.monotonic() + 60.0
    while _lines(stopped / "trials.jsonl") == 0 and proc.poll() is None:
        assert time.monotonic() < deadline, "the run recorded nothing within 60 s"
        time.sleep(0.01)
    assert proc.poll() is None, "the run ended before it could be interrupted"
    os.killpg(proc.pid, signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    kept = _lines(stopped / "trials.jsonl")
    assert 0 < kept < n_trials
    assert err == (
        f"python -m experiments faults: interrupted: {kept} of {n_trials} trials are kept in "
        f"{stopped}/; run the same command again to resume\n"
    )
    assert "wrote" not in out
    assert not list(stopped.glob(".*.tmp")) and not (stopped / "trials.csv").exists()
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=180)
    assert done.returncode == code, done.stderr
    for name in DETERMINISTIC:
        assert (stopped / name).read_bytes() == (full / name).read_bytes(), name
    assert done.stdout.splitlines()[-1] == (
        f"wrote {stopped}/ (trials.csv, summary.csv, summary.md, timings.csv, config.json, "
        "trials.jsonl)"
    )


@pytest.mark.slow
@pytest.mark.dask
def test_ctrl_c_under_dask_is_one_line_too(tmp_path: Path) -> None:
    """The local cluster's processes ignore Ctrl-C (this process stops them), and the trials
    their closing cancels are not logged: the one line, and 130."""
    out = tmp_path / "d"
    cmd = [sys.executable, "-m", "experiments", "faults", "--quick", "--dask", "local",
           "--workers", "2", "--no-progress", "--out", str(out)]  # fmt: skip
    proc = subprocess.Popen(
        cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    deadline = time.monotonic() + 120.0
    while _lines(out / "trials.jsonl") == 0 and proc.poll() is None:
        assert time.monotonic() < deadline, "the run recorded nothing within 120 s"
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert err.count("\n") == 1 and "interrupted: " in err and "Traceback" not in err, err
