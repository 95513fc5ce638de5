"""Benchmark of the recovery planner: every planner on the same seeded instances.

Usage::

    python -m experiments.bench_planner [--quick] [--out DIR] [--seed S] [--no-pouct]
                                        [--no-progress]

In one process, single-threaded, it generates the instance families of
:mod:`experiments.bench.families` (F1 mark search, F2 relational ambiguity
with incautious and cautious hypotheses, F3 e-nose with odor confusion, F4
case 1, F5 camera-noise sweeps; unit, Euclidean and corridor layouts) and runs
on each: this library's planner (exact, and anytime with a time budget), the
reference exhaustive memoized expectimin (:mod:`planning.reference`, the
optimum where it finishes), the greedy probability-per-cost index
(:mod:`experiments.bench.greedy`), and on a representative subset pomdp_py
POUCT with three rollouts (:mod:`experiments.bench.pouct`), tuned in two
stages (every configuration on tuning episodes, the best few on the scored
ones), over common random-number episodes.

Offline plans are evaluated exactly by walking the plan tree
(:func:`planning.plan.evaluate`); online planners by Monte Carlo with a 95%
interval. Writes ``DIR/results.csv`` (one row per instance and planner),
``DIR/summary.md``, ``DIR/summary.json`` (with a ``headline`` object) and
two figures. Timings are wall clock, single thread, on the machine that runs
it; the ratios are measured side by side in the same run.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import statistics
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from anchoring._markdown import markdown_table
from experiments import cli
from experiments.bench import pouct
from experiments.bench.episodes import (
    WRONG_ANCHOR_PENALTY,
    mean_ci,
    penalized_cost,
    run_plan,
    sample_episodes,
)
from experiments.bench.families import NOISY_CONFIDENCE, Instance, instances
from experiments.bench.instances import anchoring_domain
from experiments.bench.runs import offline_rows
from experiments.runner import save_figure, write_csv
from planning.search import PlanResult, solve

__all__ = ["main"]

Row = dict[str, Any]

EXPLORATIONS = [1.0, 3.0, 10.0, 30.0, 100.0, 300.0]

FULL: dict[str, Any] = {
    "exact_cap": 10.0,
    "anytime_budget": 10.0,
    "ref_cap": 5.0,
    "ref_max_hyps": 13,
    # noisy instances (failure cost): the reference timed out at 5 s on all 30 with 7-11
    # hypotheses in the 2026-12-14 run (150 s of the 30 minutes)
    "ref_max_hyps_noisy": 6,
    # the fair baseline times out on most noise-free instances above 13 hypotheses (measured
    # 1.6-3.0 s at 13): every such run costs its cap, about 140 runs (docs/benchmark.md, Sizing)
    "fair_cap": 4.0,
    "fair_max_hyps": 21,
    "fair_max_hyps_noisy": 6,
    # POUCT, in two stages: every rollout x exploration constant on the slot's tuning episodes
    # (their own seed), then the `finalists` (the best tuned of each rollout) on the slot's
    # scored episodes, the ones our plan runs on (common random numbers); the finalist of lowest
    # scored mean is compared with ours. Slots: (slot, candidate instance names, budgets per
    # decision, tuning episodes, scored episodes, large). `large`: exact planning is out of
    # reach, our side is the anytime plan with POUCT's mean time per episode as its budget.
    # docs/benchmark.md, "Sizing", has the arithmetic and why two earlier slots went.
    "pouct": {
        "rollouts": ["random", "domain", "sense"],
        "explorations": EXPLORATIONS,
        "finalists": 3,
        "slots": [
            ("paper example", ["paper-example"], [0.1], 20, 50, False),
            ("F2 K=3", ["F2-mark-3x3-unit-s1"], [0.1], 16, 40, False),
            ("noisy F1", ["F5-mark-1x3-fn0.2-fp0", "F5-mark-1x3-fn0.1-fp0"], [0.1], 20, 40, False),
            ("F2 8x4 (33 hyp.)", ["F2-mark-8x4-unit-s1"], [0.1], 8, 20, True),
        ],
    },
}
QUICK: dict[str, Any] = {
    "exact_cap": 2.0,
    "anytime_budget": 2.0,
    "ref_cap": 2.0,
    "ref_max_hyps": 7,
    "ref_max_hyps_noisy": 6,
    "fair_cap": 2.0,
    "fair_max_hyps": 10,
    "fair_max_hyps_noisy": 4,
    "pouct": {
        "rollouts": ["random", "domain", "sense"],
        "explorations": [3.0],
        "finalists": 2,
        "slots": [("paper example", ["paper-example"], [0.05], 2, 4, False)],
    },
}


def _params(inst: Instance) -> Row:
    p = inst.params
    return {
        "instance": inst.name,
        "family": inst.family,
        "hypotheses": inst.n_hypotheses,
        "K": p.get("K", ""),
        "V": p.get("V", ""),
        "layout": p.get("layout", "unit"),
        "hypothesis_set": p.get("hyps", ""),
        "fn": p.get("fn", 0.0),
        "fp": p.get("fp", 0.0),
        "odor_accuracy": p.get("odor_accuracy", 1.0),
        "noisy": inst.noise is not None,
        "confidence": inst.confidence,
        "paper_scale": inst.paper_scale,
    }


def _fill_gaps(rows: list[Row]) -> None:
    """Optimum per instance (fair baseline, ours proved, reference), else the best lower bound."""
    by: dict[str, list[Row]] = {}
    for r in rows:
        by.setdefault(r["instance"], []).append(r)
    for group in by.values():
        opt = math.nan
        for planner in ("fair-exhaustive", "ours-exact", "reference"):
            for r in group:
                if r["planner"] == planner and r.get("status") == "optimal":
                    opt = float(r["objective"])
                    break
            if not math.isnan(opt):
                break
        lbs = [
            float(r["lower_bound"])
            for r in group
            if r["planner"].startswith("ours") and _num(r.get("lower_bound"))
        ]
        lb = max(lbs) if lbs else math.nan
        for r in group:
            r["optimum"] = opt
            r["best_lower_bound"] = lb if math.isnan(opt) else opt
            if not _num(r.get("objective")):
                continue
            cost = float(r["objective"])
            ref = opt if not math.isnan(opt) else lb
            r["gap_kind"] = "optimum" if not math.isnan(opt) else "lower-bound"
            if _num(ref) and ref > 0:
                r["gap"] = (cost - ref) / ref
            else:
                r["gap"] = 0.0 if cost == ref else math.nan


def _num(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _pouct_run(
    c: Any, eps: list[Any], budget: float, rollout: str, exploration: float, seed: int
) -> tuple[Row, list[Any]]:
    """One POUCT configuration on ``eps``: its row (without the instance) and its episodes."""
    t0 = time.perf_counter()
    run = pouct.run_pouct(
        c,
        eps,
        budget_s=budget,
        rollout=rollout,
        seed=seed,
        exploration=exploration,
        step_cap=2 * c.n_hypotheses + 5,
    )
    m, hw = mean_ci([r.cost for r in run.results])
    row: Row = {
        "planner": f"pouct-{rollout}",
        "exploration": exploration,
        "status": "online",
        "budget_s": budget,
        "episodes": len(eps),
        "mc_cost": m,
        "mc_cost_ci95": hw,
        "penalized_cost": m,
        "success_probability": float(np.mean([r.success for r in run.results])),
        "decision_time_mean_s": float(np.mean(run.decision_times)),
        "decision_time_p95_s": float(np.percentile(run.decision_times, 95)),
        "episode_time_mean_s": float(np.mean(run.episode_times)),
        "time_s": float(np.mean(run.episode_times)),
        "decisions_mean": float(np.mean([r.steps for r in run.results])),
        "sims_per_decision": run.sims_per_decision,
        "wall_s": time.perf_counter() - t0,
    }
    return row, run.results


def _pouct_rows(
    cfg: dict[str, Any],
    plans: dict[str, tuple[Instance, PlanResult | None]],
    seed: int,
    progress: bool = False,
) -> tuple[list[Row], list[str]]:
    """POUCT tuned per budget (rollouts x exploration constants), the best against ours.

    Two stages, the second one on the scored episodes. Rows of phase ``tune``: every
    configuration on the slot's tuning episodes (their own episode and POUCT seeds). The
    ``finalists`` (:func:`experiments.bench.pouct.finalists`: the best tuned of each rollout)
    then run on the scored episodes (the ones our plan runs on, common random numbers), each
    paired with our plan: the one of lowest scored mean is phase ``best``, the others phase
    ``final``. Choosing among the finalists on the scored episodes biases the best one's mean
    down, towards POUCT: the conservative side for a claim that our plan is cheaper.
    """
    from tqdm.auto import tqdm

    notes: list[str] = []
    rows: list[Row] = []
    if not pouct.available():
        notes.append("pomdp_py is not installed: POUCT was not run (pip install pomdp-py==1.3.5.1)")
        return rows, notes
    pc = cfg["pouct"]
    grid = [(ro, ex) for ro in pc["rollouts"] for ex in pc["explorations"]]
    n_final = min(int(pc["finalists"]), len(grid))
    domain = anchoring_domain()
    per_budget = len(grid) + n_final
    bar = tqdm(
        total=sum(len(s[2]) * per_budget for s in pc["slots"]),
        unit="POUCT run",
        disable=not progress,
    )
    for slot, names, budgets, n_tune, n_eps, large in pc["slots"]:
        chosen = next((n for n in names if n in plans and plans[n][1] is not None), None)
        if chosen is None:
            chosen = next((n for n in names if n in plans), None)
        if chosen is None:
            bar.update(len(budgets) * per_budget)
            continue
        if chosen != names[0]:
            notes.append(f"POUCT slot '{slot}': {names[0]} has no plan of ours, used {chosen}")
        inst, ours = plans[chosen]
        c = inst.compile(domain)
        tune_eps = sample_episodes(c, n_tune, seed + 1)  # not the scored ones
        eps = sample_episodes(c, n_eps, seed)
        base = {**_params(inst), "slot": slot}
        for budget in budgets:
            tuned: list[tuple[float, str, float]] = []
            for ro, ex in grid:
                row, _ = _pouct_run(c, tune_eps, budget, ro, ex, seed + 1)
                rows.append({**base, **row, "phase": "tune"})
                tuned.append((row["mc_cost"], ro, ex))
                bar.update()
            ranked = pouct.finalists([(m, ro) for m, ro, _ in tuned], n_final)
            finals: list[tuple[Row, list[Any]]] = []
            for rank, i in enumerate(ranked, 1):
                row, results = _pouct_run(c, eps, budget, tuned[i][1], tuned[i][2], seed)
                row.update(tune_rank=rank, tune_mc_cost=tuned[i][0])
                finals.append((row, results))
                bar.update()
            best = min(range(len(finals)), key=lambda j: finals[j][0]["mc_cost"])
            ours_plan = ours
            extra: Row = {}
            if large:  # our anytime plan, with the best POUCT's time per episode as its budget
                fc = WRONG_ANCHOR_PENALTY if inst.noise is not None else None
                spent = finals[best][0]["episode_time_mean_s"]
                ours_plan = solve(inst.compile(domain), time_budget=spent, failure_cost=fc)
                extra["ours_budget_s"] = spent
            ours_runs = (
                [run_plan(c, ours_plan.plan, e) for e in eps] if ours_plan is not None else None
            )
            for j, (row, results) in enumerate(finals):
                row = {**base, **row, **extra, "phase": "best" if j == best else "final"}
                if ours_plan is not None and ours_runs is not None:
                    row.update(
                        _paired(row["mc_cost"], results, penalized_cost(ours_plan), ours_runs)
                    )
                rows.append(row)
    bar.close()
    return rows, notes


def _paired(pouct_mean: float, results: list[Any], ours_pen: float, ours_runs: list[Any]) -> Row:
    """POUCT against our plan on the same episodes: the paired difference POUCT - ours."""
    om, ohw = mean_ci([r.cost for r in ours_runs])
    dm, dhw = mean_ci([a.cost - b.cost for a, b in zip(results, ours_runs, strict=True)])
    return {
        "ours_penalized_cost": ours_pen,
        "ours_mc_cost": om,
        "ours_mc_cost_ci95": ohw,
        "paired_diff": dm,
        "paired_diff_ci95": dhw,
        "pouct_worse_outside_ci": bool(dm - dhw > 0),
        "cost_ratio": pouct_mean / ours_pen if ours_pen > 0 else math.nan,
    }


def _censored_ratios(
    rows: list[Row], base: str, keep: Callable[[Row], bool]
) -> tuple[list[float], int]:
    """``base`` time / ours-exact time over every kept instance that ``base`` ran on.

    A ``base`` that timed out counts at its limit (``censored``: the ratio is a lower
    bound); returns the ratios and how many are censored.
    """
    by = {(r["instance"], r["planner"]): r for r in rows}
    out: list[float] = []
    censored = 0
    for r in rows:
        if r["planner"] != "ours-exact" or not keep(r) or not _num(r.get("time_s")):
            continue
        q = by.get((r["instance"], base))
        if q is None or q.get("status") == "not-run" or not _num(q.get("time_s")):
            continue
        out.append(float(q["time_s"]) / max(float(r["time_s"]), 1e-9))
        censored += bool(q.get("censored"))
    return out, censored


def _same_optimum(rows: list[Row], base: str) -> tuple[bool, int]:
    """Whether ours-exact and ``base`` agree (1e-6 relative) wherever both are optimal."""
    by = {(r["instance"], r["planner"]): r for r in rows}
    same, n = True, 0
    for r in rows:
        q = by.get((r["instance"], base))
        if r["planner"] != "ours-exact" or r["status"] != "optimal" or q is None:
            continue
        if q.get("status") != "optimal":
            continue
        a, b = float(q["objective"]), float(r["objective"])
        same &= abs(a - b) <= 1e-6 * max(1.0, abs(a))
        n += 1
    return same, n


def _p95(xs: Sequence[float]) -> float:
    return float(np.percentile(xs, 95)) if xs else math.nan


def _headline(
    rows: list[Row], prows: list[Row], paper_time: float, paper_cost: float, cli_wall: float
) -> tuple[Row, Row]:
    """The issue's twelve headline numbers, and the other numbers (``details``)."""
    ours = [r for r in rows if r["planner"] == "ours-exact"]
    paper = [r for r in ours if r["paper_scale"]]
    nf = [float(r["time_s"]) for r in paper if not r["noisy"]]
    noisy = [r for r in paper if r["noisy"]]
    within = [
        int(r["hypotheses"]) for r in ours if r["status"] == "optimal" and float(r["time_s"]) <= 1.0
    ]

    def mid(r: Row) -> bool:
        return not r["noisy"] and 13 <= int(r["hypotheses"]) <= 21

    fair, fair_cens = _censored_ratios(rows, "fair-exhaustive", mid)
    fair_all, fair_all_cens = _censored_ratios(rows, "fair-exhaustive", lambda r: True)
    ref, ref_cens = _censored_ratios(rows, "reference", lambda r: True)
    ref_nf, _ = _censored_ratios(rows, "reference", lambda r: not r["noisy"])
    same_fair, n_fair = _same_optimum(rows, "fair-exhaustive")
    same_ref, n_ref = _same_optimum(rows, "reference")
    anyt = [r for r in rows if r["planner"] == "ours-anytime" and 17 <= int(r["hypotheses"]) <= 65]
    ok2 = [r for r in anyt if _num(r.get("gap_own_lb")) and float(r["gap_own_lb"]) <= 0.02]
    best = [r for r in prows if r.get("phase") == "best" and "paired_diff" in r]
    t1 = [float(r["time_s"]) for r in ours if r["family"] == "T1"]
    head = {
        "paper_example_time_s": paper_time,
        "paper_example_expected_cost": paper_cost,
        "paper_scale_noise_free_p95_s": _p95(nf),
        "paper_scale_noisy_p95_s": _p95([float(r["time_s"]) for r in noisy]),
        "paper_scale_noisy_unbounded_optimal_share": (
            sum(r.get("unbounded_optimal") is True for r in noisy) / len(noisy)
            if noisy
            else math.nan
        ),
        "speedup_vs_fair_exhaustive_median": float(np.median(fair)) if fair else math.nan,
        "same_optimum_as_fair_exhaustive": bool(same_fair),
        "largest_exact_hypotheses_within_1s": max(within) if within else 0,
        "anytime_within_2pct_share": len(ok2) / len(anyt) if anyt else math.nan,
        "pouct_tuned_worse_outside_ci_share": (
            sum(bool(r["pouct_worse_outside_ci"]) for r in best) / len(best) if best else math.nan
        ),
        "table1_max_planning_s": max(t1) if t1 else math.nan,
        "cli_paper_example_wall_s": cli_wall,
    }
    details = {
        "speedup_vs_fair_exhaustive_instances": len(fair),
        "speedup_vs_fair_exhaustive_censored": fair_cens,
        "speedup_vs_fair_exhaustive_median_all": float(np.median(fair_all))
        if fair_all
        else math.nan,
        "speedup_vs_fair_exhaustive_all_instances": len(fair_all),
        "speedup_vs_fair_exhaustive_all_censored": fair_all_cens,
        "same_optimum_as_fair_exhaustive_instances": n_fair,
        "speedup_vs_reference_median": float(np.median(ref)) if ref else math.nan,
        "speedup_vs_reference_noise_free_median": float(np.median(ref_nf)) if ref_nf else math.nan,
        "speedup_vs_reference_instances": len(ref),
        "speedup_vs_reference_censored": ref_cens,
        "same_optimum_as_reference": bool(same_ref),
        "same_optimum_as_reference_instances": n_ref,
        "paper_scale_instances": len(paper),
        "paper_scale_noisy_instances": len(noisy),
        "paper_scale_solved_optimally": sum(r["status"] == "optimal" for r in paper),
        "paper_scale_noise_free_max_s": max(nf) if nf else math.nan,
        "anytime_instances_17_65": len(anyt),
        "anytime_max_gap_own_lb": max(
            (float(r["gap_own_lb"]) for r in anyt if _num(r.get("gap_own_lb"))),
            default=math.nan,
        ),
        "table1_instances": len(t1),
        "table1_median_planning_s": float(np.median(t1)) if t1 else math.nan,
        "pouct_budgets_compared": len(best),
        "pouct_cost_ratio_median": float(
            np.median([r["cost_ratio"] for r in best if _num(r.get("cost_ratio"))])
        )
        if best
        else math.nan,
        "wrong_anchor_penalty": WRONG_ANCHOR_PENALTY,
    }
    return head, details


