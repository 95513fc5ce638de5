"""The watchdog: a trial past its limit is stopped and recorded as a hang, serially, on local
processes and on Dask; the pool's workers die with their parent."""

from __future__ import annotations

import csv
import importlib
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from experiments.runner import (
    EXIT_HANG,
    HANG,
    INTERNAL_ERROR,
    TrialSpec,
    TrialStore,
    make_executor,
    run_trials,
)
from experiments.watchdog import TrialTimeout, check_limit, time_limit

TRIAL_MODULE = """
import os, time

def trial(spec):
    if spec.params["block"] == "sleep":
        time.sleep(3600)  # blocked in C, never back in Python before the limit
    if spec.params["block"] == "spin":
        while True:
            pass
    if spec.params["block"] == "die":
        os._exit(3)
    if spec.params["block"] == "raise":
        raise ValueError("a bug")
    return {"outcome": "correct", "pid": os.getpid()}

def failed(spec, failure):
    return {"outcome": failure.outcome, "reason": failure.reason, "wall_s": failure.wall_s}
"""


@pytest.fixture
def mod(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):  # type: ignore[no-untyped-def]
    # a real module on the path, so that worker processes (fork, spawn, Dask) can import it
    mod_dir = tmp_path / "mods"
    mod_dir.mkdir()
    (mod_dir / "watchdog_trialmod.py").write_text(textwrap.dedent(TRIAL_MODULE))
    monkeypatch.syspath_prepend(str(mod_dir))
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(mod_dir), *sys.path]))
    sys.modules.pop("watchdog_trialmod", None)
    return importlib.import_module("watchdog_trialmod")


def specs(blocks: list[str]) -> list[TrialSpec]:
    return [TrialSpec(f"t{i}", (i,), 1, {"block": b}) for i, b in enumerate(blocks)]


def _run(mod, out: Path, blocks: list[str], executor=None, limit: float = 1.0):  # type: ignore[no-untyped-def]
    t0 = time.monotonic()
    rows = run_trials(
        mod.trial,
        specs(blocks),
        TrialStore(out, {}),
        executor=executor,
        on_failure=mod.failed,
        time_limit=limit,
    )
    return rows, time.monotonic() - t0


def test_check_limit_refuses_what_no_alarm_can_take() -> None:
    assert check_limit(0.5) == 0.5
    for bad in (0, -1, float("inf"), float("nan"), 1e12):
        with pytest.raises(ValueError, match="positive, finite"):
            check_limit(bad)


def _sleeping(limit: float) -> None:
    with time_limit(limit):
        while True:
            time.sleep(0.01)


def _nested(outer: float, inner: float) -> None:
    with time_limit(outer):
        try:
            with time_limit(inner):
                while True:
                    pass
        except TrialTimeout:
            pass
        while True:
            time.sleep(0.01)


def test_time_limit_stops_ordinary_code_and_nests() -> None:
    t0 = time.perf_counter()
    with pytest.raises(TrialTimeout, match=r"no result after 0\.2 s"):
        _sleeping(0.2)
    assert time.perf_counter() - t0 < 2.0
    # an inner limit gives the outer one its remaining time back
    t0 = time.perf_counter()
    with pytest.raises(TrialTimeout, match=r"after 0\.4 s"):
        _nested(0.4, 0.1)
    assert 0.3 < time.perf_counter() - t0 < 2.0
    # TrialTimeout is no Exception: library code that catches Exception cannot swallow it
    assert not issubclass(TrialTimeout, Exception)


