"""Command line of the experiments: ``python -m experiments COMMAND [options]``.

Commands are registered in :data:`COMMANDS` (name -> module with a
``main(argv) -> int``), so that a new experiment is one more entry, not a
new branch of an if/elif chain.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Sequence

COMMANDS = {
    "reproduce": ("experiments.reproduce", "reproduce the paper's Table 1 in simulation"),
    "demo": ("experiments.demo", "walk through the paper's anchoring situations"),
    "faults": ("experiments.faults", "recovery under injected faults, both modes"),
    "explain": ("experiments.explain", "why a reproduce run's rows come out as they do"),
    "calibrate": ("experiments.calibrate", "measure the camera's sensor model on seeded scenes"),
}


def main(argv: Sequence[str] | None = None) -> int:
    """Dispatch to the command named by the first argument."""
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help"):
        print("usage: python -m experiments COMMAND [options]\n\ncommands:")
        for name, (_, text) in COMMANDS.items():
            print(f"  {name:12s} {text}")
        return 0 if args else 2
    name, rest = args[0], args[1:]
    if name not in COMMANDS:
        print(f"python -m experiments: unknown command {name!r} (try --help)", file=sys.stderr)
        return 2
    module = importlib.import_module(COMMANDS[name][0])
    code: int = module.main(rest)
    return code


if __name__ == "__main__":
    raise SystemExit(main())