def _targets(h: Row) -> list[tuple[str, str, bool]]:
    """The issue's targets (the full run, single-threaded, 2 cores), each met or not."""

    def ok(key: str, test: Callable[[float], bool]) -> bool:
        return _num(h[key]) and bool(test(float(h[key])))

    return [
        (
            "paper example <= 20 ms with the paper's plan (expected cost 4.5)",
            f"{h['paper_example_time_s']:.4f} s, expected cost {h['paper_example_expected_cost']}",
            ok("paper_example_time_s", lambda x: x <= 0.020)
            and ok("paper_example_expected_cost", lambda x: abs(x - 4.5) <= 1e-9),
        ),
        (
            "paper-scale noise-free p95 <= 0.05 s",
            f"{h['paper_scale_noise_free_p95_s']:.3f} s",
            ok("paper_scale_noise_free_p95_s", lambda x: x <= 0.05),
        ),
        (
            "paper-scale noisy p95 <= 0.5 s, every plan proved optimal for unbounded depth",
            f"{h['paper_scale_noisy_p95_s']:.3f} s, "
            f"{_fmt(h['paper_scale_noisy_unbounded_optimal_share'])} proved",
            ok("paper_scale_noisy_p95_s", lambda x: x <= 0.5)
            and ok("paper_scale_noisy_unbounded_optimal_share", lambda x: x == 1.0),
        ),
        (
            ">= 10x faster than the fair exhaustive baseline at 13-21 hypotheses (median)",
            f"{h['speedup_vs_fair_exhaustive_median']:.1f}x, same optimum: "
            f"{_fmt(h['same_optimum_as_fair_exhaustive'])}",
            ok("speedup_vs_fair_exhaustive_median", lambda x: x >= 10)
            and h["same_optimum_as_fair_exhaustive"],
        ),
        (
            "exact plans for 50+ hypotheses within 1 s",
            f"largest: {h['largest_exact_hypotheses_within_1s']} hypotheses",
            h["largest_exact_hypotheses_within_1s"] >= 50,
        ),
        (
            "anytime within 2% of its own bound on every 17-65-hypothesis instance in 10 s",
            f"share {_fmt(h['anytime_within_2pct_share'])}",
            ok("anytime_within_2pct_share", lambda x: x == 1.0),
        ),
        (
            "tuned POUCT worse outside the 95% interval at every budget",
            f"share {_fmt(h['pouct_tuned_worse_outside_ci_share'])}",
            ok("pouct_tuned_worse_outside_ci_share", lambda x: x == 1.0),
        ),
        (
            "Table 1's worst planning time <= 0.2 s",
            f"{h['table1_max_planning_s']:.3f} s",
            ok("table1_max_planning_s", lambda x: x <= 0.2),
        ),
        (
            "the CLI on the paper's example <= 0.5 s as a whole process",
            f"{h['cli_paper_example_wall_s']:.3f} s",
            ok("cli_paper_example_wall_s", lambda x: x <= 0.5),
        ),
    ]


