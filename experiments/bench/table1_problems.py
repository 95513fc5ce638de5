"""The recovery problems the Table 1 loop plans, dumped as ``ptl-problem`` files (family T1).

Usage::

    python -m experiments.bench.table1_problems [--row b4] [--trials N] [--seed S]
                                                [--out DIR] [--no-progress]

Runs ``N`` trials of one Table 1 row in every run mode (:func:`experiments.table1.play_reports`,
the trials of ``python -m experiments reproduce``), keeps the problems the recovery loop
planned (each report's ``problems``, the :func:`planning.format_problem` text it planned),
removes repeats, and writes them to ``DIR`` as ``<row>-NNN.ptl`` with the domain the loop
planned them in (``domain.ptl``) and ``index.json`` (the trial each came from). The
benchmark loads them as its family ``T1`` (:func:`load`). The committed set is
``experiments/bench/data/table1`` (``docs/benchmark.md`` gives the command that made it).
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Iterator, Sequence
from importlib import resources
from pathlib import Path

from experiments import cli
from experiments.runner import atomic_write_text
from planning.cli import ExitCode, exit_codes_help
from planning.domain import Domain
from planning.parser import parse_domain, parse_problem
from planning.problem import Problem

__all__ = ["DATA", "dump", "load", "main"]

DATA = "data/table1"
"""The committed problems, relative to this package."""

PROG = "python -m experiments.bench.table1_problems"


def dump(
    out: Path, row: str = "b4", trials: int = 30, seed: int = 0, progress: bool = False
) -> list[str]:
    """Run the trials and write the problems; return the names of the files written."""
    from tqdm.auto import tqdm

    from experiments import table1
    from planning.recovery.domain import anchoring_domain, domain_text
    from planning.recovery.formulation import needed_observables

    specs = table1.trial_specs(seed, trials, rows=[table1.ROW_BY_KEY[row]])
    texts: dict[str, str] = {}
    for spec in tqdm(specs, unit="trial", disable=not progress):
        for rep in table1.play_reports(spec).reports:
            for text in rep.problems:
                texts.setdefault(text, spec.trial_id)
    probs = {t: parse_problem(t, "<recovery problem>") for t in texts}
    # the sensing actions the loop's recovery_domain generates for these problems
    declared = dict(anchoring_domain().fluents)
    needed = frozenset(
        n for p in probs.values() for n in needed_observables(p) if n[0] not in declared
    )
    names = ["domain.ptl"]
    atomic_write_text(out / "domain.ptl", domain_text(None, needed))
    index = []
    for i, (text, trial) in enumerate(texts.items()):
        name = f"{row}-{i:03d}.ptl"
        atomic_write_text(out / name, text)
        index.append({"file": name, "trial": trial, "hypotheses": len(probs[text].hypotheses)})
        names.append(name)
    meta = {"row": row, "trials": trials, "seed": seed, "problems": index}
    atomic_write_text(out / "index.json", json.dumps(meta, indent=1) + "\n")
    return [*names, "index.json"]


def load(folder: Path | None = None) -> tuple[Domain, Iterator[tuple[str, Problem]]]:
    """The dumped domain and its problems (``name``, problem), in file order."""
    base = Path(str(resources.files("experiments.bench") / DATA)) if folder is None else folder
    domain = parse_domain((base / "domain.ptl").read_text("utf-8"), str(base / "domain.ptl"))
    files = sorted(p for p in base.glob("*.ptl") if p.name != "domain.ptl")

    def gen() -> Iterator[tuple[str, Problem]]:
        for p in files:
            yield p.stem, parse_problem(p.read_text("utf-8"), str(p), domain=domain)

    return domain, gen()


def _parser() -> argparse.ArgumentParser:
    p = cli.Parser(
        prog=PROG,
        description="Dump the recovery problems that the Table 1 trials of one row plan "
        "(every run mode) as ptl-problem files with their domain, for the planner benchmark.",
        epilog=exit_codes_help(),
    )
    from experiments.table1 import ROW_BY_KEY

    p.add_argument("--row", default="b4", choices=list(ROW_BY_KEY), help="the row (default b4)")
    p.add_argument("--trials", type=cli.count, default=30, help="trials per mode (default 30)")
    p.add_argument("--seed", type=cli.seed, default=0, help="seed of the trials (default 0)")
    cli.add_out_option(p, Path("results/table1_problems"))
    cli.add_progress_option(p)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Dump the problems (see the module docstring); return the exit code."""
    return cli.run_command(PROG, _parser(), argv, _main)


def _main(args: argparse.Namespace) -> int:
    out: Path = cli.writable_dir(args.out)
    names = dump(out, args.row, args.trials, args.seed, progress=not args.no_progress)
    print(cli.wrote(out, names))
    return ExitCode.OK


if __name__ == "__main__":
    raise SystemExit(main())
