"""Benchmark: the gtsam belief record vs its compiled dense numpy form.

For 2, 5, 10, 20, 50 candidates and 1-3 symbols (the candidates shared, with
mutual exclusion), it times in one run, side by side:

* *build*: make the belief from scratch (a prior on each ``(anchor s)`` from
  matching degrees, one position likelihood per symbol, pairwise exclusion)
  and compute every symbol's marginal: gtsam (record -> ``DiscreteFactorGraph``
  -> ``DiscreteMarginals``) vs dense (record -> numpy joint -> sums);
* *update*: enter one observation (a look for a mark on one candidate,
  ``P(seen | anchor s)``) and recompute the marginals: gtsam (strict
  ``observe``: graph rebuilt and solved) vs dense (elementwise multiply);
* the planner's hypothetical update with a pre-compiled observation table
  (dense ``posterior``), in microseconds;
* the largest difference between the two forms' posteriors (a check);
* the same for the paper's latent model (rows ``latent``): one symbol, n
  (can, ball) candidates, each ball with hidden ``(mark)`` and
  ``(mark-visible-from)`` over 3 places, built from the formulated
  hypotheses. Its dense joint grows as ``(n+1) * 8^n``, so it is "n/a"
  beyond about 6 candidates (the gtsam record has no such limit).

Usage::

    python -m experiments.bench_belief [--out DIR] [--quick]

The table is printed and written atomically to ``DIR/bench_belief.md`` and
``DIR/bench_belief.csv``.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from anchoring import Percept, find_situation, parse_description
from anchoring._markdown import markdown_table
from belief.construct import belief_from_hypotheses
from belief.dense import DenseBelief
from belief.discrete import AnchorBelief
from belief.errors import BeliefTooLarge
from belief.hypotheses import formulate
from belief.hypothesis_set import HypothesisSet, Viewpoints
from belief.sensor_models import ObservationModel, mark_detector
from experiments import cli

__all__ = ["main", "run"]

COLUMNS = [
    "model",
    "candidates",
    "symbols",
    "joint_size",
    "gtsam_build_ms",
    "dense_build_ms",
    "build_ratio",
    "gtsam_update_ms",
    "dense_update_ms",
    "update_ratio",
    "dense_compiled_update_us",
    "max_abs_diff",
]


def _record(n: int, s: int, rng: np.random.Generator) -> AnchorBelief:
    b = AnchorBelief()
    pids = [f"pi{i}" for i in range(n)]
    for k in range(s):
        sym = f"s{k}"
        b.add_symbol(sym, pids, prior=rng.uniform(0.3, 1.0, n), p_none=0.1)
        lik = {p: float(x) for p, x in zip(pids, rng.uniform(0.05, 1.0, n), strict=True)}
        lik["f"] = 0.2
        b.add_anchor_likelihood(sym, lik, f"position gating of {sym}")
    b.exclude_all()
    return b


def _look(n: int, target: int, p_det: float = 0.9, p_fa: float = 0.02) -> ObservationModel:
    """Looking for the mark of candidate ``target``: depends on (anchor s0)."""
    vals = (*(f"pi{i}" for i in range(n)), "f")
    seen = np.full(n + 1, p_fa)
    seen[target] = p_det
    return ObservationModel(
        f"look-at pi{target}",
        (("anchor", "s0"),),
        (vals,),
        ("t", "f"),
        np.stack([seen, 1 - seen], 1),
    )


def _median_ms(fn: Callable[[], object], reps: int) -> float:
    ts = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        ts.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(ts)


def _row(n: int, s: int, reps: int, rng: np.random.Generator) -> dict[str, object]:
    seed = int(rng.integers(2**31))
    symbols = [("anchor", f"s{k}") for k in range(s)]

    def gtsam_build() -> AnchorBelief:
        b = _record(n, s, np.random.default_rng(seed))
        for a in symbols:
            b.marginal(a)
        return b

    def dense_build() -> DenseBelief:
        d = DenseBelief.from_belief(_record(n, s, np.random.default_rng(seed)))
        for a in symbols:
            d.marginal(a)
        return d

    look = _look(n, 0)
    base = gtsam_build()
    dense = dense_build()

    def gtsam_update() -> AnchorBelief:
        b = base.copy()
        b.observe(look, "f")
        for a in symbols:
            b.marginal(a)
        return b

    def dense_update() -> DenseBelief:
        d = dense.copy()
        d.observe(look, "f")
        for a in symbols:
            d.marginal(a)
        return d

    compiled = dense.compile(look)
    t_b_g = _median_ms(gtsam_build, reps)
    t_b_d = _median_ms(dense_build, reps)
    t_u_g = _median_ms(gtsam_update, reps)
    t_u_d = _median_ms(dense_update, reps)
    inner = max(20, reps * 20)
    t0 = time.perf_counter()
    for _ in range(inner):
        dense.posterior(compiled, "f")
    t_c = (time.perf_counter() - t0) / inner * 1e6
    g_after, d_after = gtsam_update(), dense_update()
    diff = max(float(np.abs(g_after.marginal(a) - d_after.marginal(a)).max()) for a in symbols)
    return {
        "model": "anchor",
        "candidates": n,
        "symbols": s,
        "joint_size": (n + 1) ** s,
        "gtsam_build_ms": t_b_g,
        "dense_build_ms": t_b_d,
        "build_ratio": t_b_g / t_b_d,
        "gtsam_update_ms": t_u_g,
        "dense_update_ms": t_u_d,
        "update_ratio": t_u_g / t_u_d,
        "dense_compiled_update_us": t_c,
        "max_abs_diff": diff,
    }


VIEW = Viewpoints(("r1_2", "r1_3", "r1_4"))
CAN_BALL = "(and (shape g1 = garbage-can) (near g1 b1 = t) (shape b1 = ball) (mark b1 = t))"


def _paper_scene(n: int) -> HypothesisSet:
    """The paper's example with ``n`` (can, ball) pairs: hypotheses with latent marks."""
    ps = []
    for i in range(n):
        at = np.array([3.0 * i, 0.0])
        ps.append(Percept(f"c{i}", properties={"shape": {"garbage-can": 1.0}}, position=at))
        ps.append(
            Percept(
                f"b{i}", properties={"shape": {"ball": 1.0}}, position=at + np.array([0.4, 0.0])
            )
        )
    return formulate(find_situation(parse_description(CAN_BALL), ps), viewpoints=VIEW)


