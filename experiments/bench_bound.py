"""Benchmark: the planner's admissible bound, bitsets against the numpy evaluation it replaced.

On the paper's example, the F2 mark searches of 13-21 hypotheses (3-5
candidates x 3-4 places, and 4 x 5), cautious F2 sets and a noisy F5 instance
(:mod:`experiments.bench.families`), it measures in one run, side by side:

* *bound*: the beliefs whose bound the planner asks for on that instance
  (recorded from one planner run), each evaluated by
  :meth:`planning.heuristics.Bounds._lower` (Python ints as bitsets and lists)
  and by :func:`planning._bounds_numpy.lower` (the numpy evaluation kept for
  comparison), mean microseconds per belief, the ratio, and the largest
  relative difference of the two values (a check: it must stay under 1e-12);
* *planner*: the whole exact search (``Planner(...).run()`` on a freshly
  compiled problem, grounding included), seconds, once with the planner's
  bound and once with the numpy one swapped in, the ratio and whether the
  optimum is the same.

Noisy instances are planned with the failure cost the planner benchmark uses
(:data:`experiments.bench.episodes.WRONG_ANCHOR_PENALTY`). Times are the
median of ``--repeats`` runs, alternating the two implementations, in CPU
seconds of this process (``time.process_time``: on a shared machine the
other processes' load does not count).

Usage::

    python -m experiments.bench_bound [--out DIR] [--quick] [--repeats N] [--no-progress]

The table is printed and written atomically to ``DIR/bench_bound.md`` and
``DIR/bench_bound.csv``.
"""

from __future__ import annotations

import argparse
import functools
import math
import statistics
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from anchoring._markdown import markdown_table
from belief.worlds import FloatArray
from experiments import cli
from experiments.bench.episodes import WRONG_ANCHOR_PENALTY
from experiments.bench.families import Instance, instances
from experiments.bench.instances import anchoring_domain, mark_search_text, problem
from planning import _bounds_numpy
from planning.domain import Domain
from planning.grounding import CompiledProblem
from planning.heuristics import Bounds
from planning.search import Planner

__all__ = ["bounded_beliefs", "main", "run"]

COLUMNS = [
    "instance",
    "hypotheses",
    "beliefs",
    "numpy_us",
    "bitset_us",
    "bound_ratio",
    "max_rel_diff",
    "nodes",
    "planner_numpy_s",
    "planner_s",
    "planner_ratio",
    "same_optimum",
]

QUICK = ("paper-example", "F2-mark-3x3-unit-s1", "F5-mark-1x3-fn0.2-fp0.05")
FULL = (
    "paper-example",
    "F2-mark-3x4-unit-s1",
    "F2-mark-3x4-euclidean-s1",
    "F2-mark-4x3-corridor-s1",
    "F2-mark-4x4-unit-s1",
    "F2-mark-4x4-euclidean-s1",
    "F2-mark-5x4-unit-s1",
    "F2-mark-5x4-euclidean-s1",
    "F2-cautious-2x3-unit-s1",
    "F2-cautious-2x4-euclidean-s1",
    "F5-mark-1x3-fn0.2-fp0.05",
    "F5-mark-1x4-fn0.1-fp0.05",
)


def _extra(domain: Domain) -> list[Instance]:
    """Table 1's largest shape, 4 candidates x 5 places (21 hypotheses), not in the families."""
    out = []
    for lay in ("unit", "euclidean"):
        rng = np.random.default_rng(np.random.SeedSequence([0, 2, 4, 5, 1]))
        text = mark_search_text(4, 5, rng, prior="random", layout=lay)
        out.append(Instance(f"F2-mark-4x5-{lay}-s1", "F2", problem(text, domain), None, 1.0))
    return out


def _planner(inst: Instance, c: CompiledProblem) -> Planner:
    return Planner(c, failure_cost=WRONG_ANCHOR_PENALTY if inst.noise is not None else None)


def bounded_beliefs(planner: Planner) -> list[tuple[int, FloatArray]]:
    """Run ``planner`` and return the beliefs whose bound it evaluated, in order."""
    seen: list[tuple[int, FloatArray]] = []
    own = planner.bounds._lower

    def record(k: int, w: FloatArray) -> float:
        seen.append((k, w.copy()))
        return own(k, w)

    planner.bounds._lower = record  # type: ignore[method-assign]
    try:
        planner.run()
    finally:
        del planner.bounds._lower  # the class's method again
    return seen


def _beliefs(inst: Instance, domain: Domain) -> list[tuple[int, FloatArray]]:
    """The beliefs whose bound the planner evaluates on ``inst`` (one exact run)."""
    return bounded_beliefs(_planner(inst, inst.compile(domain)))


def _timed_planner(inst: Instance, domain: Domain, numpy_bound: bool) -> tuple[float, float, int]:
    """Seconds, expected cost and nodes of one exact run (a fresh compiled problem)."""
    c = inst.compile(domain)
    t0 = time.process_time()
    p = _planner(inst, c)
    if numpy_bound:
        p.bounds._lower = functools.partial(_bounds_numpy.lower, p.bounds)  # type: ignore[method-assign]
    res = p.run()
    return time.process_time() - t0, res.expected_cost, p.nodes