def test_serial_trial_past_its_limit_is_a_hang(mod, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    rows, took = _run(mod, tmp_path, ["", "spin", "raise", ""], limit=0.3)
    assert [r["outcome"] for r in rows] == ["correct", HANG, INTERNAL_ERROR, "correct"]
    assert rows[1]["reason"] == "no result after 0.3 s"
    assert rows[2]["reason"] == "ValueError: a bug"
    assert took < 5.0


def test_process_pool_kills_a_hung_worker_and_goes_on(mod, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    blocks = ["sleep", "", "spin", "", "die", "", ""]
    with make_executor(workers=2) as pool:
        rows, took = _run(mod, tmp_path, blocks, pool, limit=1.0)
    got = [r["outcome"] for r in rows]
    assert got == [HANG, "correct", HANG, "correct", INTERNAL_ERROR, "correct", "correct"]
    assert rows[0]["reason"] == "no result after 1 s" and rows[0]["wall_s"] >= 1.0
    assert "the worker process died (exit code 3)" in rows[4]["reason"]
    assert took < 8.0  # two hangs of 1 s on two workers, not an hour
    # the hung workers were replaced by new processes
    assert len({r["pid"] for r in rows if "pid" in r}) >= 2


def test_without_on_failure_a_hang_raises(mod, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    with make_executor(workers=2) as pool, pytest.raises(TrialTimeout):
        run_trials(
            mod.trial, specs(["sleep"]), TrialStore(tmp_path, {}), executor=pool, time_limit=0.5
        )


@pytest.mark.slow  # 7 s; test_faults_records_hangs_under_dask covers Dask hangs by default
@pytest.mark.dask
def test_dask_restarts_the_worker_of_a_hung_trial(mod, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    with make_executor(workers=2, dask="local") as pool:
        rows, took = _run(mod, tmp_path, ["sleep", "", "", ""], pool, limit=1.0)
    assert [r["outcome"] for r in rows] == [HANG, "correct", "correct", "correct"]
    assert rows[0]["reason"] == "no result after 1 s"
    assert took < 30.0


PARENT = """
import sys, time
sys.path.insert(0, {mods!r})
import watchdog_trialmod as mod
from experiments.runner import TrialSpec, TrialStore, run_trials
from experiments.watchdog import ProcessPool

pool = ProcessPool(2)
specs = [TrialSpec(f"t{{i}}", (i,), 1, {{"block": "sleep"}}) for i in range(4)]
run_trials(mod.trial, specs, TrialStore({out!r}, {{}}), executor=pool, on_failure=mod.failed,
           time_limit=3600)
"""


def _children(pid: int) -> list[int]:
    try:
        text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    except OSError:
        return []
    return [int(x) for x in text.split()]


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"  # a zombie is dead


@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs /proc (Linux)")
def test_a_sigkill_of_the_parent_leaves_no_orphan_worker(mod, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    script = PARENT.format(mods=str(tmp_path / "mods"), out=str(tmp_path / "out"))
    parent = subprocess.Popen([sys.executable, "-c", script], cwd=Path(__file__).parents[2])
    deadline = time.monotonic() + 30.0
    workers: list[int] = []
    while len(workers) < 2:
        assert parent.poll() is None, "the parent ended early"
        assert time.monotonic() < deadline, "no workers started within 30 s"
        time.sleep(0.05)
        workers = _children(parent.pid)
    time.sleep(0.3)  # the workers are running their (blocking) trials
    parent.send_signal(signal.SIGKILL)
    parent.wait()
    deadline = time.monotonic() + 5.0
    while any(_alive(w) for w in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    left = [w for w in workers if _alive(w)]
    for w in left:  # do not leave them behind even when the test fails
        os.kill(w, signal.SIGKILL)
    assert not left, f"orphan workers {left} outlived their parent"


@pytest.mark.open3d
def test_faults_and_reproduce_record_hangs_on_a_process_pool(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """A sensor that blocks (forked workers inherit the patch) is a hang, and the run goes on."""
    from experiments import faults, reproduce
    from sensors.robot import SimulatedRobot

    def blocked(self, *args, **kwargs):  # type: ignore[no-untyped-def]
        time.sleep(3600)

    monkeypatch.setattr(SimulatedRobot, "look", blocked)
    args = ["--no-progress", "--workers", "2", "--hang-limit", "0.5", "--rows", "a2"]
    code = faults.main(["--quick", *args, "--kinds", "none", "--out", str(tmp_path / "f")])
    out = capsys.readouterr().out
    assert code == EXIT_HANG
    assert json.loads(out.strip().splitlines()[-2])["hang"] == 2
    summary = list(csv.DictReader((tmp_path / "f/summary.csv").read_text().splitlines()))
    assert [int(s["hang"]) for s in summary] == [1, 1]
    code = reproduce.main(["--quick", *args, "--ids", "fresh", "--out", str(tmp_path / "r")])
    out = capsys.readouterr().out
    assert code == EXIT_HANG and json.loads(out.strip().splitlines()[-2])["hang"] == 3
    assert "| 0 | 0 | 0 | 1 |" in (tmp_path / "r/summary.md").read_text()


@pytest.mark.open3d
@pytest.mark.dask
def test_faults_records_hangs_under_dask(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Under ``--dask local`` trials run in worker threads, where no alarm works: the parent
    stops them. A limit far below a trial's duration makes every trial a hang."""
    from experiments import faults

    args = ["--quick", "--no-progress", "--workers", "2", "--dask", "local", "--rows", "a2"]
    code = faults.main([*args, "--kinds", "none", "--hang-limit", "0.05", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert code == EXIT_HANG
    assert json.loads(out.strip().splitlines()[-2])["hang"] == 2


def _blocking_sensor_trials(kind: str) -> list[TrialSpec]:
    """a2 (one repetition, both modes) under ``kind``; ``sensor-block`` at rate 1 with no
    driver timeout (``block_time = inf``): the first look never returns."""
    from experiments import faults
    from experiments.table1 import ROW_BY_KEY

    specs = faults.trial_specs(2005, 1, [ROW_BY_KEY["a2"]], [kind], [1.0])
    for spec in specs:
        spec.params["fault"] = {"block_time": float("inf")}
    return specs


def _run_faults(tmp_path: Path, executor: object, specs: list[TrialSpec], limit: float):  # type: ignore[no-untyped-def]
    from experiments import faults

    return run_trials(
        faults.run_fault_trial,
        specs,
        TrialStore(tmp_path, {}),
        executor=executor,  # type: ignore[arg-type]
        on_failure=faults.failure_row,
        time_limit=limit,
    )


def _check_blocked(rows: list[dict[str, object]], limit: float) -> None:
    for r in rows:
        assert r["outcome"] == HANG and r["hang"] == r["anchors"] == 1
        assert r["reason"] == f"hang: no result after {limit:g} s"


def _fine_limit(rows: list[dict[str, object]]) -> float:
    """The hang limit for a run whose fault-free trials took as long as ``rows`` just did.

    Ten times the slowest of them, from 3 s to 60 s. A forked worker starts in
    milliseconds (it inherits this process's imports); the time goes into the trial
    itself, which takes 0.07 s on an idle machine but 0.6-1.2 s under a load of 8 on
    two cores (a fixed 3 s was hit in full-suite runs under load). Ten times covers a
    load that grows fivefold in the seconds between the measurement and the timed
    run, on top of the twofold spread seen at one load.
    """
    slowest = max(float(r["timing"]["wall_s"]) for r in rows)  # type: ignore[index]
    return round(min(max(10.0 * slowest, 3.0), 60.0), 1)


@pytest.mark.open3d
def test_a_blocking_sensor_is_a_hang_on_a_process_pool(tmp_path: Path) -> None:
    """The injector's own never-returning sensor (no monkeypatch): the parent kills the
    worker past the limit, records a hang, and the trials after it run on new workers.
    The limit comes from the fault-free trials run just before on new workers of the
    same pool, so that under load a hang is still the blocked sensor, not a slow trial."""
    from experiments import faults

    fine = _blocking_sensor_trials("none")
    # this process imports everything first, so that the forked workers start warm
    assert faults.run_fault_trial(fine[0])["outcome"] == "correct"
    with make_executor(workers=2) as pool:
        warm = _run_faults(tmp_path / "warm", pool, fine, 120.0)
        assert [r["outcome"] for r in warm] == ["correct", "correct"]
        limit = _fine_limit(warm)
        rows = _run_faults(tmp_path, pool, [*_blocking_sensor_trials("sensor-block"), *fine], limit)
    _check_blocked(rows[:2], limit)
    assert [r["outcome"] for r in rows[2:]] == ["correct", "correct"]


@pytest.mark.slow  # 25 s (a cluster, a restart); test_faults_records_hangs_under_dask by default
@pytest.mark.open3d
@pytest.mark.dask
def test_a_blocking_sensor_is_a_hang_under_dask(tmp_path: Path) -> None:
    """The same under ``--dask local``: the parent cancels the task and restarts its worker
    through the nanny (a Python thread blocked in ``time.sleep`` cannot be stopped otherwise).
    The workers run a fault-free trial each first (a cold worker imports open3d, filterpy and
    gtsam), so that a hang is the blocked sensor."""
    with make_executor(workers=2, dask="local") as pool:
        warm = _run_faults(tmp_path / "warm", pool, _blocking_sensor_trials("none"), 120.0)
        assert [r["outcome"] for r in warm] == ["correct", "correct"]
        _check_blocked(
            _run_faults(tmp_path, pool, _blocking_sensor_trials("sensor-block"), 3.0), 3.0
        )
