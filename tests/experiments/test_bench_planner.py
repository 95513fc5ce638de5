from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from experiments import bench_planner
from experiments.bench import pouct
from experiments.bench.episodes import run_plan, sample_episodes
from experiments.bench.families import instances, paper_example
from experiments.bench.greedy import greedy_index_plan
from experiments.bench.instances import anchoring_domain, mark_search_text, problem
from planning.search import solve

HEADLINE_KEYS = {
    "paper_example_time_s",
    "paper_example_expected_cost",
    "paper_scale_noise_free_p95_s",
    "paper_scale_noisy_p95_s",
    "paper_scale_noisy_unbounded_optimal_share",
    "speedup_vs_fair_exhaustive_median",
    "same_optimum_as_fair_exhaustive",
    "largest_exact_hypotheses_within_1s",
    "anytime_within_2pct_share",
    "pouct_tuned_worse_outside_ci_share",
    "table1_max_planning_s",
    "cli_paper_example_wall_s",
}


def _rows(out: Path) -> list[dict[str, str]]:
    with (out / "results.csv").open(encoding="utf-8") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("bench")
    assert bench_planner.main(["--quick", "--out", str(out), "--seed", "0"]) == 0
    return out


def test_quick_writes_results_summary_and_figures(quick_run: Path) -> None:
    for name in ("results.csv", "summary.md", "summary.json"):
        assert (quick_run / name).is_file()
    summary = json.loads((quick_run / "summary.json").read_text())
    assert set(summary["headline"]) == HEADLINE_KEYS
    assert summary["headline"]["same_optimum_as_fair_exhaustive"] is True
    assert summary["headline"]["cli_paper_example_wall_s"] > 0
    assert summary["details"]["same_optimum_as_fair_exhaustive_instances"] >= 5
    assert summary["details"]["table1_instances"] == 1
    assert summary["headline"]["paper_example_expected_cost"] == pytest.approx(4.5)
    for fig in summary["figures"]:
        assert (quick_run / fig).stat().st_size > 0
    assert {t["target"] for t in summary["targets"]}
    rows = _rows(quick_run)
    planners = {r["planner"] for r in rows}
    assert {
        "ours-exact",
        "ours-anytime",
        "reference",
        "fair-exhaustive",
        "greedy-index",
    } <= planners
    assert {"pouct-random", "pouct-domain", "pouct-sense"} <= planners
    assert sum(r.get("phase") == "best" for r in rows) == 1
    assert any(r["family"] == "T1" for r in rows)
    text = (quick_run / "summary.md").read_text()
    assert "## Targets" in text


def test_quick_agrees_with_reference(quick_run: Path) -> None:
    rows = _rows(quick_run)
    by = {(r["instance"], r["planner"]): r for r in rows}
    for (inst, planner), r in by.items():
        if planner != "reference" or r["status"] != "optimal":
            continue
        ours = by[(inst, "ours-exact")]
        assert ours["status"] == "optimal"
        if r["noisy"] == "True":
            # ours deepens past the reference's fixed 2n + 2 and may find a cheaper plan there;
            # the fair baseline searches ours' depth and must agree with it
            assert float(ours["objective"]) <= float(r["objective"]) + 1e-9
            f = by.get((inst, "fair-exhaustive"))
            if f is not None and f["status"] == "optimal":
                assert float(ours["objective"]) == pytest.approx(float(f["objective"]), rel=1e-6)
        else:
            assert float(ours["expected_cost"]) == pytest.approx(
                float(r["expected_cost"]), rel=1e-9
            )
        g = by[(inst, "greedy-index")]
        if g["expected_cost"]:
            assert float(g["expected_cost"]) >= float(r["expected_cost"]) - 1e-9


def test_quick_fair_baseline_agrees_with_reference(quick_run: Path) -> None:
    by = {(r["instance"], r["planner"]): r for r in _rows(quick_run)}
    both = 0
    for (inst, planner), r in by.items():
        f = by.get((inst, "fair-exhaustive"))
        if planner != "reference" or r["status"] != "optimal" or f is None:
            continue
        if f["status"] == "optimal":
            if r["noisy"] == "True":  # the fair baseline searches ours' (deeper) depth
                assert float(f["objective"]) <= float(r["objective"]) + 1e-9
            else:
                assert float(f["objective"]) == pytest.approx(float(r["objective"]), rel=1e-6)
            both += 1
    assert both >= 5


def test_censored_ratios_count_a_timeout_at_its_limit() -> None:
    def row(inst: str, planner: str, t: float, **kw: object) -> dict[str, object]:
        return {"instance": inst, "planner": planner, "time_s": t, "status": "optimal", **kw}

    rows = [
        row("a", "ours-exact", 0.5),
        row("a", "fair-exhaustive", 5.0),
        row("b", "ours-exact", 1.0),
        row("b", "fair-exhaustive", 10.0, status="timeout", censored=True),
        row("c", "ours-exact", 1.0),
        row("c", "fair-exhaustive", math.nan, status="not-run"),
    ]
    ratios, censored = bench_planner._censored_ratios(rows, "fair-exhaustive", lambda r: True)
    assert sorted(ratios) == [10.0, 10.0] and censored == 1