def _latent_row(n: int, reps: int) -> dict[str, object]:
    """One symbol, ``n`` candidates, each with (mark, mark-visible-from) latent fluents."""
    hs = _paper_scene(n)
    anchor = ("anchor", "g1")
    look = mark_detector("b0", "r1_2", VIEW)

    def gtsam_build() -> AnchorBelief:
        b = belief_from_hypotheses(hs)
        b.marginal(anchor)
        return b

    base = gtsam_build()

    def gtsam_update() -> AnchorBelief:
        b = base.copy()
        b.observe(look, "f")
        b.marginal(anchor)
        return b

    row: dict[str, object] = {
        "model": "latent",
        "candidates": n,
        "symbols": 1,
        "joint_size": int(np.prod([v.cardinality for v in base.registry], dtype=np.float64)),
        "gtsam_build_ms": _median_ms(gtsam_build, reps),
        "gtsam_update_ms": _median_ms(gtsam_update, reps),
    }
    try:
        dense = DenseBelief.from_belief(base)
    except BeliefTooLarge:
        for c in ("dense_build_ms", "build_ratio", "dense_update_ms", "update_ratio",
                  "dense_compiled_update_us", "max_abs_diff"):  # fmt: skip
            row[c] = float("nan")
        return row

    def dense_build() -> DenseBelief:
        d = DenseBelief.from_belief(belief_from_hypotheses(hs))
        d.marginal(anchor)
        return d

    def dense_update() -> DenseBelief:
        d = dense.copy()
        d.observe(look, "f")
        d.marginal(anchor)
        return d

    compiled = dense.compile(look)
    row["dense_build_ms"] = _median_ms(dense_build, reps)
    row["dense_update_ms"] = _median_ms(dense_update, reps)
    row["build_ratio"] = float(row["gtsam_build_ms"]) / float(row["dense_build_ms"])  # type: ignore[arg-type]
    row["update_ratio"] = float(row["gtsam_update_ms"]) / float(row["dense_update_ms"])  # type: ignore[arg-type]
    inner = 20
    t0 = time.perf_counter()
    for _ in range(inner):
        dense.posterior(compiled, "f")
    row["dense_compiled_update_us"] = (time.perf_counter() - t0) / inner * 1e6
    diff = np.abs(gtsam_update().marginal(anchor) - dense_update().marginal(anchor)).max()
    row["max_abs_diff"] = float(diff)
    return row


