"""What the experiment commands share on their command line: checked values, one-line errors.

A value a user can get wrong is checked where it is parsed (the ``type=`` of
its argument) or before anything is allocated or written. The errors, exit
codes and Ctrl-C handling are those of every command of the library
(:mod:`planning.cli`): a wrong value is a usage error, one line on stderr,
``python -m experiments COMMAND: what is wrong``, and exit code 2; a file that
cannot be used (``--sensor-model FILE``, ``--true-sensors FILE``) exit code 5;
the results store's refusals (:class:`experiments.runner.StoreError`) exit code
4; never a traceback.
"""

from __future__ import annotations

import argparse
import csv
import io
import os
import tempfile
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from experiments.runner import SchedulerUnreachable, StoreError, atomic_write_text
from experiments.watchdog import check_limit
from planning import cli as _cli
from planning.cli import BadInputError, ExitCode, Parser, UsageError

__all__ = [
    "MAX_RUN_TRIALS",
    "MAX_TRIALS",
    "MAX_WORKERS",
    "SENSOR_MODELS",
    "BadInputError",
    "Parser",
    "UsageError",
    "add_out_option",
    "add_progress_option",
    "add_rows_option",
    "bench_parser",
    "bounded_count",
    "check_run_size",
    "count",
    "probability",
    "run_command",
    "seconds",
    "seed",
    "sensor_model_choice",
    "sensor_model_file",
    "sensor_model_params",
    "sensor_model_text",
    "table_csv",
    "workers",
    "writable_dir",
    "write_results",
    "wrote",
]

MAX_TRIALS = 10_000
"""The most trials per cell (``--trials``)."""
MAX_RUN_TRIALS = 200_000
"""The most trials in one run (cells x ``--trials``), checked before any is allocated."""
MAX_WORKERS = 256
"""The most worker processes (``--workers``)."""


def _int(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None


def seed(text: str) -> int:
    """``--seed``: a non-negative integer (the root of ``numpy.random.SeedSequence``)."""
    value = _int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {value}")
    return value


def bounded_count(text: str, maximum: int) -> int:
    """An integer from 1 to ``maximum`` (``--trials``, ``--workers``, ``calibrate --scenes``)."""
    value = _int(text)
    if not 1 <= value <= maximum:
        raise argparse.ArgumentTypeError(f"must be from 1 to {maximum}, got {value}")
    return value


def count(text: str) -> int:
    """``--trials``: an integer from 1 to :data:`MAX_TRIALS`."""
    return bounded_count(text, MAX_TRIALS)


def probability(text: str) -> float:
    """``--rates``, a fault's rate: a number in [0, 1]."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not 0.0 <= value <= 1.0:  # NaN fails too
        raise argparse.ArgumentTypeError(f"must be a probability in [0, 1], got {text}")
    return value


def workers(text: str) -> int:
    """``--workers``: an integer from 1 to :data:`MAX_WORKERS`."""
    return bounded_count(text, MAX_WORKERS)


def seconds(text: str) -> float:
    """``--hang-limit``: a positive, finite number of seconds (see ``check_limit``)."""
    try:
        return check_limit(float(text))
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def sensor_model_file(flag: str) -> Callable[[str], str]:
    """The ``type=`` of an option naming a sensor-model file: its text (``--true-sensors``)."""

    def text(path: str) -> str:
        return sensor_model_text(path, flag)

    return text


def sensor_model_text(path: str, flag: str = "--sensor-model") -> str:
    """The text of the sensor-model file ``path``, checked; :class:`BadInputError` otherwise."""
    from anchoring.errors import ParseError
    from anchoring.sexpr import read_file
    from belief.errors import BeliefError
    from belief.sensor_model import SensorModel

    try:
        SensorModel.load(path)
        return read_file(path)  # a regular file of at most 4 MiB (a FIFO is refused, not read)
    except (BeliefError, ParseError) as e:
        raise BadInputError(f"argument {flag}: {e}") from None


SENSOR_MODELS = ("calibrated", "hand")
"""The belief's sensor models by name (``--sensor-model``; anything else is a file)."""


def sensor_model_choice(text: str) -> str:
    """``--sensor-model``: ``calibrated``, ``hand`` or a sensor-model file that loads."""
    if text not in SENSOR_MODELS:
        sensor_model_text(text)
    return text


def sensor_model_params(choice: str) -> dict[str, str]:
    """A trial's ``params`` for ``--sensor-model`` (a file's text travels with the trial).

    ``{"sensor_model": "calibrated"}``, ``{"sensor_model": "hand"}``, or
    ``{"sensor_model": "file", "sensor_model_text": TEXT}``: workers and resumed
    runs read the model the run started with (see
    :func:`experiments.table1.belief_model`). A file that changed since it was
    parsed is checked again (:class:`BadInputError`).
    """
    if choice in SENSOR_MODELS:
        return {"sensor_model": choice}
    return {"sensor_model": "file", "sensor_model_text": sensor_model_text(choice)}


def add_run_options(p: argparse.ArgumentParser, out: Path) -> None:
    """The options every trial-running command shares (``reproduce``, ``faults``)."""
    p.add_argument(
        "--sensor-model",
        type=sensor_model_choice,
        default="calibrated",
        metavar="calibrated|hand|FILE",
        help="the belief's sensor model: calibrated (default; belief/models/calibrated.sensors, "
        "except for a robot with id-based perception, whose simulated noise is the hand-set "
        "model), hand (belief/models/default.sensors) or a sensor-model FILE (used as it is); "
        "not the simulator's noise (--true-sensors)",
    )
    p.add_argument(
        "--seed", type=seed, default=2005, help="root seed, a non-negative integer (default 2005)"
    )
    add_out_option(p, out, "locked while the run uses it, and a second run into it resumes it")
    p.add_argument(
        "--workers",
        type=workers,
        default=2,
        help=f"local worker processes (default 2; at most {MAX_WORKERS}; 1 runs the trials "
        "in this process)",
    )
    p.add_argument(
        "--dask",
        default=None,
        metavar="ADDRESS|local",
        help="run on the Dask cluster at ADDRESS, or on a local one of --workers processes "
        "(default: no Dask)",
    )
    add_progress_option(p)
    p.add_argument(
        "--restart",
        action="store_true",
        help="discard the trials recorded in --out and start over (default: resume them; a "
        "resume refuses trials of another seed, configuration or code version)",
    )


def check_run_size(n: int) -> None:
    """Refuse a run of more than :data:`MAX_RUN_TRIALS` trials before any is allocated."""
    if n > MAX_RUN_TRIALS:
        raise UsageError(
            f"the run would have {n} trials, more than the maximum {MAX_RUN_TRIALS}; "
            "use fewer --trials, --rows, --kinds or --rates"
        )


def writable_dir(path: Path, flag: str = "--out") -> Path:
    """Create ``path`` if needed and check that a file can be written there."""
    if path.exists() and not path.is_dir():
        raise UsageError(f"{flag} {path}: not a directory")
    try:
        path.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path, prefix=".write-test.", suffix=".tmp")
        os.close(fd)
        os.unlink(tmp)
    except OSError as e:
        reason = e.strerror or type(e).__name__
        raise UsageError(f"{flag} {path}: cannot write there ({reason})") from None
    return path