def _per_call_us(
    fn: Callable[[int, FloatArray], float], beliefs: list[tuple[int, FloatArray]]
) -> float:
    t0 = time.process_time()
    for k, w in beliefs:
        fn(k, w)
    return (time.process_time() - t0) / len(beliefs) * 1e6


def _row(inst: Instance, domain: Domain, repeats: int) -> dict[str, object]:
    beliefs = _beliefs(inst, domain)
    b = Bounds(inst.compile(domain))
    ref = functools.partial(_bounds_numpy.lower, b)
    worst = 0.0
    for k, w in beliefs:  # the check first: it also fills both sides' per-state tables
        new, old = b._lower(k, w), ref(k, w)
        if new != old:
            worst = max(worst, abs(new - old) / abs(old) if math.isfinite(old) else math.inf)
    old_us, new_us, old_s, new_s = [], [], [], []
    cost_old = cost_new = 0.0
    nodes = 0
    for _ in range(repeats):
        old_us.append(_per_call_us(ref, beliefs))
        new_us.append(_per_call_us(b._lower, beliefs))
        t, cost_old, _ = _timed_planner(inst, domain, numpy_bound=True)
        old_s.append(t)
        t, cost_new, nodes = _timed_planner(inst, domain, numpy_bound=False)
        new_s.append(t)
    o_us, n_us = statistics.median(old_us), statistics.median(new_us)
    o_s, n_s = statistics.median(old_s), statistics.median(new_s)
    return {
        "instance": inst.name,
        "hypotheses": inst.n_hypotheses,
        "beliefs": len(beliefs),
        "numpy_us": o_us,
        "bitset_us": n_us,
        "bound_ratio": o_us / n_us,
        "max_rel_diff": worst,
        "nodes": nodes,
        "planner_numpy_s": o_s,
        "planner_s": n_s,
        "planner_ratio": o_s / n_s,
        "same_optimum": abs(cost_old - cost_new) <= 1e-9 * max(1.0, abs(cost_old)),
    }


def run(
    names: Sequence[str], repeats: int, extra: bool, progress: bool = False
) -> list[dict[str, object]]:
    """One row per named instance (and the 4 x 5 shapes when ``extra``), in that order.

    ``progress`` shows a tqdm bar (one step a row) on stderr.
    """
    from tqdm.auto import tqdm

    domain = anchoring_domain()
    by_name = {i.name: i for i in instances(quick=False, domain=domain) if i.name in names}
    chosen = [by_name[n] for n in names] + (_extra(domain) if extra else [])
    rows = []
    for inst in tqdm(chosen, unit="instance", disable=not progress):
        rows.append(_row(inst, domain, repeats))
    return rows


def _fmt(col: str, v: object) -> str:
    if isinstance(v, str):
        return v
    if isinstance(v, bool):
        return "yes" if v else "NO"
    assert isinstance(v, int | float)
    if col in ("hypotheses", "beliefs", "nodes"):
        return str(int(v))
    if col == "max_rel_diff":
        return f"{v:.1e}"
    if col.endswith("ratio"):
        return f"{v:.1f}x"
    return f"{v:.3g}"


def markdown(rows: Sequence[dict[str, object]]) -> str:
    """The table in markdown."""
    return markdown_table(COLUMNS, [[_fmt(c, r[c]) for c in COLUMNS] for r in rows])


PROG = "python -m experiments.bench_bound"
FILES = ("bench_bound.md", "bench_bound.csv")


def _options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--repeats",
        type=functools.partial(cli.bounded_count, maximum=100),
        default=3,
        help="timed runs per instance and implementation, the median kept (default: 3)",
    )


def _parser() -> argparse.ArgumentParser:
    return cli.bench_parser(
        PROG,
        "Benchmark the planner's admissible bound (bitsets) against the numpy "
        "evaluation it replaced, on the beliefs the planner bounds, and the whole exact search "
        "with each; prints the table and writes it to --out.",
        Path("results/bench_bound"),
        quick="three small instances, for the tests (default: all)",
        options=_options,
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark, print the table, write it to ``--out``; return the exit code."""
    return cli.run_command(PROG, _parser(), argv, _main)


def _main(args: argparse.Namespace) -> int:
    out = cli.writable_dir(args.out)
    names = QUICK if args.quick else FULL
    rows = run(names, args.repeats, extra=not args.quick, progress=not args.no_progress)
    md = markdown(rows)
    title = "# The planner's bound: bitsets vs numpy (times: median, one run)\n\n"
    print(md)
    return cli.write_results(
        out, {FILES[0]: title + md + "\n", FILES[1]: cli.table_csv(rows, COLUMNS)}
    )


if __name__ == "__main__":
    raise SystemExit(main())
