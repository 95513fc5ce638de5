"""What every command line of the library shares: one table of exit codes, one-line errors.

Every command (``python -m planning plan``, ``python -m experiments COMMAND``, the
``python -m experiments.bench_*`` benchmarks) runs through :func:`run_command`, so that a
user's mistake is one line on stderr, ``PROG: what is wrong``, and an :class:`ExitCode`,
never a traceback:

* a bad option, value or combination of options (argparse's errors, which :class:`Parser`
  raises as :class:`UsageError`), an ``--out`` that cannot be written:
  :attr:`ExitCode.USAGE`;
* a file named on the command line that is missing, unreadable or malformed
  (:class:`BadInputError`, with the file and where in it): :attr:`ExitCode.BAD_INPUT`;
* Ctrl-C (``KeyboardInterrupt``, its message if it has one, e.g. how many trials are kept):
  :attr:`ExitCode.INTERRUPTED`;
* the output closed by its reader (``... | head -1``): :attr:`ExitCode.BROKEN_PIPE`, and no
  message, as a Unix tool stops when its pipe closes.

A command names the other typed errors it reports this way (``errors=``, e.g. the results
store's refusals); any other exception is a bug and keeps its traceback.
"""

from __future__ import annotations

import argparse
import enum
import os
import select
import sys
import textwrap
from collections.abc import Callable, Mapping, Sequence
from typing import Any, NoReturn

__all__ = [
    "EXIT_CODES",
    "BadInputError",
    "CommandError",
    "ExitCode",
    "FailuresFound",
    "HelpFormatter",
    "Parser",
    "UsageError",
    "exit_codes_help",
    "guarded",
    "run_command",
]


class ExitCode(enum.IntEnum):
    """The exit codes of every command line of the library (meanings: :data:`EXIT_CODES`)."""

    OK = 0
    FAILURES = 1
    USAGE = 2
    HANG = 3
    STORE = 4
    BAD_INPUT = 5
    INTERRUPTED = 130
    BROKEN_PIPE = 141


EXIT_CODES: Mapping[ExitCode, str] = {
    ExitCode.OK: "done",
    ExitCode.FAILURES: "done, and the command found failures (each command says which)",
    ExitCode.USAGE: "usage error: a bad option, value or combination of options, or an --out "
    "that cannot be written; nothing ran",
    ExitCode.HANG: "at least one trial hung, and none ended in an internal error",
    ExitCode.STORE: "the results store in --out refused: in use by another run, trials of "
    "another run (another --seed, --trials, ...: use another --out, or --restart), or a "
    "corrupt row",
    ExitCode.BAD_INPUT: "a file named on the command line is missing, unreadable or malformed",
    ExitCode.INTERRUPTED: "interrupted (Ctrl-C): what was finished is kept, nothing is "
    "half-written",
    ExitCode.BROKEN_PIPE: "the output was closed by its reader (piped into head, say): no message",
}
"""What each exit code means, for every command (the ``--help`` epilogs and ``docs/cli.md``)."""

_ALWAYS = (ExitCode.OK, ExitCode.USAGE, ExitCode.INTERRUPTED, ExitCode.BROKEN_PIPE)


def exit_codes_help(*codes: ExitCode, failures: str | None = None) -> str:
    """The ``--help`` epilog: the exit codes a command can return, from :data:`EXIT_CODES`.

    Every command can return 0, 2, 130 and 141; ``codes`` adds the others it can
    return, and ``failures`` says what :attr:`ExitCode.FAILURES` means for it (and
    adds that code). One code a line, wrapped to 79 columns.
    """
    chosen = set(_ALWAYS) | set(codes) | ({ExitCode.FAILURES} if failures else set())
    if ExitCode.FAILURES in chosen and not failures:
        raise ValueError("exit code 1 needs its meaning for the command (failures=...)")
    lines = ["exit codes:"]
    for code in sorted(chosen):
        text = failures if code is ExitCode.FAILURES and failures else EXIT_CODES[code]
        lead = f"  {int(code):<5}"
        lines += textwrap.wrap(text, 79, initial_indent=lead, subsequent_indent=" " * len(lead))
    return "\n".join(lines)


class CommandError(Exception):
    """A mistake of the command's user: one line on stderr and :attr:`exit_code`.

    Parameters
    ----------
    message : str
        What is wrong and where (one line).
    prog : str, optional
        The command that reports it (default: the one :func:`run_command` runs).
    """

    exit_code: ExitCode = ExitCode.USAGE

    def __init__(self, message: str, prog: str | None = None) -> None:
        super().__init__(" ".join(message.split()))
        self.prog = prog


