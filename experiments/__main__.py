"""Command line of the experiments: ``python -m experiments COMMAND [options]``.

Commands are registered in :data:`COMMANDS` (name -> module with a
``main(argv) -> int``), so that a new experiment is one more entry, not a
new branch of an if/elif chain. Errors and exit codes are those of every
command of the library (:mod:`planning.cli`).
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Sequence

from planning.cli import ExitCode, UsageError, exit_codes_help, guarded

PROG = "python -m experiments"

COMMANDS = {
    "reproduce": ("experiments.reproduce", "reproduce the paper's Table 1 in simulation"),
    "demo": ("experiments.demo", "print the paper's anchoring situations, step by step"),
    "faults": ("experiments.faults", "recovery under injected faults, both modes"),
    "explain": ("experiments.explain", "why a reproduce run's rows come out as they do"),
    "calibrate": ("experiments.calibrate", "measure the camera's sensor model on seeded scenes"),
}


def _help() -> str:
    lines = [f"usage: {PROG} COMMAND [options]", "", "commands:"]
    lines += [f"  {name:12s} {text}" for name, (_, text) in COMMANDS.items()]
    lines += ["", f"{PROG} COMMAND --help lists a command's options.", ""]
    lines.append(
        exit_codes_help(
            ExitCode.HANG,
            ExitCode.STORE,
            ExitCode.BAD_INPUT,
            failures="the command found failures (reproduce, faults: a trial's internal error; "
            "calibrate: no sensor model)",
        )
    )
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Dispatch to the command named by the first argument; return its exit code."""
    args = list(sys.argv[1:] if argv is None else argv)
    return guarded(PROG, lambda: _dispatch(args))


def _dispatch(args: list[str]) -> int:
    known = ", ".join(COMMANDS)
    if not args:
        raise UsageError(f"no command given; the commands are {known} (see --help)")
    if args[0] in ("-h", "--help"):
        print(_help())
        return ExitCode.OK
    name, rest = args[0], args[1:]
    if name not in COMMANDS:
        raise UsageError(f"unknown command {name!r}; the commands are {known} (see --help)")
    module = importlib.import_module(COMMANDS[name][0])  # a Ctrl-C while importing is one line
    code: int = module.main(rest)
    return code


if __name__ == "__main__":
    raise SystemExit(main())