def cli_wall_time(repeats: int = 5) -> float:
    """Median wall time of ``python -m planning plan`` on the paper's example, start-up included."""
    import subprocess
    import sys
    from importlib import resources

    root = resources.files("planning")
    cmd = [
        sys.executable,
        "-m",
        "planning",
        "plan",
        str(root / "domains" / "anchoring.ptl"),
        str(root / "problems" / "mark_example.ptl"),
    ]
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def _fmt(x: Any, nd: int = 3) -> str:
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, float):
        if math.isnan(x):
            return "-"
        return f"{x:.{nd}g}" if abs(x) < 1e-3 and x != 0 else f"{x:.{nd}f}"
    return str(x)


def _table(header: Sequence[str], body: Sequence[Sequence[Any]]) -> list[str]:
    return markdown_table(header, [[_fmt(x) for x in row] for row in body]).split("\n")


def _family_table(rows: list[Row]) -> list[str]:
    body = []
    fams = sorted({r["family"] for r in rows})
    for fam in fams:
        for planner in (
            "ours-exact",
            "ours-anytime",
            "fair-exhaustive",
            "reference",
            "greedy-index",
        ):
            g = [r for r in rows if r["family"] == fam and r["planner"] == planner]
            run = [r for r in g if r.get("status") != "not-run"]
            if not run:
                continue
            ok = [r for r in run if _num(r.get("objective"))]
            t = [float(r["time_s"]) for r in ok]
            gaps = [float(r["gap"]) for r in ok if _num(r.get("gap"))]
            body.append(
                [
                    fam,
                    planner,
                    len(run),
                    sum(r["status"] == "optimal" for r in run),
                    len(ok),
                    max(int(r["hypotheses"]) for r in run),
                    float(np.median(t)) if t else math.nan,
                    float(np.percentile(t, 95)) if t else math.nan,
                    float(np.median(gaps)) if gaps else math.nan,
                    max(gaps) if gaps else math.nan,
                ]
            )
    return _table(
        [
            "family",
            "planner",
            "run",
            "optimal",
            "with plan",
            "max H",
            "median s",
            "p95 s",
            "median gap",
            "max gap",
        ],
        body,
    )