def add_out_option(p: argparse.ArgumentParser, default: Path, more: str = "") -> None:
    """``--out DIR``: the output directory (``more``: the rest of its help after the default)."""
    p.add_argument(
        "--out",
        type=Path,
        default=default,
        metavar="DIR",
        help=f"output directory (default {default}{'; ' + more if more else ''})",
    )


def add_rows_option(p: argparse.ArgumentParser, quick: Sequence[str] = ()) -> None:
    """``--rows ROW ...``: only these rows of Table 1 (``quick``: the rows of ``--quick``)."""
    from experiments.table1 import ROWS

    keys = [r.key for r in ROWS]
    also = f"; {' '.join(quick)} with --quick" if quick else ""
    p.add_argument(
        "--rows",
        nargs="+",
        default=None,
        choices=keys,
        metavar="ROW",
        help=f"only these rows, of {' '.join(keys)} (default: all{also})",
    )


def add_progress_option(p: argparse.ArgumentParser) -> None:
    """``--no-progress``: every long run shows a tqdm progress bar on stderr unless told not to."""
    p.add_argument(
        "--no-progress", action="store_true", help="no progress bar (default: a bar on stderr)"
    )


def wrote(out: Path, names: Iterable[str] | None = None) -> str:
    """The last line of a long run: where its files went.

    ``wrote DIR/ (a.csv, b.md)`` for the files ``names`` in the directory ``out``,
    ``wrote FILE`` for the one file ``out``.
    """
    return f"wrote {out}" if names is None else f"wrote {out}/ ({', '.join(names)})"


def bench_parser(
    prog: str,
    description: str,
    out: Path,
    quick: str | None = None,
    options: Callable[[argparse.ArgumentParser], None] | None = None,
) -> Parser:
    """The command line of a benchmark (``python -m experiments.bench_*``).

    ``--out DIR`` (default ``out``), ``--quick`` when ``quick`` (its help) is
    given, the benchmark's own options (``options(parser)``) and
    ``--no-progress``, in this order; the exit codes of the one table as the
    epilog. Its body starts with :func:`writable_dir` and ends with
    :func:`write_results`.
    """
    p = Parser(prog=prog, description=description, epilog=_cli.exit_codes_help())
    add_out_option(p, out)
    if quick is not None:
        p.add_argument("--quick", action="store_true", help=quick)
    if options is not None:
        options(p)
    add_progress_option(p)
    return p


def table_csv(rows: Iterable[Mapping[str, object]], columns: Sequence[str]) -> str:
    """A benchmark's table as CSV text: the header ``columns``, then each row's values.

    Values are written as ``str`` gives them (floats exactly, unlike the
    rounded cells of :func:`experiments.runner.write_csv`: a benchmark's
    differences of 1e-16 must stay visible); a row without one of the columns
    raises ``KeyError``.
    """
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(columns), lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({c: r[c] for c in columns})
    return buf.getvalue()


def write_results(out: Path, files: Mapping[str, str], written: Sequence[str] = ()) -> ExitCode:
    """Write the texts ``{name: text}`` into the directory ``out``, each atomically.

    Then print the last line of the run (:func:`wrote`, naming ``written``, the
    files the benchmark wrote itself, first) and return ``ExitCode.OK``, the
    exit code of a benchmark that ran to its end.
    """
    for name, text in files.items():
        atomic_write_text(out / name, text)
    print(wrote(out, [*written, *files]))
    return ExitCode.OK


def run_command(
    prog: str,
    parser: argparse.ArgumentParser,
    argv: Sequence[str] | None,
    body: Callable[[Any], int],
    errors: Mapping[type[Exception], ExitCode] | None = None,
) -> int:
    """Parse ``argv`` and run ``body(args)`` (:func:`planning.cli.run_command`).

    Beside the user's mistakes of every command, the results store's refusals
    (:class:`~experiments.runner.StoreError`) are one line and exit code 4, and a
    ``--dask`` address without a scheduler exit code 2, unless ``errors`` (the
    command's own, looked up first) says otherwise.
    """
    known = dict(errors or {})
    known.setdefault(StoreError, ExitCode.STORE)
    known.setdefault(SchedulerUnreachable, ExitCode.USAGE)
    return _cli.run_command(prog, parser, argv, body, known)
