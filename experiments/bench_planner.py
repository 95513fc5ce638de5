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
POUCT with its default random rollout and a domain-aware rollout
(:mod:`experiments.bench.pouct`), over common random-number episodes.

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
import time
from collections.abc import Sequence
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
from experiments.runner import atomic_write_text, save_figure, write_csv
from planning.cli import ExitCode, exit_codes_help
from planning.search import PlanResult

__all__ = ["main"]

Row = dict[str, Any]

FULL: dict[str, Any] = {
    "exact_cap": 10.0,
    "anytime_budget": 10.0,
    "ref_cap": 5.0,
    "ref_max_hyps": 13,
    # noisy instances (failure cost): the reference timed out at 5 s on all 30 with 7-11
    # hypotheses in the 2026-12-14 run (150 s of the 30 minutes)
    "ref_max_hyps_noisy": 6,
    # (slot, candidate instance names, budgets, rollouts, episodes). At 0.1 s the domain
    # rollout comes within a few units of our cost and 50 episodes leave the paired
    # difference inside its 95% interval (measured: 3.3 +- 4.3 and 2.3 +- 4.4), so those
    # slots run 200 episodes (the interval halves); 0.5 s episodes cost 3-4 s each.
    "pouct": [
        ("paper example", ["paper-example"], [0.1], ["random", "domain"], 200),
        ("paper example, 0.5 s", ["paper-example"], [0.5], ["random", "domain"], 50),
        ("paper example, 3 s", ["paper-example"], [3.0], ["domain"], 5),
        ("F2 K=3", ["F2-mark-3x3-unit-s1"], [0.1], ["random", "domain"], 200),
        (
            "F3 K=4",
            ["F3-odor-4-acc0.95-unit", "F3-odor-4-acc1-unit"],
            [0.1],
            ["random", "domain"],
            50,
        ),
        (
            "noisy F1",
            ["F5-mark-1x3-fn0.2-fp0", "F5-mark-1x3-fn0.1-fp0"],
            [0.1],
            ["random", "domain"],
            50,
        ),
    ],
}
QUICK: dict[str, Any] = {
    "exact_cap": 2.0,
    "anytime_budget": 2.0,
    "ref_cap": 2.0,
    "ref_max_hyps": 7,
    "ref_max_hyps_noisy": 6,
    "pouct": [("paper example", ["paper-example"], [0.05], ["random", "domain"], 4)],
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
    """Optimum per instance (reference, else ours proved), else the best lower bound; gaps."""
    by: dict[str, list[Row]] = {}
    for r in rows:
        by.setdefault(r["instance"], []).append(r)
    for group in by.values():
        opt = math.nan
        for planner in ("reference", "ours-exact"):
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


def _pouct_rows(
    cfg: dict[str, Any],
    plans: dict[str, tuple[Instance, PlanResult | None]],
    seed: int,
    progress: bool = False,
) -> tuple[list[Row], list[str]]:
    from tqdm.auto import tqdm

    notes: list[str] = []
    rows: list[Row] = []
    if not pouct.available():
        notes.append("pomdp_py is not installed: POUCT was not run (pip install pomdp-py==1.3.5.1)")
        return rows, notes
    domain = anchoring_domain()
    runs = sum(len(budgets) * len(rollouts) for _, _, budgets, rollouts, _ in cfg["pouct"])
    bar = tqdm(total=runs, unit="POUCT run", disable=not progress)
    for slot, names, budgets, rollouts, n_eps in cfg["pouct"]:
        chosen = next((n for n in names if n in plans and plans[n][1] is not None), None)
        if chosen is None:
            chosen = next((n for n in names if n in plans), None)
        if chosen is None:
            bar.update(len(budgets) * len(rollouts))
            continue
        if chosen != names[0]:
            notes.append(f"POUCT slot '{slot}': {names[0]} has no plan of ours, used {chosen}")
        inst, ours = plans[chosen]
        c = inst.compile(domain)
        eps = sample_episodes(c, n_eps, seed)
        ours_runs = [run_plan(c, ours.plan, e) for e in eps] if ours is not None else []
        ours_pen = penalized_cost(ours) if ours is not None else math.nan
        for budget in budgets:
            for ro in rollouts:
                t0 = time.perf_counter()
                run = pouct.run_pouct(
                    c, eps, budget_s=budget, rollout=ro, seed=seed, step_cap=2 * c.n_hypotheses + 5
                )
                costs = [r.cost for r in run.results]
                m, hw = mean_ci(costs)
                row: Row = {
                    **_params(inst),
                    "planner": f"pouct-{ro}",
                    "slot": slot,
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
                    "ours_penalized_cost": ours_pen,
                }
                if ours_runs:
                    om, ohw = mean_ci([r.cost for r in ours_runs])
                    d = [a.cost - b.cost for a, b in zip(run.results, ours_runs, strict=True)]
                    dm, dhw = mean_ci(d)
                    row.update(
                        ours_mc_cost=om,
                        ours_mc_cost_ci95=ohw,
                        paired_diff=dm,
                        paired_diff_ci95=dhw,
                        pouct_worse_outside_ci=bool(dm - dhw > 0),
                        cost_ratio=m / ours_pen if ours_pen > 0 else math.nan,
                    )
                rows.append(row)
                bar.update()
    bar.close()
    return rows, notes


def _headline(rows: list[Row], prows: list[Row], paper_time: float, paper_cost: float) -> Row:
    ours = [r for r in rows if r["planner"] == "ours-exact"]
    paper = [r for r in ours if r["paper_scale"]]
    ptimes = [float(r["time_s"]) for r in paper]
    # gaps over the paper-scale instances that have a plan (a timeout counts as infinite);
    # "no-plan" (none exists within the depth bound, proved by the search) is counted apart
    pgaps = [
        float(r.get("gap", math.inf)) if r["status"] == "optimal" else math.inf
        for r in paper
        if r["status"] not in ("no-plan",)
    ]
    within = [
        int(r["hypotheses"]) for r in ours if r["status"] == "optimal" and float(r["time_s"]) <= 1.0
    ]
    ref = {r["instance"]: r for r in rows if r["planner"] == "reference"}
    speed = []
    same_opt = True
    for r in ours:
        q = ref.get(r["instance"])
        if q is None or q.get("status") != "optimal" or r["status"] != "optimal":
            continue
        speed.append(float(q["time_s"]) / float(r["time_s"]))
        a, b = float(q["objective"]), float(r["objective"])
        same_opt &= abs(a - b) <= 1e-6 * max(1.0, abs(a))
    anyt = [
        r
        for r in rows
        if r["planner"] == "ours-anytime" and r["hypotheses"] > 16 and _num(r.get("gap_own_lb"))
    ]
    big = [r for r in rows if r["planner"] == "ours-anytime" and r["hypotheses"] > 16]
    ratios = [float(r["cost_ratio"]) for r in prows if _num(r.get("cost_ratio"))]
    return {
        "paper_example_time_s": paper_time,
        "paper_example_expected_cost": paper_cost,
        "paper_scale_instances": len(paper),
        "paper_scale_solved_optimally": sum(r["status"] == "optimal" for r in paper),
        "paper_scale_no_plan_within_depth": sum(r["status"] == "no-plan" for r in paper),
        "paper_scale_p95_time_s": float(np.percentile(ptimes, 95)) if ptimes else math.nan,
        "paper_scale_max_time_s": max(ptimes) if ptimes else math.nan,
        "paper_scale_max_gap": max(pgaps) if pgaps else math.nan,
        "largest_exact_hypotheses_within_1s": max(within) if within else 0,
        "speedup_vs_reference": float(np.median(speed)) if speed else math.nan,
        "speedup_instances": len(speed),
        "same_optimum_as_reference": bool(same_opt),
        "anytime_instances_over_16_hypotheses": len(big),
        "anytime_max_gap_own_lb": max((float(r["gap_own_lb"]) for r in anyt), default=math.nan),
        "anytime_within_5pct": sum(float(r["gap_own_lb"]) <= 0.05 for r in anyt),
        "pouct_cost_ratio": float(np.median(ratios)) if ratios else math.nan,
        "pouct_configurations": len(prows),
        "pouct_worse_outside_ci": sum(bool(r.get("pouct_worse_outside_ci")) for r in prows),
        "wrong_anchor_penalty": WRONG_ANCHOR_PENALTY,
    }


def _targets(h: Row) -> list[tuple[str, str, bool]]:
    return [
        (
            "paper scale: every instance optimal, p95 <= 0.1 s",
            f"{h['paper_scale_solved_optimally']}/{h['paper_scale_instances']} optimal, "
            f"p95 {h['paper_scale_p95_time_s']:.3f} s",
            h["paper_scale_solved_optimally"] == h["paper_scale_instances"]
            and h["paper_scale_p95_time_s"] <= 0.1,
        ),
        (
            ">= 20x faster than the reference (median, same optimum)",
            f"{h['speedup_vs_reference']:.1f}x over {h['speedup_instances']} instances",
            _num(h["speedup_vs_reference"])
            and h["speedup_vs_reference"] >= 20
            and h["same_optimum_as_reference"],
        ),
        (
            "exact optimum for 25+ hypotheses within 1 s",
            f"largest: {h['largest_exact_hypotheses_within_1s']} hypotheses",
            h["largest_exact_hypotheses_within_1s"] >= 25,
        ),
        (
            "anytime within 5% of its own lower bound in 10 s (17-65 hypotheses)",
            f"{h['anytime_within_5pct']}/{h['anytime_instances_over_16_hypotheses']} within 5%, "
            f"max gap {h['anytime_max_gap_own_lb']:.1%}",
            h["anytime_instances_over_16_hypotheses"] > 0
            and h["anytime_within_5pct"] == h["anytime_instances_over_16_hypotheses"],
        ),
        (
            "lower expected cost than POUCT at every budget, outside the 95% intervals",
            f"{h['pouct_worse_outside_ci']}/{h['pouct_configurations']} configurations, "
            f"median cost ratio {h['pouct_cost_ratio']:.2f}",
            h["pouct_configurations"] > 0
            and h["pouct_worse_outside_ci"] == h["pouct_configurations"],
        ),
    ]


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
        for planner in ("ours-exact", "ours-anytime", "reference", "greedy-index"):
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
    for planner, mk in (("ours-exact", "o"), ("reference", "s"), ("greedy-index", "^")):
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
    for planner in ("pouct-random", "pouct-domain"):
        g = [r for r in rows if r["planner"] == planner]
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
    p = cli.Parser(
        prog=PROG,
        description="Benchmark the recovery planner: every planner on the same seeded "
        "instances (mark search, relational ambiguity, e-nose with odour confusion, case 1, "
        "camera-noise sweeps; unit, Euclidean and corridor layouts), single-threaded: this "
        "library's planner (exact and anytime), the exhaustive reference, a greedy index, and "
        "pomdp_py's POUCT on a subset. The full run takes about 26 minutes; it writes "
        "results.csv, summary.md, summary.json and two figures to --out.",
        epilog=exit_codes_help(),
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="a few small instances, under a minute (default: all 215)",
    )
    cli.add_out_option(p, Path("results/bench_planner"))
    p.add_argument(
        "--seed",
        type=cli.seed,
        default=0,
        help="seed of the instances and episodes, a non-negative integer (default 0)",
    )
    p.add_argument("--no-pouct", action="store_true", help="skip the POUCT part (default: run it)")
    cli.add_progress_option(p)
    return p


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
    head = _headline(rows, prows, paper_time, paper_cost)
    targets = _targets(head)
    figs = _figures(all_rows, out)
    elapsed = time.perf_counter() - t_start
    config = {k: v for k, v in cfg.items() if k != "pouct"}
    config["pouct"] = [
        {"slot": s, "instances": n, "budgets_s": b, "rollouts": r, "episodes": e}
        for s, n, b, r, e in cfg["pouct"]
    ]
    summary = {
        "headline": head,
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
    atomic_write_text(
        out / "summary.json", json.dumps(_clean(summary), indent=2, default=str) + "\n"
    )
    atomic_write_text(out / "summary.md", _summary_md(summary, rows, prows, args))
    print(json.dumps(_clean(head), indent=2, default=str))
    print(cli.wrote(out, ["results.csv", "summary.md", "summary.json", *figs]))
    return ExitCode.OK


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
        "# Planner benchmark (issue 7)",
        "",
        f"Command: `{cmd}`. {s['instances']} instances, {s['rows']} rows, "
        f"{s['total_seconds']:.0f} s in total ({s['offline_seconds']:.0f} s offline planners), "
        "single thread, wall clock.",
        "",
        f"Caps: ours exact {cfg['exact_cap']} s (status `timeout` beyond), anytime budget "
        f"{cfg['anytime_budget']} s, reference {cfg['ref_cap']} s and only up to "
        f"{cfg['ref_max_hyps']} hypotheses ({cfg['ref_max_hyps_noisy']} on noisy ones), "
        "greedy index 30 s. Noisy instances use "
        f"`nec` with confidence {cfg['noisy_confidence']} (and the depth bound 2n+2) and "
        f"are planned (ours and the reference) with the failure cost "
        f"{cfg['wrong_anchor_penalty']:g}: their objective is the penalized cost "
        "E[cost] + penalty * (1 - P(success)), the one POUCT is scored on, and a branch "
        "that cannot reach the confidence may close as `:fail`. Noise-free instances keep "
        "the paper's objective, the expected cost of a plan that always decides.",
        "",
        "## Headline",
        "",
        *_table(["metric", "value"], [[k, v] for k, v in h.items()]),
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
        "optimum (reference, else ours when proved), "
        "else to the best lower bound. `optimal` counts proved optima.",
        "",
        *_family_table(rows),
        "",
        "## POUCT (pomdp_py) against our plan, same episodes (common random numbers)",
        "",
    ]
    body = [
        [
            r["slot"],
            r["instance"],
            r["planner"],
            r["budget_s"],
            r["episodes"],
            f"{r['mc_cost']:.2f} ± {r['mc_cost_ci95']:.2f}",
            r["success_probability"],
            r.get("ours_penalized_cost", math.nan),
            f"{r.get('paired_diff', math.nan):.2f} ± {r.get('paired_diff_ci95', math.nan):.2f}",
            r.get("cost_ratio", math.nan),
            r["decision_time_mean_s"],
            r["episode_time_mean_s"],
            r["sims_per_decision"],
        ]
        for r in prows
    ]
    lines += _table(
        [
            "slot",
            "instance",
            "planner",
            "budget s",
            "episodes",
            "cost (95%)",
            "success",
            "ours (exact)",
            "POUCT - ours (95%)",
            "ratio",
            "s/decision",
            "s/episode",
            "sims",
        ],
        body,
    )
    lines += ["", "POUCT configuration: " + json.dumps(cfg["pouct"]), ""]
    for n in s["notes"]:
        lines.append(f"- {n}")
    lines += ["", "Figures: " + ", ".join(f"`{f}`" for f in s["figures"]), ""]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    raise SystemExit(main())