def cost_gap_figure(rows: list[Row], path: Path) -> None:
    """Save the objective gap of the greedy index and the anytime plan, in two panels.

    Left, the instances with a known optimum (the reference's, or ours proved):
    how far above it each plan is. Right, the others (noisy instances the
    reference did not finish, large ones): how far above our best lower bound,
    which is at most the gap to the optimum and can be far more (on noisy
    instances the bound is little more than one look). The objective is the
    expected cost, plus the failure cost times the chance of being wrong on
    noisy instances; ``docs/benchmark.md`` discusses the points.
    """
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.4), layout="constrained")
    panels = (
        ("optimum", "instances with a known optimum", "above the optimum (%)"),
        ("lower-bound", "no optimum known: against the best lower bound",
         "above the best lower bound (%, log scale)"),
    )  # fmt: skip
    for ax, (kind, title, ylabel) in zip(axes, panels, strict=True):
        for planner, mk, label in (
            ("greedy-index", "^", "greedy index (Blackwell)"),
            ("ours-anytime", "o", "ours, anytime (10 s)"),
        ):
            g = [
                r
                for r in rows
                if r["planner"] == planner and r.get("gap_kind") == kind and _num(r.get("gap"))
            ]
            ax.scatter([r["hypotheses"] for r in g], [100 * r["gap"] for r in g], marker=mk,
                       label=f"{label}: {len(g)} instances", alpha=0.6, s=18)  # fmt: skip
        if kind == "lower-bound":
            ax.set_yscale("symlog", linthresh=1.0)
        ax.axhline(0.0, color="0.4", lw=0.8)
        ax.set_xlabel("hypotheses of the instance")
        ax.set_ylabel(ylabel)
        ax.set_title(title, fontsize=10)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig.suptitle(
        "Objective of the plan against the optimum (left) or a lower bound (right); below 0: "
        "cheaper than the optimum within the depth bound",
        fontsize=10,
    )
    save_figure(fig, path, dpi=110)
    plt.close(fig)