def test_instances_are_seeded() -> None:
    a = [i.problem for i in instances(True, seed=3)]
    b = [i.problem for i in instances(True, seed=3)]
    assert a == b
    names = [i.name for i in instances(False)]
    assert len(names) == len(set(names))


def test_layouts_and_cautious_hypotheses() -> None:
    d = anchoring_domain()
    for layout in ("unit", "euclidean", "corridor"):
        p = problem(mark_search_text(2, 3, np.random.default_rng(0), layout=layout), d)
        assert len(p.hypotheses) == 7
    p = problem(mark_search_text(2, 3, np.random.default_rng(0), cautious=True), d)
    assert len(p.hypotheses) == 7 + 9
    with pytest.raises(ValueError, match="layout"):
        mark_search_text(2, 3, np.random.default_rng(0), layout="maze")


def test_greedy_index_and_episodes_on_paper_example() -> None:
    d = anchoring_domain()
    inst = paper_example(d)
    c = inst.compile(d)
    g = greedy_index_plan(c)
    assert g.expected_cost == pytest.approx(4.5)
    r = solve(inst.compile(d))
    eps = sample_episodes(c, 40, seed=1)
    runs = [run_plan(c, r.plan, e) for e in eps]
    assert all(x.success for x in runs)
    # the Monte Carlo mean of the exact plan is an unbiased estimate of 4.5
    assert abs(np.mean([x.cost for x in runs]) - 4.5) < 1.5
    assert sample_episodes(c, 40, seed=1) == eps


def test_time_limit_survives_an_alarm_inside_a_gc_callback():
    """A Timeout raised inside a gc callback is swallowed by Python: the limit must fire again."""
    import gc
    import time

    from experiments.bench.runs import Timeout, time_limit

    spun = []

    def slow_callback(phase, info):
        if phase == "start" and not spun:  # once: the first alarm lands in here
            spun.append(True)
            t = time.perf_counter()
            while time.perf_counter() - t < 0.2:
                pass

    def busy(t0):
        with time_limit(0.05):
            gc.collect()  # the alarm goes off in its (slow) callback
            while time.perf_counter() - t0 < 5.0:
                sum(range(20000))  # ordinary code

    gc.callbacks.append(slow_callback)
    t0 = time.perf_counter()
    try:
        with pytest.raises(Timeout):
            busy(t0)
    finally:
        gc.callbacks.remove(slow_callback)
    assert spun
    assert time.perf_counter() - t0 < 2.0


def test_quick_pouct_finalists_are_the_best_tuned_and_the_best_is_chosen_on_scored(
    quick_run: Path,
) -> None:
    summary = json.loads((quick_run / "summary.json").read_text())
    pc = summary["config"]["pouct"]
    (slot,) = pc["slots"]
    rows = [r for r in _rows(quick_run) if r["planner"].startswith("pouct")]
    tune = [r for r in rows if r["phase"] == "tune"]
    finals = sorted(
        (r for r in rows if r["phase"] in ("final", "best")), key=lambda r: int(r["tune_rank"])
    )
    assert len(tune) == len(pc["rollouts"]) * len(pc["explorations"])
    assert {int(r["episodes"]) for r in tune} == {slot["tuning_episodes"]}
    assert len(finals) == pc["finalists"] >= 2
    # the finalists are those of pouct.finalists on the tuning means, in that order
    keys = [(float(r["mc_cost"]), r["planner"]) for r in tune]
    ranked = [tune[i] for i in pouct.finalists(keys, pc["finalists"])]
    assert [(r["planner"], r["exploration"]) for r in finals] == [
        (r["planner"], r["exploration"]) for r in ranked
    ]
    for f, t in zip(finals, ranked, strict=True):
        assert float(f["tune_mc_cost"]) == pytest.approx(float(t["mc_cost"]))
        assert int(f["episodes"]) == slot["episodes"]
        assert f["paired_diff"] and f["ours_mc_cost"]
    (best,) = [r for r in finals if r["phase"] == "best"]
    assert float(best["mc_cost"]) == min(float(r["mc_cost"]) for r in finals)
    share = summary["headline"]["pouct_tuned_worse_outside_ci_share"]
    assert share == float(best["pouct_worse_outside_ci"] == "True")
    assert summary["details"]["pouct_budgets_compared"] == 1


def test_pouct_finalists_take_the_best_of_each_rollout_first() -> None:
    tuned = [
        (25.0, "random"),
        (25.0, "random"),
        (26.0, "random"),
        (30.0, "domain"),
        (27.0, "domain"),
        (25.5, "sense"),
        (40.0, "sense"),
    ]
    # three alike random configurations are the best three over all; one goes to the finals
    assert pouct.finalists(tuned, 3) == [0, 5, 4]
    assert pouct.finalists(tuned, 5) == [0, 5, 4, 1, 3]
    assert pouct.finalists(tuned, 1) == [0]
    assert pouct.finalists(tuned, 99) == [0, 5, 4, 1, 3, 6, 2]
    with pytest.raises(ValueError, match="finalists must be at least 1, got 0"):
        pouct.finalists(tuned, 0)
