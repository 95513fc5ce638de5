"""Running many seeded trials: serially, on local processes or on a Dask cluster, resumably.

Every experiment of the library (the Table 1 reproduction, the fault runs, the
benchmarks) is a list of independent trials. This module runs them and keeps
the results safe:

* **Seeds.** Each trial draws from its own ``numpy.random.Generator`` made
  from ``SeedSequence(seed, spawn_key=trial.key)``; the key depends only on the
  trial's place in the experiment (row, repetition), never on scheduling, so
  the same seed gives the same results serially, on processes or on Dask.
  Trials that differ only in their ``mode`` share a key: the modes are
  compared on the same layouts (common random numbers).
* **Persistence.** Each finished trial is appended to ``trials.jsonl`` as one
  line, flushed and fsynced, before the next result is taken. A run killed at
  any moment loses at most the trials still running; a partial last line is
  discarded on restart.
* **Resume.** A new run with the same directory skips the trials already
  recorded. Every row carries the run's identity (seed, configuration hash,
  code version) and a checksum: a resume refuses rows of another run, and a
  corrupt or fabricated row, naming the file and line (:class:`TrialStore`).
  The directory is locked while a run uses it.
* **Atomic outputs.** Result tables are written to a temporary file and moved
  into place with ``os.replace``, so a reader never sees half a file; rows are
  sorted by the trials' order, so the files are byte-identical whatever the
  backend or the interruptions. Machine-dependent measurements (times) belong
  in separate files, since they can never be byte-identical.

* **Time limits.** ``run_trials(..., time_limit=S)`` stops a trial after
  ``S`` seconds and records it as a hang (:mod:`experiments.watchdog`: an
  alarm when serial, the parent killing the worker on a pool).

The executor is ``None`` (serially in this process) or a pool from
:func:`make_executor`: local worker processes or the threads of a Dask
cluster, each running one trial at a time under the parent's watch.
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import json
import logging
import os
import secrets
import signal
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from experiments.watchdog import (
    DaskPool,
    Pool,
    ProcessPool,
    TrialTimeout,
    WorkerLost,
    check_limit,
)
from experiments.watchdog import time_limit as watchdog_limit
from planning.cli import ExitCode, exit_codes_help

__all__ = [
    "CLEAN_FAILURE",
    "CORRECT",
    "EXIT_CODES_HELP",
    "EXIT_HANG",
    "EXIT_INTERNAL_ERROR",
    "EXIT_OK",
    "EXIT_STORE",
    "EXIT_USAGE",
    "HANG",
    "INTERNAL_ERROR",
    "OUTCOMES",
    "WRONG",
    "CorruptStore",
    "ResumeMismatch",
    "RunInterrupted",
    "SchedulerUnreachable",
    "StoreError",
    "StoreLocked",
    "TrialFailure",
    "TrialSpec",
    "TrialStore",
    "atomic_write_text",
    "config_hash",
    "describe_error",
    "exit_code",
    "make_executor",
    "parse_row",
    "run_trials",
    "save_figure",
    "write_csv",
]

Row = dict[str, Any]

CORRECT = "correct"
"""The right object was anchored (or ``not-found`` decided where no object matches)."""
WRONG = "wrong"
"""An object was anchored (or ``not-found`` decided) that is not the ground truth."""
CLEAN_FAILURE = "clean-failure"
"""The system decided that it cannot anchor, and said why."""
INTERNAL_ERROR = "internal-error"
"""An exception of the library's own code (out of the trial, or a planning error that the
recovery loop caught on a problem it generated itself), or a failure without a reason."""
HANG = "hang"
"""The trial ran past its wall-clock limit and was stopped."""
OUTCOMES = (CORRECT, WRONG, CLEAN_FAILURE, INTERNAL_ERROR, HANG)
"""The outcome classes of an anchoring and of a trial, from best to worst: a trial's outcome
is the worst of its anchorings'."""

EXIT_OK = ExitCode.OK
"""Every trial ran, none ended in an internal error or a hang."""
EXIT_INTERNAL_ERROR = ExitCode.FAILURES
"""At least one trial ended in an internal error (whether or not others hung)."""
EXIT_USAGE = ExitCode.USAGE
"""A usage error: the run did not start."""
EXIT_HANG = ExitCode.HANG
"""At least one trial hung, none ended in an internal error."""
EXIT_STORE = ExitCode.STORE
"""The results store refused: ``--out`` is in use by another run, holds trials of another run
(seed, configuration, code version) without ``--restart``, or a corrupt row."""