def run(
    candidates: Sequence[int],
    symbols: Sequence[int],
    reps: int,
    seed: int = 2005,
    latent: Sequence[int] = (),
    progress: bool = False,
) -> list[dict[str, object]]:
    """Measure every (candidates, symbols) pair, then the latent-mark model; one row each.

    ``progress`` shows a tqdm bar (one step a row) on stderr.
    """
    from tqdm.auto import tqdm

    rng = np.random.default_rng(seed)
    rows: list[dict[str, object]] = []
    sizes = [(n, s) for s in symbols for n in candidates]
    with tqdm(total=len(sizes) + len(latent), unit="row", disable=not progress) as bar:
        for n, s in sizes:
            rows.append(_row(n, s, reps, rng))
            bar.update()
        for n in latent:
            rows.append(_latent_row(n, reps))
            bar.update()
    return rows


def _fmt(col: str, v: object) -> str:
    if isinstance(v, str):
        return v
    assert isinstance(v, int | float)
    if isinstance(v, float) and math.isnan(v):
        return "n/a"
    if col in ("candidates", "symbols"):
        return str(int(v))
    if col == "joint_size":
        return str(int(v)) if v < 1e7 else f"{float(v):.1e}"
    if col == "max_abs_diff":
        return f"{v:.1e}"
    if col.endswith("ratio"):
        return f"{v:.1f}x"
    return f"{v:.3g}"


def markdown(rows: Sequence[dict[str, object]]) -> str:
    """The table in markdown."""
    return markdown_table(COLUMNS, [[_fmt(c, r[c]) for c in COLUMNS] for r in rows])


PROG = "python -m experiments.bench_belief"
FILES = ("bench_belief.md", "bench_belief.csv")


def _parser() -> argparse.ArgumentParser:
    return cli.bench_parser(
        PROG,
        "Benchmark the gtsam belief record against its compiled dense numpy form: "
        "build, update and the planner's hypothetical update for 2 to 50 candidates and 1 to 3 "
        "symbols, and the paper's latent-mark model; prints the table and writes it to --out.",
        Path("results/bench_belief"),
        quick="tiny sizes, for the tests (default: the full sizes)",
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark, print the table, write it to ``--out``; return the exit code."""
    return cli.run_command(PROG, _parser(), argv, _main)


def _main(args: argparse.Namespace) -> int:
    out = cli.writable_dir(args.out)
    progress = not args.no_progress
    if args.quick:
        rows = run([2, 5], [1, 2], reps=2, latent=[2, 3], progress=progress)
    else:
        rows = run(
            [2, 5, 10, 20, 50], [1, 2, 3], reps=5, latent=[2, 5, 10, 20, 50], progress=progress
        )
    md = markdown(rows)
    title = "# Belief benchmark: gtsam record vs dense numpy (times: median)\n\n"
    print(md)
    return cli.write_results(
        out, {FILES[0]: title + md + "\n", FILES[1]: cli.table_csv(rows, COLUMNS)}
    )


if __name__ == "__main__":
    raise SystemExit(main())
