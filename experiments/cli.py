"""What the experiment commands share on their command line: checked values, one-line errors.

A value a user can get wrong is checked where it is parsed (the ``type=`` of
its argument) or before anything is allocated or written, and a wrong one is a
*usage error*: one line on stderr, ``python -m experiments COMMAND: what is
wrong``, and exit code 2 (:data:`experiments.runner.EXIT_USAGE`), never a
traceback. The results store's refusals (:class:`experiments.runner.StoreError`)
are one line too, with exit code 4 (:data:`experiments.runner.EXIT_STORE`).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

from experiments.runner import EXIT_STORE, EXIT_USAGE, StoreError
from experiments.watchdog import check_limit

__all__ = [
    "MAX_RUN_TRIALS",
    "MAX_TRIALS",
    "MAX_WORKERS",
    "SENSOR_MODELS",
    "Parser",
    "UsageError",
    "bounded_count",
    "check_run_size",
    "count",
    "probability",
    "run_command",
    "seconds",
    "seed",
    "sensor_model_choice",
    "sensor_model_params",
    "sensor_model_text",
    "workers",
    "writable_dir",
]

MAX_TRIALS = 10_000
"""The most trials per cell (``--trials``)."""
MAX_RUN_TRIALS = 200_000
"""The most trials in one run (cells x ``--trials``), checked before any is allocated."""
MAX_WORKERS = 256
"""The most worker processes (``--workers``)."""


class UsageError(Exception):
    """A value on the command line that cannot be used (a one-line message)."""


class Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors raise :class:`UsageError` instead of exiting."""

    def error(self, message: str) -> NoReturn:
        """Raise the parse error as a :class:`UsageError`."""
        raise UsageError(message)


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


def sensor_model_text(text: str) -> str:
    """A sensor-model file's text, checked (``--true-sensors``): a one-line error otherwise."""
    from anchoring.errors import ParseError
    from anchoring.sexpr import read_file
    from belief.errors import BeliefError
    from belief.sensor_model import SensorModel

    try:
        SensorModel.load(text)
        return read_file(text)  # a regular file of at most 4 MiB (a FIFO is refused, not read)
    except (BeliefError, ParseError) as e:
        raise argparse.ArgumentTypeError(str(e)) from None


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
    :func:`experiments.table1.belief_model`).
    """
    if choice in SENSOR_MODELS:
        return {"sensor_model": choice}
    try:
        return {"sensor_model": "file", "sensor_model_text": sensor_model_text(choice)}
    except argparse.ArgumentTypeError as e:  # the file changed since it was parsed
        raise UsageError(f"--sensor-model {choice}: {e}") from None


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
    p.add_argument(
        "--out", type=Path, default=out, help="output directory (locked while the run uses it)"
    )
    p.add_argument(
        "--workers",
        type=workers,
        default=2,
        help=f"local worker processes (default 2; at most {MAX_WORKERS}; 1 runs the trials "
        "in this process)",
    )
    p.add_argument("--dask", default=None, metavar="ADDRESS|local", help="run on a Dask cluster")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--restart",
        action="store_true",
        help="discard the trials recorded in --out and start over (a resume refuses trials "
        "of another seed, configuration or code version)",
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


def run_command(
    prog: str,
    parser: argparse.ArgumentParser,
    argv: Sequence[str] | None,
    body: Callable[[argparse.Namespace], int],
) -> int:
    """Parse ``argv`` and run ``body(args)``; usage errors and store refusals become one line."""
    try:
        args: Any = parser.parse_args(argv)
        return body(args)
    except UsageError as e:
        print(f"{prog}: {e}", file=sys.stderr)
        return EXIT_USAGE
    except StoreError as e:
        print(f"{prog}: {e}", file=sys.stderr)
        return EXIT_STORE