def _figures(rows: list[Row], out: Path) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = []
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for planner, mk in (
        ("ours-exact", "o"),
        ("fair-exhaustive", "D"),
        ("reference", "s"),
        ("greedy-index", "^"),
    ):
        g = [r for r in rows if r["planner"] == planner and _num(r.get("expected_cost"))]
        if planner == "ours-exact":
            g = [r for r in g if r["status"] == "optimal"]
        ax.scatter(
            [r["hypotheses"] for r in g],
            [max(r["time_s"], 1e-4) for r in g],
            marker=mk,
            label=planner,
            alpha=0.6,
            s=18,
        )
    for planner in ("pouct-random", "pouct-domain", "pouct-sense"):
        g = [r for r in rows if r["planner"] == planner and r.get("phase") == "best"]
        ax.scatter(
            [r["hypotheses"] for r in g],
            [r["episode_time_mean_s"] for r in g],
            marker="x",
            label=f"{planner} (per episode)",
            s=28,
        )
    ax.set_yscale("log")
    ax.set_xlabel("hypotheses")
    ax.set_ylabel("planning time (s)")
    ax.legend(fontsize=7)
    ax.set_title("planning time vs hypotheses")
    fig.tight_layout()
    save_figure(fig, out / "time_vs_hypotheses.png", dpi=110)
    plt.close(fig)
    names.append("time_vs_hypotheses.png")
    cost_gap_figure(rows, out / "cost_gap.png")
    names.append("cost_gap.png")
    return names