EXIT_CODES_HELP = exit_codes_help(
    ExitCode.HANG,
    ExitCode.STORE,
    ExitCode.BAD_INPUT,
    failures="at least one trial ended in an internal error (whether or not others hung)",
)
"""The exit codes of the trial-running commands, as their ``--help`` prints them (the codes
are :class:`planning.cli.ExitCode`, the same for every command)."""


def exit_code(outcomes: Iterable[str]) -> int:
    """The exit code of a finished run from its trials' outcomes (see ``EXIT_*``)."""
    seen = set(outcomes)
    if INTERNAL_ERROR in seen:
        return EXIT_INTERNAL_ERROR
    return EXIT_HANG if HANG in seen else EXIT_OK


@dataclass(frozen=True, slots=True)
class TrialSpec:
    """One trial: where it stands in the experiment and how to seed it.

    Attributes
    ----------
    trial_id : str
        Unique, stable name, e.g. ``"a-odors-3/0007/paper"``.
    key : tuple of int
        Spawn key of the trial's seed (row index, repetition): trials with the
        same key see the same random world.
    seed : int
        The experiment's root seed.
    params : mapping
        Whatever the trial function needs (plain, picklable data).
    """

    trial_id: str
    key: tuple[int, ...]
    seed: int
    params: Mapping[str, Any] = field(default_factory=dict)

    def rng(self) -> np.random.Generator:
        """The trial's own generator."""
        return np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=self.key))


@dataclass(frozen=True, slots=True)
class TrialFailure:
    """Why a trial gave no row of its own.

    Attributes
    ----------
    outcome : str
        :data:`INTERNAL_ERROR` (the trial function raised, or its worker died) or
        :data:`HANG` (stopped at its time limit).
    reason : str
        ``"Type: message"`` of the exception, or what the runner saw.
    wall_s : float
        Seconds from the trial's start to its end.
    """

    outcome: str
    reason: str
    wall_s: float


OnFailure = Callable[[TrialSpec, TrialFailure], Row]
"""``on_failure(spec, failure) -> row``: the row recorded for a trial that gave none."""


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and ``os.replace``.

    The file gets the mode ``open(path, "w")`` would give it (0666 less the umask:
    0644 under the usual 022), so results are readable by others.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    # Not tempfile.mkstemp: it makes the file 0600 whatever the umask. O_EXCL refuses an
    # existing name (64 random bits make a clash practically impossible) as mkstemp does.
    tmp = path.parent / f".{path.name}.{secrets.token_hex(8)}.tmp"
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    fd = os.open(tmp, flags, 0o666)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def save_figure(fig: Any, path: Path, **kwargs: Any) -> None:
    """``fig.savefig(path, **kwargs)`` atomically: an interrupted save leaves no half a picture.

    The figure goes to a temporary file beside ``path`` (created as ``savefig`` creates
    files), which then replaces ``path`` (``os.replace``).
    """
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        fig.savefig(
            tmp, format=kwargs.pop("format", None) or path.suffix.lstrip(".") or None, **kwargs
        )
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_csv(
    path: Path, rows: Sequence[Mapping[str, Any]], columns: Sequence[str] | None = None
) -> None:
    """Write rows as CSV atomically; columns default to the union in first-seen order."""
    cols = list(columns) if columns is not None else list(dict.fromkeys(k for r in rows for k in r))
    buf = io.StringIO()
    # named columns select from the rows; without them every key must be written
    w = csv.DictWriter(
        buf, fieldnames=cols, lineterminator="\n", extrasaction="ignore" if columns else "raise"
    )
    w.writeheader()
    for r in rows:
        w.writerow({c: _cell(r.get(c, "")) for c in cols})
    atomic_write_text(path, buf.getvalue())


