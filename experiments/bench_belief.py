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
* the largest difference between the two forms' posteriors (a check).

Usage::

    python -m experiments.bench_belief [--out DIR] [--quick]

The table is printed and written atomically to ``DIR/bench_belief.md`` and
``DIR/bench_belief.csv``.
"""

from __future__ import annotations

import argparse
import csv
import io
import os
import statistics
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from belief.dense import DenseBelief
from belief.discrete import AnchorBelief
from belief.sensor_models import ObservationModel

__all__ = ["main", "run"]

COLUMNS = [
    "candidates",
    "symbols",
    "worlds",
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


def _row(n: int, s: int, reps: int, rng: np.random.Generator) -> dict[str, float]:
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
        "candidates": n,
        "symbols": s,
        "worlds": (n + 1) ** s,
        "gtsam_build_ms": t_b_g,
        "dense_build_ms": t_b_d,
        "build_ratio": t_b_g / t_b_d,
        "gtsam_update_ms": t_u_g,
        "dense_update_ms": t_u_d,
        "update_ratio": t_u_g / t_u_d,
        "dense_compiled_update_us": t_c,
        "max_abs_diff": diff,
    }


def run(
    candidates: Sequence[int], symbols: Sequence[int], reps: int, seed: int = 2005
) -> list[dict[str, float]]:
    """Measure every (candidates, symbols) pair; one row each."""
    rng = np.random.default_rng(seed)
    return [_row(n, s, reps, rng) for s in symbols for n in candidates]


def _fmt(col: str, v: float) -> str:
    if col in ("candidates", "symbols", "worlds"):
        return str(int(v))
    if col == "max_abs_diff":
        return f"{v:.1e}"
    if col.endswith("ratio"):
        return f"{v:.1f}x"
    return f"{v:.3g}"


def markdown(rows: Sequence[dict[str, float]]) -> str:
    """The table in markdown."""
    head = "| " + " | ".join(COLUMNS) + " |"
    sep = "|" + "---|" * len(COLUMNS)
    body = ["| " + " | ".join(_fmt(c, r[c]) for c in COLUMNS) + " |" for r in rows]
    return "\n".join([head, sep, *body])


def _write_atomic(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark, print the table, write it to ``--out``; return 0."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("results/bench_belief"))
    ap.add_argument("--quick", action="store_true", help="tiny sizes (for the test suite)")
    args = ap.parse_args(argv)
    sizes = ([2, 5], [1, 2], 2) if args.quick else ([2, 5, 10, 20, 50], [1, 2, 3], 5)
    rows = run(sizes[0], sizes[1], reps=sizes[2])
    md = markdown(rows)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({c: r[c] for c in COLUMNS})
    title = "# Belief benchmark: gtsam record vs dense numpy (times: median)\n\n"
    _write_atomic(args.out / "bench_belief.md", title + md + "\n")
    _write_atomic(args.out / "bench_belief.csv", buf.getvalue())
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