PROG = "python -m experiments.bench_planner"


def _parser() -> argparse.ArgumentParser:
    def options(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "--seed",
            type=cli.seed,
            default=0,
            help="seed of the instances and episodes, a non-negative integer (default 0)",
        )
        p.add_argument(
            "--no-pouct", action="store_true", help="skip the POUCT part (default: run it)"
        )

    return cli.bench_parser(
        PROG,
        "Benchmark the recovery planner: every planner on the same seeded "
        "instances (mark search, relational ambiguity, e-nose with odour confusion, case 1, "
        "camera-noise sweeps; unit, Euclidean and corridor layouts; Table 1's b4 problems), "
        "single-threaded: this library's planner (exact and anytime), the exhaustive reference, "
        "a fair exhaustive baseline, a greedy index, and pomdp_py's POUCT on a subset. The full "
        "run takes about 48 minutes; it writes results.csv, summary.md, summary.json and two "
        "figures to --out.",
        Path("results/bench_planner"),
        quick="a few small instances, under a minute (default: all 315)",
        options=options,
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark (see the module docstring); return the exit code."""
    return cli.run_command(PROG, _parser(), argv, _main)


def _main(args: argparse.Namespace) -> int:
    from tqdm.auto import tqdm

    cfg = QUICK if args.quick else FULL
    out: Path = cli.writable_dir(args.out)
    progress = not args.no_progress
    t_start = time.perf_counter()
    domain = anchoring_domain()
    insts = list(instances(args.quick, args.seed, domain))
    rows: list[Row] = []
    plans: dict[str, tuple[Instance, PlanResult | None]] = {}
    paper_time = paper_cost = math.nan
    bar = tqdm(insts, unit="instance", disable=not progress, smoothing=0.05)
    for inst in bar:
        bar.set_postfix_str(f"{inst.name} H={inst.n_hypotheses}", refresh=False)
        rs, res = offline_rows(
            inst,
            domain,
            exact_cap=cfg["exact_cap"],
            anytime_budget=cfg["anytime_budget"],
            ref_cap=cfg["ref_cap"],
            ref_max_hyps=cfg["ref_max_hyps"] if inst.noise is None else cfg["ref_max_hyps_noisy"],
            fair_cap=cfg["fair_cap"],
            fair_max_hyps=cfg["fair_max_hyps"]
            if inst.noise is None
            else cfg["fair_max_hyps_noisy"],
            repeats=5 if inst.family == "paper" else 1,
        )
        plans[inst.name] = (inst, res)
        for r in rs:
            rows.append({**_params(inst), **r})
        if inst.family == "paper":
            paper_time = float(rs[0]["time_s"])
            paper_cost = float(rs[0].get("expected_cost", math.nan))
    bar.close()
    _fill_gaps(rows)
    t_offline = time.perf_counter() - t_start
    prows, notes = (
        ([], ["POUCT skipped (--no-pouct)"])
        if args.no_pouct
        else _pouct_rows(cfg, plans, args.seed, progress)
    )
    all_rows = rows + prows
    write_csv(out / "results.csv", all_rows)
    cli_wall = cli_wall_time(1 if args.quick else 5)
    head, details = _headline(rows, prows, paper_time, paper_cost, cli_wall)
    targets = _targets(head)
    figs = _figures(all_rows, out)
    elapsed = time.perf_counter() - t_start
    config = {k: v for k, v in cfg.items() if k != "pouct"}
    config["pouct"] = {
        **{k: v for k, v in cfg["pouct"].items() if k != "slots"},
        "slots": [
            {
                "slot": s,
                "instances": n,
                "budgets_s": b,
                "tuning_episodes": t,
                "episodes": e,
                "large": lg,
            }
            for s, n, b, t, e, lg in cfg["pouct"]["slots"]
        ],
    }
    summary = {
        "headline": head,
        "details": details,
        "targets": [{"target": t, "measured": m, "met": bool(ok)} for t, m, ok in targets],
        "config": {
            **config,
            "quick": args.quick,
            "seed": args.seed,
            "noisy_confidence": NOISY_CONFIDENCE,
            "wrong_anchor_penalty": WRONG_ANCHOR_PENALTY,
        },
        "instances": len(insts),
        "rows": len(all_rows),
        "offline_seconds": t_offline,
        "total_seconds": elapsed,
        "machine": {"python": platform.python_version(), "platform": platform.platform()},
        "figures": figs,
        "notes": notes,
    }
    print(json.dumps(_clean(head), indent=2, default=str))
    files = {
        "summary.md": _summary_md(summary, rows, prows, args),
        "summary.json": json.dumps(_clean(summary), indent=2, default=str) + "\n",
    }
    return cli.write_results(out, files, written=["results.csv", *figs])


def _clean(x: Any) -> Any:
    """JSON has no NaN or infinity: write them as null."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    return x


def _summary_md(s: Row, rows: list[Row], prows: list[Row], args: argparse.Namespace) -> str:
    h = s["headline"]
    cfg = s["config"]
    cmd = "python -m experiments.bench_planner" + (" --quick" if args.quick else "")
    cmd += f" --seed {args.seed} --out {args.out}"
    lines = [
        "# Planner benchmark (issue 13)",
        "",
        f"Command: `{cmd}`. {s['instances']} instances, {s['rows']} rows, "
        f"{s['total_seconds']:.0f} s in total ({s['offline_seconds']:.0f} s offline planners), "
        "single thread, wall clock.",
        "",
        f"Caps: ours exact {cfg['exact_cap']} s (status `timeout` beyond), anytime budget "
        f"{cfg['anytime_budget']} s, fair exhaustive baseline {cfg['fair_cap']} s up to "
        f"{cfg['fair_max_hyps']} hypotheses ({cfg['fair_max_hyps_noisy']} noisy), reference "
        f"{cfg['ref_cap']} s up to {cfg['ref_max_hyps']} hypotheses "
        f"({cfg['ref_max_hyps_noisy']} noisy), greedy index 30 s. A baseline that reaches "
        "its cap counts at its cap in every ratio (`censored`: the ratio is a lower bound). "
        f"Noisy instances use `nec` with confidence {cfg['noisy_confidence']} and the failure "
        f"cost {cfg['wrong_anchor_penalty']:g} (objective E[cost] + penalty * (1 - P(success)), "
        "the one POUCT is scored on); noise-free ones the expected cost of a plan that always "
        "decides.",
        "",
        "## Headline",
        "",
        *_table(["metric", "value"], [[k, v] for k, v in h.items()]),
        "",
        "## Other numbers",
        "",
        *_table(["metric", "value"], [[k, v] for k, v in s["details"].items()]),
        "",
        "## Targets",
        "",
        *_table(
            ["target", "measured", "met"],
            [[t["target"], t["measured"], t["met"]] for t in s["targets"]],
        ),
        "",
        "## Offline planners per family",
        "",
        "Gap: objective (expected cost; penalized cost on noisy instances) relative to the "
        "optimum (reference, fair baseline, else ours when proved), "
        "else to the best lower bound. `optimal` counts proved optima.",
        "",
        *_family_table(rows),
        "",
        "## POUCT (pomdp_py), tuned, against our plan, same episodes (common random numbers)",
        "",
        f"Per budget, {cfg['pouct']['finalists']} finalists (the configuration, rollout and "
        "exploration constant, of lowest mean cost on the tuning episodes of each rollout: "
        "`tune rank`), run on the scored "
        "episodes; `best` is the one of lowest mean cost there (choosing on the scored "
        "episodes favours POUCT), the others are `final`. The headline counts the `best` rows:",
        "",
    ]
    best = [r for r in prows if r.get("phase") in ("best", "final")]
    body = [
        [
            r["slot"],
            r["instance"],
            r["phase"],
            r["planner"],
            r["exploration"],
            r["tune_rank"],
            f"{r['tune_mc_cost']:.2f}",
            r["budget_s"],
            r["episodes"],
            f"{r['mc_cost']:.2f} ± {r['mc_cost_ci95']:.2f}",
            r["success_probability"],
            r.get("ours_penalized_cost", math.nan),
            f"{r.get('paired_diff', math.nan):.2f} ± {r.get('paired_diff_ci95', math.nan):.2f}",
            r.get("pouct_worse_outside_ci", "-"),
            r["episode_time_mean_s"],
            r["sims_per_decision"],
        ]
        for r in best
    ]
    lines += _table(
        [
            "slot",
            "instance",
            "phase",
            "rollout",
            "exploration",
            "tune rank",
            "tuning cost",
            "budget s",
            "episodes",
            "cost (95%)",
            "success",
            "ours (exact)",
            "POUCT - ours (95%)",
            "worse outside CI",
            "s/episode",
            "sims",
        ],
        body,
    )
    lines += ["", "Tuning (every configuration, tuning episodes):", ""]
    lines += _table(
        ["slot", "budget s", "rollout", "exploration", "episodes", "cost (95%)", "success", "sims"],
        [
            [
                r["slot"],
                r["budget_s"],
                r["planner"],
                r["exploration"],
                r["episodes"],
                f"{r['mc_cost']:.2f} ± {r['mc_cost_ci95']:.2f}",
                r["success_probability"],
                r["sims_per_decision"],
            ]
            for r in prows
            if r.get("phase") == "tune"
        ],
    )
    lines += ["", "POUCT configuration: " + json.dumps(cfg["pouct"]), ""]
    for n in s["notes"]:
        lines.append(f"- {n}")
    lines += ["", "Figures: " + ", ".join(f"`{f}`" for f in s["figures"]), ""]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    raise SystemExit(main())
