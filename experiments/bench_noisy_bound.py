"""Benchmark: the two-world bound for noisy beliefs (:mod:`planning.noisy_bound`), on and off.

On the noisy instances of paper scale (:mod:`experiments.bench.families`: F5,
the camera with misses 5-30% and false marks 0-5%; ``--family F3`` adds the
e-nose with confusion), planned with the benchmark's failure cost
(:data:`experiments.bench.episodes.WRONG_ANCHOR_PENALTY`), it runs the exact
search (deepening, grounding included) twice per instance in one run, the new
bound switched off and on, alternating, and prints side by side:

* the root bound over the objective of the plan found (the smaller of the two
  runs' objectives: both are real plans, and the deepening may stop at
  different depths);
* CPU seconds (``time.process_time``) and beliefs expanded, and their ratios;
* whether the plan is proved optimal for every depth
  (``PlanResult.unbounded_optimal``).

The last row summarizes: median root ratio, the 95th percentile of the times,
the total nodes, and the share proved optimal for every depth.

Usage::

    python -m experiments.bench_noisy_bound [--out DIR] [--family F5 F3] [--quick] [--no-progress]
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from anchoring._markdown import markdown_table
from experiments import cli
from experiments.bench.episodes import WRONG_ANCHOR_PENALTY
from experiments.bench.families import Instance, instances
from experiments.bench.instances import anchoring_domain
from planning.domain import Domain
from planning.search import Planner

__all__ = ["main", "run"]

COLUMNS = [
    "instance",
    "hypotheses",
    "objective",
    "root_before",
    "root_after",
    "s_before",
    "s_after",
    "time_ratio",
    "nodes_before",
    "nodes_after",
    "nodes_ratio",
    "proved_before",
    "proved_after",
]

QUICK = ("F5-mark-1x3-fn0.05-fp0", "F5-mark-1x3-fn0.2-fp0.05")


def _one(inst: Instance, domain: Domain, new_bound: bool) -> tuple[float, float, int, bool, float]:
    """CPU seconds, objective, nodes, proved for every depth, root bound (a fresh problem)."""
    c = inst.compile(domain)
    t0 = time.process_time()
    p = Planner(c, failure_cost=WRONG_ANCHOR_PENALTY, noisy_bound=new_bound)
    res = p.run()
    seconds = time.process_time() - t0
    root = p._h(c.initial_known, c.prior, b"root")  # the search's root bound (cached)
    return seconds, res.objective, p.nodes, res.unbounded_optimal, root


def _row(inst: Instance, domain: Domain) -> dict[str, object]:
    s0, obj0, n0, u0, r0 = _one(inst, domain, new_bound=False)
    s1, obj1, n1, u1, r1 = _one(inst, domain, new_bound=True)
    best = min(obj0, obj1)
    return {
        "instance": inst.name,
        "hypotheses": inst.n_hypotheses,
        "objective": best,
        "root_before": r0 / best,
        "root_after": r1 / best,
        "s_before": s0,
        "s_after": s1,
        "time_ratio": s0 / max(s1, 1e-9),
        "nodes_before": n0,
        "nodes_after": n1,
        "nodes_ratio": n0 / max(n1, 1),
        "proved_before": u0,
        "proved_after": u1,
    }


def summary(rows: Sequence[dict[str, object]]) -> dict[str, object]:
    """Medians of the root ratios, p95 of the times, totals of the nodes, shares proved."""

    def col(name: str) -> list[float]:
        return [float(r[name]) for r in rows]  # type: ignore[arg-type]

    p95 = {c: float(np.percentile(col(c), 95)) for c in ("s_before", "s_after")}
    nodes = {c: sum(col(c)) for c in ("nodes_before", "nodes_after")}
    return {
        "instance": f"all {len(rows)} (median / p95 / total / share)",
        "hypotheses": "",
        "objective": "",
        "root_before": statistics.median(col("root_before")),
        "root_after": statistics.median(col("root_after")),
        "s_before": p95["s_before"],
        "s_after": p95["s_after"],
        "time_ratio": sum(col("s_before")) / max(sum(col("s_after")), 1e-9),
        "nodes_before": nodes["nodes_before"],
        "nodes_after": nodes["nodes_after"],
        "nodes_ratio": nodes["nodes_before"] / max(nodes["nodes_after"], 1.0),
        "proved_before": f"{sum(bool(r['proved_before']) for r in rows)}/{len(rows)}",
        "proved_after": f"{sum(bool(r['proved_after']) for r in rows)}/{len(rows)}",
    }


def run(
    families: Sequence[str], quick: bool = False, progress: bool = False
) -> list[dict[str, object]]:
    """One row per noisy paper-scale instance of ``families`` (``quick``: two small ones)."""
    from tqdm.auto import tqdm

    domain = anchoring_domain()
    chosen = [
        i
        for i in instances(quick=False, domain=domain)
        if i.family in families
        and i.paper_scale
        and i.noise is not None
        and (not quick or i.name in QUICK)
    ]
    return [_row(i, domain) for i in tqdm(chosen, unit="instance", disable=not progress)]


def _fmt(col: str, v: object) -> str:
    if isinstance(v, str):
        return v
    if isinstance(v, bool):
        return "yes" if v else "no"
    assert isinstance(v, int | float)
    if col.startswith(("hypotheses", "nodes_b", "nodes_a")):
        return str(int(v))
    if col.startswith("root"):
        return f"{v:.0%}"
    if col.endswith("ratio"):
        return f"{v:.2f}x"
    return f"{v:.3g}"


def markdown(rows: Sequence[dict[str, object]]) -> str:
    """The table in markdown, with the summary row last."""
    table = [*rows, summary(rows)] if rows else []
    return markdown_table(COLUMNS, [[_fmt(c, r[c]) for c in COLUMNS] for r in table])


PROG = "python -m experiments.bench_noisy_bound"
FILES = ("bench_noisy_bound.md", "bench_noisy_bound.csv")


def _parser() -> argparse.ArgumentParser:
    def options(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "--family",
            nargs="+",
            choices=("F5", "F3"),
            default=["F5"],
            help="instance families (default: F5, the noisy camera)",
        )

    return cli.bench_parser(
        PROG,
        "Benchmark the two-world bound for noisy beliefs (planning.noisy_bound): "
        "the exact search on the noisy paper-scale instances with the bound off and on, side by "
        "side; prints the table and writes it to --out.",
        Path("results/bench_noisy_bound"),
        quick="two small instances, for the tests (default: every noisy paper-scale instance)",
        options=options,
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark, print the table, write it to ``--out``; return the exit code."""
    return cli.run_command(PROG, _parser(), argv, _main)


def _main(args: argparse.Namespace) -> int:
    out = cli.writable_dir(args.out)
    rows = run(args.family, quick=args.quick, progress=not args.no_progress)
    md = markdown(rows)
    title = "# The two-world bound for noisy beliefs, off and on (one run, CPU seconds)\n\n"
    print(md)
    return cli.write_results(
        out, {FILES[0]: title + md + "\n", FILES[1]: cli.table_csv(rows, COLUMNS)}
    )


if __name__ == "__main__":
    raise SystemExit(main())