def _cell(v: Any) -> Any:
    # numpy's scalars too: np.float64 is a float whose repr is "np.float64(...)" (numpy 2)
    if isinstance(v, float | np.floating):
        return repr(round(float(v), 12))
    if isinstance(v, np.integer | np.bool_):
        return v.item()
    if isinstance(v, (list, tuple, dict)):
        return json.dumps(v, sort_keys=True)
    return v


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped :func:`run_trials`; the message says what is kept and how to resume."""


class SchedulerUnreachable(ConnectionError):
    """No Dask scheduler answers at the address given (``--dask ADDRESS``)."""


class StoreError(RuntimeError):
    """The results store refuses: another run holds it, or its content cannot be used.

    Its message is one line that names the file (and the line) and what to do.
    """


class StoreLocked(StoreError):
    """Another run is using the output directory."""


class ResumeMismatch(StoreError):
    """The output directory holds trials of another run (seed, configuration or code)."""


class CorruptStore(StoreError):
    """A line of ``trials.jsonl`` (or ``run.json``) is not a row this library wrote.

    Attributes
    ----------
    path : Path
        The file.
    line : int
        Its line (1-based; 0 for a whole file).
    """

    def __init__(self, path: Path, line: int, message: str) -> None:
        where = f"{path} line {line}" if line else str(path)
        super().__init__(f"{where}: {message}")
        self.path = path
        self.line = line


_HELD_LOCKS: set[int] = set()
"""File descriptors of the store locks this process holds (closed in forked children)."""


def _forget_locks_in_child() -> None:
    # the child's copies of the descriptors; closing them leaves the parent's lock in place
    for fd in list(_HELD_LOCKS):
        with contextlib.suppress(OSError):
            os.close(fd)
    _HELD_LOCKS.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_locks_in_child)


def config_hash(fingerprint: Mapping[str, Any]) -> str:
    """A short hash of a run's configuration (its canonical JSON)."""
    text = json.dumps(dict(fingerprint), sort_keys=True, allow_nan=False, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _checksum(row: Mapping[str, Any]) -> str:
    body = {k: v for k, v in row.items() if k != "check"}
    text = json.dumps(body, sort_keys=True, allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _no_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a number a row may hold")


class TrialStore:
    """The append-only record of finished trials in ``DIR/trials.jsonl``, locked while in use.

    Each row carries the run's identity (``row["run"]``: the seed, a hash of
    the configuration and the code version, see :meth:`identity`) and a
    checksum of its content (``row["check"]``). Opening a store:

    * locks ``DIR/.lock`` (``flock``; released when the store is closed or the
      process ends): a second run on the same directory raises
      :class:`StoreLocked`;
    * with ``restart=True`` discards the recorded trials (and ``run.json``);
    * reads ``run.json`` and every row back, and refuses with
      :class:`ResumeMismatch` a run of another identity, and with
      :class:`CorruptStore` a line that is not a row this store wrote (bad
      JSON, NaN or infinity, a missing field, a wrong checksum, a trial id
      recorded twice), naming the file and line. A last line cut short by a
      kill is dropped.

    Parameters
    ----------
    directory : Path
        The output directory (created when missing).
    fingerprint : mapping
        What identifies the run's configuration (seed, trial count, ...).
    required : sequence of str
        Fields every row must have (besides ``trial_id``).
    code : str, optional
        The code version (default :func:`experiments.provenance.code_version`).
    restart : bool
        Discard what the directory holds and start over.
    """

    FILE = "trials.jsonl"
    META = "run.json"
    LOCK = ".lock"

    def __init__(
        self,
        directory: Path,
        fingerprint: Mapping[str, Any],
        *,
        required: Sequence[str] = (),
        code: str | None = None,
        restart: bool = False,
    ) -> None:
        if code is None:
            from experiments.provenance import code_version

            code = code_version()
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.path = self.directory / self.FILE
        self.fingerprint = json.loads(json.dumps(dict(fingerprint), sort_keys=True))
        self.identity = {
            "seed": self.fingerprint.get("seed"),
            "config": config_hash(self.fingerprint),
            "code": code,
        }
        self.required = ("trial_id", *required)
        self._lock_fd: int | None = None
        self._rows: dict[str, Row] = {}
        self._lines: dict[str, int] = {}
        self._lock()
        try:
            meta = self.directory / self.META
            if restart:
                for f in (self.path, meta):
                    with contextlib.suppress(FileNotFoundError):
                        f.unlink()
            self._check_meta(meta)
            self._load()
        except BaseException:
            self.close()
            raise

    # ------------------------------------------------------------------ lock
    def _lock(self) -> None:
        try:
            import fcntl
        except ImportError:  # no flock here (Windows): no lock
            return
        path = self.directory / self.LOCK
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.pread(fd, 64, 0).decode(errors="replace").strip() or "?"
            os.close(fd)
            raise StoreLocked(
                f"{self.directory} is in use by another run (pid {holder}); "
                "wait for it to end or use another --out"
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self._lock_fd = fd
        _HELD_LOCKS.add(fd)

    def close(self) -> None:
        """Release the lock (the rows stay on disk)."""
        fd, self._lock_fd = self._lock_fd, None
        if fd is not None:
            _HELD_LOCKS.discard(fd)
            with contextlib.suppress(OSError):
                os.close(fd)

    def __enter__(self) -> TrialStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        self.close()

    # -------------------------------------------------------------- checking
    def _check_meta(self, meta: Path) -> None:
        content = {"identity": self.identity, "fingerprint": self.fingerprint}
        if not meta.exists():
            atomic_write_text(meta, json.dumps(content, indent=2, sort_keys=True) + "\n")
            return
        try:
            old = json.loads(meta.read_text(encoding="utf-8"), parse_constant=_no_constant)
        except (ValueError, UnicodeDecodeError) as e:
            raise CorruptStore(meta, 0, f"not valid JSON ({e}); use --restart") from None
        if not isinstance(old, dict) or not isinstance(old.get("fingerprint"), dict):
            raise ResumeMismatch(
                f"{meta} was written by another version of this library; "
                "use another --out, or --restart to discard its results"
            )
        if old["fingerprint"] != self.fingerprint:
            what = _diff(old["fingerprint"], self.fingerprint)
        elif old.get("identity") != self.identity:
            what = _diff(old.get("identity") or {}, self.identity)
        else:
            return
        raise ResumeMismatch(
            f"{self.directory} holds trials of another run ({what}); "
            "use another --out, or --restart to discard them"
        )

    def _load(self) -> None:
        if not self.path.exists():
            return
        data = self.path.read_bytes()
        end = data.rfind(b"\n") + 1
        if end < len(data):  # a run was killed while writing its last line
            with open(self.path, "r+b") as f:
                f.truncate(end)
        for n, line in enumerate(data[:end].splitlines(), start=1):
            row = self._parse(n, line)
            tid = row["trial_id"]
            if tid in self._rows:
                raise CorruptStore(
                    self.path, n, f"trial {tid!r} is recorded twice (first on line "
                    f"{self._lines[tid]}); use --restart"
                )  # fmt: skip
            self._rows[tid] = row
            self._lines[tid] = n

    def _parse(self, n: int, line: bytes) -> Row:
        row = parse_row(self.path, n, line, self.required)
        if row["run"] != self.identity:
            what = _diff(row["run"] if isinstance(row["run"], dict) else {}, self.identity)
            raise ResumeMismatch(
                f"{self.path} line {n} was written by another run ({what}); "
                "use another --out, or --restart to discard its results"
            )
        return _strip(row)

    def check_ids(self, ids: Iterable[str]) -> None:
        """Refuse a recorded row whose trial is not one of ``ids`` (this run's trials)."""
        known = set(ids)
        for tid, n in sorted(self._lines.items(), key=lambda x: x[1]):
            if tid not in known:
                raise CorruptStore(self.path, n, f"trial {tid!r} is not one of this run's trials")

    # ----------------------------------------------------------------- rows
    def done(self) -> set[str]:
        """Ids of the trials already recorded."""
        return set(self._rows)

    def add(self, row: Row) -> None:
        """Record one finished trial durably (flushed and fsynced), with the run's identity."""
        if row["trial_id"] in self._rows:
            raise ValueError(f"trial {row['trial_id']!r} is recorded twice")
        missing = [k for k in self.required if k not in row]
        if missing:
            raise ValueError(f"trial {row['trial_id']!r}: row without {', '.join(missing)}")
        full = {**row, "run": self.identity}
        full["check"] = _checksum(full)
        line = json.dumps(full, sort_keys=True, allow_nan=False) + "\n"
        with open(self.path, "a", encoding="utf-8") as f:
            f.write(line)
            f.flush()
            os.fsync(f.fileno())
        # keep what a restarted run would read back, so fresh and resumed rows are identical
        self._rows[row["trial_id"]] = _strip(json.loads(line))
        self._lines[row["trial_id"]] = len(self._lines) + 1

    def kept(self) -> int:
        """How many rows the file holds (complete lines: what a resume reads back).

        Counted on disk, so that a row written when Ctrl-C stopped :meth:`add` counts.
        """
        try:
            return self.path.read_bytes().count(b"\n")
        except FileNotFoundError:
            return 0

    def rows(self, order: Iterable[str]) -> list[Row]:
        """The recorded rows in the given trial order (missing ones are skipped)."""
        return [self._rows[t] for t in order if t in self._rows]


def parse_row(path: Path, n: int, line: bytes, required: Sequence[str] = ("trial_id",)) -> Row:
    """Line ``n`` of a ``trials.jsonl`` as the store wrote it, with its ``run`` and ``check``.

    Raises :class:`CorruptStore` (naming the file and line) for a line that is
    not a row this library wrote: bad JSON, NaN or infinity, not an object, a
    missing field (of ``required``, ``run`` or ``check``), a trial id that is
    not a string, a checksum that does not match. Whether the row is of the
    run at hand is the caller's question (:class:`TrialStore` asks it).
    """
    try:
        row = json.loads(line.decode("utf-8"), parse_constant=_no_constant)
    except (ValueError, UnicodeDecodeError) as e:
        raise CorruptStore(path, n, f"not a valid JSON row ({e})") from None
    if not isinstance(row, dict):
        raise CorruptStore(path, n, "not a JSON object")
    missing = [k for k in (*required, "run", "check") if k not in row]
    if missing:
        raise CorruptStore(path, n, f"missing field(s) {', '.join(missing)}")
    if not isinstance(row.get("trial_id"), str):
        raise CorruptStore(path, n, "trial_id is not a string")
    if row["check"] != _checksum(row):
        raise CorruptStore(
            path, n, "its checksum does not match its content (edited or fabricated)"
        )
    return row


def _strip(row: Row) -> Row:
    return {k: v for k, v in row.items() if k not in ("run", "check")}


def _diff(old: Mapping[str, Any], new: Mapping[str, Any]) -> str:
    keys = sorted(set(old) | set(new))
    diffs = [f"{k}: {old.get(k)!r} != {new.get(k)!r}" for k in keys if old.get(k) != new.get(k)]
    return "; ".join(diffs[:3])


def _call(fn: Callable[[TrialSpec], Row], spec: TrialSpec, on_failure: OnFailure | None) -> Row:
    t0 = time.perf_counter()
    try:
        row = dict(fn(spec))
    except Exception as e:
        if on_failure is None:
            raise
        failure = TrialFailure(INTERNAL_ERROR, describe_error(e), time.perf_counter() - t0)
        row = dict(on_failure(spec, failure))
    row["trial_id"] = spec.trial_id
    return row


def describe_error(e: BaseException, limit: int = 200) -> str:
    """``"Type: message"`` of an exception, on one line, at most ``limit`` characters."""
    text = " ".join(f"{type(e).__name__}: {e}".split())
    return text[:limit]


def run_trials(
    fn: Callable[[TrialSpec], Row],
    specs: Sequence[TrialSpec],
    store: TrialStore,
    *,
    executor: Pool | None = None,
    progress: bool = False,
    describe: Callable[[list[Row]], str] | None = None,
    on_failure: OnFailure | None = None,
    time_limit: float | None = None,
) -> list[Row]:
    """Run the trials not yet in ``store`` and return every row in ``specs`` order.

    Parameters
    ----------
    fn : callable
        ``fn(spec) -> row``; a module-level function, so that it pickles to
        worker processes. It must not depend on global state.
    specs : sequence of TrialSpec
        The whole experiment (finished trials are skipped).
    store : TrialStore
        Where results are recorded as they complete.
    executor : ProcessPool or DaskPool, optional
        From :func:`make_executor`; ``None`` runs serially in this process.
    progress : bool
        Show a tqdm bar (trials done, time left, and ``describe(rows)``).
    describe : callable, optional
        A short running summary for the bar, e.g. the success rate so far.
    on_failure : callable, optional
        ``on_failure(spec, failure) -> row``: the row recorded for a trial whose
        function raised (a :class:`TrialFailure` of outcome
        :data:`INTERNAL_ERROR`), whose worker died, or that ran past
        ``time_limit`` (outcome :data:`HANG`), so that one bug does not stop
        the experiment. Without it the exception (or :class:`TrialTimeout`)
        propagates.
    time_limit : float, optional
        Seconds of wall clock a trial may run (positive, finite). Serially an
        alarm stops it; on a pool the parent kills its worker and starts
        another (:mod:`experiments.watchdog`).

    Raises
    ------
    RunInterrupted
        On Ctrl-C (a ``KeyboardInterrupt``), once the workers are stopped: the
        trials recorded so far are kept, and the same call resumes after them.
    """
    ids = [s.trial_id for s in specs]
    if len(set(ids)) != len(ids):
        raise ValueError("trial ids must be unique")
    store.check_ids(ids)
    done = store.done()
    todo = [s for s in specs if s.trial_id not in done]
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(specs), initial=len(specs) - len(todo), unit="trial", smoothing=0.05)
    finished: list[Row] = store.rows(ids)

    def record(row: Row) -> None:
        store.add(row)
        finished.append(row)
        if bar is not None:
            bar.update(1)
            if describe is not None:
                bar.set_postfix_str(describe(finished), refresh=False)

    if time_limit is not None:
        time_limit = check_limit(time_limit)
    if executor is None and time_limit is not None and not _main_thread():
        executor = ProcessPool(1)  # the alarm needs the main thread: watch a worker instead
    try:
        if executor is None:
            for s in todo:
                record(_serial(fn, s, on_failure, time_limit))
        else:
            _supervised(executor, _Task(fn, on_failure), todo, record, on_failure, time_limit)
    except KeyboardInterrupt:
        raise RunInterrupted(
            f"interrupted: {store.kept()} of {len(ids)} trials are kept in {store.directory}/; "
            "run the same command again to resume"
        ) from None
    finally:
        if bar is not None:
            bar.close()
    return store.rows(ids)


def _main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


class _Task:
    """``fn`` with its failure rows, as the workers run it (picklable)."""

    def __init__(self, fn: Callable[[TrialSpec], Row], on_failure: OnFailure | None) -> None:
        self.fn, self.on_failure = fn, on_failure

    def __call__(self, spec: TrialSpec) -> tuple[Row, float]:
        """The trial's row and its run time in the worker (seconds)."""
        t0 = time.perf_counter()
        row = _call(self.fn, spec, self.on_failure)
        return row, time.perf_counter() - t0


def _failed(
    spec: TrialSpec, failure: TrialFailure, on_failure: OnFailure | None, error: BaseException
) -> Row:
    """The row of a trial that gave none, or the error when there is no ``on_failure``."""
    if on_failure is None:
        raise error
    row = dict(on_failure(spec, failure))
    row["trial_id"] = spec.trial_id
    return row


def _serial(
    fn: Callable[[TrialSpec], Row],
    spec: TrialSpec,
    on_failure: OnFailure | None,
    limit: float | None,
) -> Row:
    if limit is None:
        return _call(fn, spec, on_failure)
    t0 = time.perf_counter()
    try:
        with watchdog_limit(limit):
            return _call(fn, spec, on_failure)
    except TrialTimeout as e:
        failure = TrialFailure(HANG, f"no result after {limit:g} s", time.perf_counter() - t0)
        return _failed(spec, failure, on_failure, e)


def _supervised(
    pool: Pool,
    task: _Task,
    todo: Sequence[TrialSpec],
    record: Callable[[Row], None],
    on_failure: OnFailure | None,
    limit: float | None,
) -> None:
    """Run ``todo`` on ``pool``, one trial per worker at a time, stopping those past ``limit``."""
    queue = list(reversed(todo))
    running: dict[object, tuple[TrialSpec, float]] = {}
    with pool.start(task):
        while queue or running:
            for _ in range(min(pool.slots(), len(queue))):
                spec = queue.pop()
                running[pool.submit(spec)] = (spec, time.monotonic())
            if not running:  # no worker free (a Dask cluster without workers yet)
                time.sleep(0.1)
                continue
            timeout = None
            if limit is not None:
                first = min(t0 for _, t0 in running.values())
                timeout = max(first + limit - time.monotonic(), 0.0)
            for handle, result, error in pool.wait(timeout):
                spec, t0 = running.pop(handle)
                if error is None:
                    row, took = result
                    if limit is None or took <= limit:
                        record(row)
                        continue
                    # it ran past its limit while this process was busy (restarting a worker)
                    reason = f"no result after {limit:g} s"
                    failure = TrialFailure(HANG, reason, took)
                    record(_failed(spec, failure, on_failure, TrialTimeout(reason)))
                    continue
                if not isinstance(error, WorkerLost) and on_failure is None:
                    raise error
                wall = time.monotonic() - t0
                reason = describe_error(error)
                record(_failed(spec, TrialFailure(INTERNAL_ERROR, reason, wall), on_failure, error))
            if limit is None:
                continue
            now = time.monotonic()
            for handle, (spec, t0) in list(running.items()):
                if now - t0 >= limit:
                    pool.stop(handle)
                    del running[handle]
                    reason = f"no result after {limit:g} s"
                    failure = TrialFailure(HANG, reason, now - t0)
                    record(_failed(spec, failure, on_failure, TrialTimeout(reason)))


def _quiet_distributed() -> None:
    """Only distributed's errors from now on (and none of tornado's, its event loop)."""
    logging.getLogger("distributed").setLevel(logging.ERROR)
    logging.getLogger("tornado.application").setLevel(logging.CRITICAL)


@contextlib.contextmanager
def _interrupted_quietly(client: Any) -> Iterator[None]:
    """Ctrl-C while a local cluster runs: one line, not distributed's log of it.

    Closing the cluster cancels the running trials, which distributed logs a warning
    each for (in the workers, the nannies and here), and a Ctrl-C that lands in one of
    its blocking calls makes it log the cancelled call with a traceback (from its event
    loop's thread). So the handler quiets this process's loggers first (before
    distributed sees the interrupt), and then the workers' and nannies'.
    """
    if not _main_thread():
        yield
        return

    def interrupt(signum: int, frame: object) -> None:
        _quiet_distributed()
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGINT, interrupt)
    try:
        yield
    except KeyboardInterrupt:
        for nanny in (False, True):
            with contextlib.suppress(Exception):  # a cluster already going down
                client.run(_quiet_distributed, nanny=nanny)
        raise
    finally:
        signal.signal(signal.SIGINT, previous)


@contextlib.contextmanager
def _sigint_ignored() -> Iterator[None]:
    """Ignore Ctrl-C while processes start, so that they ignore it.

    Ctrl-C is this process's to handle (it stops them), as for the workers of a
    :class:`~experiments.watchdog.ProcessPool`.
    """
    if not _main_thread():  # signal handlers can only be set there
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


@contextlib.contextmanager
def make_executor(workers: int = 1, dask: str | None = None) -> Iterator[Pool | None]:
    """The pool for ``--workers K`` / ``--dask ADDRESS|local`` (``None``: serial, in this process).

    ``dask="local"`` starts a local Dask cluster of ``workers`` single-threaded
    processes; another value is the address of a running scheduler. Without
    Dask, ``workers > 1`` gives a :class:`~experiments.watchdog.ProcessPool`
    of local processes and 1 runs serially. Either pool is watched by this
    process (:mod:`experiments.watchdog`). An address where no scheduler answers
    raises :class:`SchedulerUnreachable`.
    """
    if workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    if dask is not None:
        import distributed

        # distributed's constructors are not annotated; treat them as Any here
        Client: Any = distributed.Client
        LocalCluster: Any = distributed.LocalCluster

        if dask == "local":
            with _sigint_ignored():  # the cluster's processes inherit it
                cluster = LocalCluster(
                    n_workers=workers,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                )
            with cluster, Client(cluster) as client, _interrupted_quietly(client):
                yield DaskPool(client)
        else:
            try:
                client = Client(dask)
            except (OSError, ValueError) as e:  # no scheduler there, or not an address
                raise SchedulerUnreachable(f"--dask {dask}: {describe_error(e)}") from None
            with client:
                yield DaskPool(client)
    elif workers > 1:
        yield ProcessPool(workers)
    else:
        yield None