class UsageError(CommandError):
    """A bad option, value or combination of options, or an ``--out`` that cannot be written."""

    exit_code = ExitCode.USAGE


class FailuresFound(CommandError):
    """The command ran and found failures (no plan exists, no model can be made)."""

    exit_code = ExitCode.FAILURES


class BadInputError(CommandError):
    """A file named on the command line is missing, unreadable or malformed."""

    exit_code = ExitCode.BAD_INPUT


class HelpFormatter(argparse.HelpFormatter):
    """argparse's formatter, keeping a text's paragraphs and its indented lines (commands).

    argparse wraps a description or epilog into one paragraph; this one wraps each
    paragraph (separated by a blank line) and prints a paragraph with an indented
    line, such as a command to copy or a table, as it is.
    """

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        out = []
        for para in text.split("\n\n"):
            if any(line.startswith("  ") for line in para.splitlines()):
                out.append("\n".join(indent + line for line in para.splitlines()))
            else:
                out.append(
                    textwrap.fill(
                        " ".join(para.split()),
                        width,
                        initial_indent=indent,
                        subsequent_indent=indent,
                        break_on_hyphens=False,  # keep --an-option whole
                    )
                )
        return "\n\n".join(out)

    def _split_lines(self, text: str, width: int) -> list[str]:
        return textwrap.wrap(" ".join(text.split()), width, break_on_hyphens=False)


class Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors raise :class:`UsageError` instead of exiting.

    Its subparsers are of this class too, and name their own command in the error.
    Descriptions and epilogs keep their paragraphs (:class:`HelpFormatter`).
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        """Raise the parse error as a :class:`UsageError`."""
        raise UsageError(message, self.prog)


def run_command(
    prog: str,
    parser: argparse.ArgumentParser,
    argv: Sequence[str] | None,
    body: Callable[[Any], int],
    errors: Mapping[type[Exception], ExitCode] | None = None,
) -> int:
    """Parse ``argv`` and return ``body(args)``, the user's mistakes as one line and a code.

    ``errors`` maps the typed errors the command reports as one line (their message)
    to their exit codes; see :func:`guarded` and the module text.
    """

    def parse_and_run() -> int:
        try:
            args = parser.parse_args(argv)
        except SystemExit as e:  # --help (argparse's errors raise UsageError instead)
            return e.code if isinstance(e.code, int) else ExitCode.OK
        return body(args)

    return guarded(prog, parse_and_run, errors)


def guarded(
    prog: str,
    fn: Callable[[], int],
    errors: Mapping[type[Exception], ExitCode] | None = None,
) -> int:
    """``fn()``, with the user's mistakes, Ctrl-C and a closed output as one line and a code."""
    try:
        code = fn()
        sys.stdout.flush()  # a closed pipe shows here, not in the interpreter's last flush
        return code
    except CommandError as e:
        _say(e.prog or prog, str(e))
        return e.exit_code
    except KeyboardInterrupt as e:
        _say(prog, str(e) or "interrupted")
        return ExitCode.INTERRUPTED
    except BrokenPipeError:
        if not _stdout_closed():  # a pipe of the program's own (a worker's): a bug
            raise
        _discard_stdout()
        return ExitCode.BROKEN_PIPE
    except Exception as e:
        known = next((c for t, c in (errors or {}).items() if isinstance(e, t)), None)
        if known is None:
            raise
        _say(prog, str(e))
        return known


def _say(prog: str, message: str) -> None:
    print(f"{prog}: {' '.join(message.split())}", file=sys.stderr, flush=True)


def _stdout_closed() -> bool:
    """Whether the reader of stdout has gone (the broken pipe was stdout's)."""
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        return True
    except (OSError, ValueError):
        return False
    if not hasattr(select, "poll"):
        return False
    try:
        poller = select.poll()
        poller.register(sys.stdout.fileno(), select.POLLOUT)
        # a pipe's write end polls POLLERR once its read end is closed
        return any(ev & select.POLLERR for _, ev in poller.poll(0))
    except (OSError, ValueError):
        return False


def _discard_stdout() -> None:
    """Point stdout at ``/dev/null``, so that the interpreter's last flush does not fail."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass
