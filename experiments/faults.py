"""Recovery under injected faults: ``python -m experiments faults``.

Runs every fault kind of :mod:`sensors.faults` at several rates over the
Table 1 setups (:mod:`experiments.table1`), in both recovery modes, and counts
per kind, rate and mode: trials, faults injected, anchorings that still
anchored the right object, clean failures (the recovery ended with a stated
reason), wrong anchors, anchors below the confidence threshold (probabilistic
mode), crashes and hangs. Writes into ``--out`` (default ``results/faults/``):

* ``config.json``: arguments, seed, versions, git commit;
* ``trials.csv``: one row per trial (deterministic: same seed, same bytes);
* ``summary.csv`` and ``summary.md``: the table (deterministic);
* ``timings.csv``: wall time per trial (machine-dependent).

A trial that raises is a *crash*; one that runs longer than ``--hang-limit``
seconds (wall clock, enforced by an alarm in the process that runs it) is a
*hang*. The command exits 1 if there is either. Every finished trial is
persisted as it completes (``trials.jsonl``): run the same command again
after an interruption and it resumes.

The layouts and robot noise are those of Table 1 (the seed's spawn key is
``(row, repetition)``, shared by every kind, rate and mode: common random
numbers); the faults draw from their own stream, spawned from the kind, so
two rates of one kind perturb the same calls, the higher rate more often.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import signal
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from experiments.provenance import write_config
from experiments.runner import (
    Row,
    TrialSpec,
    TrialStore,
    atomic_write_text,
    make_executor,
    run_trials,
    write_csv,
)
from experiments.table1 import MODES_BY_SEMANTICS, ROW_BY_KEY, ROWS, TableRow, play_reports

__all__ = [
    "KINDS",
    "MODES",
    "RATES",
    "TrialTimeout",
    "main",
    "markdown",
    "run_fault_trial",
    "summarize",
    "trial_specs",
]

NONE = "none"
"""The baseline: no fault injected."""

KINDS = (
    NONE,
    "dropout",
    "misclassify",
    "reflection",
    "moved-object",
    "move-failure",
    "enose-failure",
    "wild-position",
)
RATES = (0.05, 0.2, 0.5)

MODES = MODES_BY_SEMANTICS["probabilistic"]
"""The faults run the paper and probabilistic modes (the probabilistic semantics)."""
QUICK_RATES = (0.3,)
QUICK_ROWS = ("a2", "c2")
DEFAULT_TRIALS = 5
HANG_LIMIT = 60.0
CONFIDENCE_SLACK = 1e-9

TRIAL_COLUMNS = [
    "trial_id", "kind", "rate", "row", "rep", "mode", "outcome", "anchors", "injected",
    "correct", "clean", "wrong", "unconfident", "unexplained", "statuses", "reason",
]  # fmt: skip


class TrialTimeout(Exception):
    """A trial ran longer than its wall-clock limit (a hang)."""


@contextlib.contextmanager
def _alarm(seconds: float) -> Iterator[None]:
    """Raise :class:`TrialTimeout` in this thread after ``seconds`` (POSIX main thread only)."""
    usable = hasattr(signal, "setitimer") and _main_thread()
    if not usable or seconds <= 0:
        yield
        return

    def on_alarm(signum: int, frame: Any) -> None:
        raise TrialTimeout(f"no result after {seconds:g} s")

    old = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, old)


def _main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


def trial_specs(
    seed: int,
    trials: int,
    rows: Sequence[TableRow] = ROWS,
    kinds: Sequence[str] = KINDS,
    rates: Sequence[float] = RATES,
    modes: Sequence[str] = MODES,
    hang_limit: float = HANG_LIMIT,
) -> list[TrialSpec]:
    """Every (kind, rate, row, repetition, mode) trial, in the order of the result files.

    The baseline kind ``none`` runs once per row and repetition (rate 0).
    """
    specs = []
    for kind in kinds:
        for rate in (0.0,) if kind == NONE else rates:
            for ri, row in enumerate(ROWS):
                if row not in rows:
                    continue
                for rep in range(trials):
                    for mode in modes:
                        specs.append(
                            TrialSpec(
                                f"{kind}/{rate:g}/{row.key}/{rep:04d}/{mode}",
                                (ri, rep),
                                seed,
                                {
                                    "kind": kind,
                                    "rate": float(rate),
                                    "row": row.key,
                                    "rep": rep,
                                    "mode": mode,
                                    "hang_limit": float(hang_limit),
                                },
                            )
                        )
    return specs


def _wrapper(spec: TrialSpec) -> Any:
    from sensors.faults import FAULT_KINDS, Fault, FaultyRobot

    kind = spec.params["kind"]

    def wrap(robot: Any, scenario: Any) -> Any:
        faults = [] if kind == NONE else [Fault(kind, spec.params["rate"])]
        index = FAULT_KINDS.index(kind) if kind != NONE else len(FAULT_KINDS)
        seq = np.random.SeedSequence(spec.seed, spawn_key=(*spec.key, 2, index))
        return FaultyRobot(robot, faults, np.random.default_rng(seq), world=scenario.world)

    return wrap


def run_fault_trial(spec: TrialSpec) -> Row:
    """Run one trial under its fault; never raises (crashes and hangs are recorded)."""
    from planning.recovery import RecoveryConfig

    p = spec.params
    row = ROW_BY_KEY[p["row"]]
    anchors = 3 if row.family == "d" else 1
    base: Row = {
        "kind": p["kind"], "rate": p["rate"], "row": row.key, "rep": p["rep"], "mode": p["mode"],
        "anchors": anchors, "injected": 0, "correct": 0, "clean": 0, "wrong": 0,
        "unconfident": 0, "unexplained": 0, "statuses": "", "reason": "",
    }  # fmt: skip
    t0 = time.perf_counter()
    try:
        with _alarm(float(p.get("hang_limit", HANG_LIMIT))):
            played = play_reports(spec, _wrapper(spec))
    except TrialTimeout as e:
        return {**base, "outcome": "hang", "reason": f"hang: {e}", "timing": _t(t0)}
    except Exception as e:
        reason = f"crash: {type(e).__name__}: {e}"[:200]
        return {**base, "outcome": "crash", "reason": reason, "timing": _t(t0)}
    scenario, robot = played.scenario, played.robot
    confidence = RecoveryConfig().confidence
    out = {**base, "outcome": "ok", "injected": int(robot.total_injected)}
    reasons = []
    for target in scenario.targets:
        rep = next((r for r in played.reports if r.symbol == target.symbol), None)
        if rep is None:  # not reached: the top-level plan halted earlier (its reason)
            status, reason = "not-reached", played.halted
        else:
            status, reason = rep.status, rep.reason
        if status in ("anchored", "not-found"):
            if scenario.is_correct(rep.percept if rep else None, target.symbol):
                out["correct"] += 1
            else:
                out["wrong"] += 1
                reasons.append(f"{target.symbol}: wrong ({status} {rep.percept if rep else ''})")
            if (
                p["mode"] == "probabilistic"
                and rep is not None
                and status == "anchored"
                and rep.probability is not None
                and rep.probability < confidence - CONFIDENCE_SLACK
            ):
                out["unconfident"] += 1
        elif reason.strip():
            out["clean"] += 1
            reasons.append(f"{target.symbol}: {status}: {reason}")
        else:
            out["unexplained"] += 1
            reasons.append(f"{target.symbol}: {status} without a reason")
    out["statuses"] = "|".join(
        next((r.status for r in played.reports if r.symbol == t.symbol), "not-reached")
        for t in scenario.targets
    )
    out["reason"] = "; ".join(reasons)[:200]
    out["timing"] = _t(t0)
    return out


def _t(t0: float) -> dict[str, float]:
    return {"wall_s": time.perf_counter() - t0}


def summarize(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per kind, rate and mode: trials, injected faults and what became of the anchorings."""
    keys = list(dict.fromkeys((r["kind"], float(r["rate"]), r["mode"]) for r in rows))
    out = []
    for kind, rate, mode in keys:
        sel = [r for r in rows if (r["kind"], float(r["rate"]), r["mode"]) == (kind, rate, mode)]
        n = {c: sum(int(r[c]) for r in sel) for c in ("anchors", "injected", "correct", "clean")}
        m = {c: sum(int(r[c]) for r in sel) for c in ("wrong", "unconfident", "unexplained")}
        out.append(
            {
                "kind": kind,
                "rate": rate,
                "mode": mode,
                "trials": len(sel),
                **n,
                **m,
                "crashes": sum(r["outcome"] == "crash" for r in sel),
                "hangs": sum(r["outcome"] == "hang" for r in sel),
            }
        )
    return out


def markdown(summary: Sequence[Mapping[str, Any]]) -> str:
    """The faults table in Markdown."""
    lines = [
        "| fault | rate | mode | trials | injected | anchorings | correct | clean failures "
        "| wrong | below threshold | crashes | hangs |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for s in summary:
        a = max(int(s["anchors"]), 1)
        lines.append(
            f"| {s['kind']} | {s['rate']:g} | {s['mode']} | {s['trials']} | {s['injected']} "
            f"| {s['anchors']} | {s['correct']} ({s['correct'] / a:.0%}) "
            f"| {s['clean']} ({s['clean'] / a:.0%}) | {s['wrong']} ({s['wrong'] / a:.0%}) "
            f"| {s['unconfident']} | {s['crashes']} | {s['hangs']} |"
        )
    return "\n".join(lines) + "\n"


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m experiments faults", description=__doc__.split("\n")[0]
    )
    p.add_argument(
        "--trials", type=int, default=None, help=f"trials per setup, kind, rate and mode "
        f"(default {DEFAULT_TRIALS}; 1 with --quick)"
    )  # fmt: skip
    p.add_argument("--seed", type=int, default=2005, help="root seed (default 2005)")
    p.add_argument("--out", type=Path, default=Path("results/faults"), help="output directory")
    p.add_argument("--workers", type=int, default=2, help="local worker processes (default 2)")
    p.add_argument("--dask", default=None, metavar="ADDRESS|local", help="run on a Dask cluster")
    p.add_argument(
        "--quick",
        action="store_true",
        help=f"rows {' '.join(QUICK_ROWS)}, rate {QUICK_RATES[0]:g}, 1 trial (for the tests)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--rows", nargs="*", default=None, choices=[r.key for r in ROWS], help="only these rows"
    )
    p.add_argument(
        "--kinds", nargs="*", default=None, choices=list(KINDS), help="only these fault kinds"
    )
    p.add_argument(
        "--rates", nargs="*", type=float, default=None, help=f"fault rates (default {RATES})"
    )
    p.add_argument(
        "--hang-limit",
        type=float,
        default=HANG_LIMIT,
        help=f"seconds after which a trial counts as a hang (default {HANG_LIMIT:g})",
    )
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the fault experiment; returns the exit code."""
    args = _parser().parse_args(argv)
    trials = args.trials if args.trials is not None else (1 if args.quick else DEFAULT_TRIALS)
    prog = "python -m experiments faults"
    if trials < 1:
        print(f"{prog}: --trials must be at least 1", file=sys.stderr)
        return 2
    rates = args.rates if args.rates is not None else (QUICK_RATES if args.quick else RATES)
    if not rates or any(not 0.0 <= r <= 1.0 for r in rates):
        print(f"{prog}: --rates must be probabilities in [0, 1]", file=sys.stderr)
        return 2
    if not args.hang_limit > 0:
        print(f"{prog}: --hang-limit must be positive", file=sys.stderr)
        return 2
    keys = args.rows if args.rows is not None else (QUICK_ROWS if args.quick else None)
    rows = [r for r in ROWS if keys is None or r.key in keys]
    kinds = list(args.kinds) if args.kinds else list(KINDS)
    specs = trial_specs(args.seed, trials, rows, kinds, rates, hang_limit=args.hang_limit)
    out: Path = args.out
    fingerprint = {
        "experiment": "faults",
        "seed": args.seed,
        "trials": trials,
        "rows": [r.key for r in rows],
        "kinds": kinds,
        "rates": [float(r) for r in rates],
        "hang_limit": args.hang_limit,
        "version": 1,
    }
    store = TrialStore(out, fingerprint)
    write_config(out / "config.json", vars(args), trials_per_cell=trials, n_trials=len(specs))
    with make_executor(args.workers, args.dask) as executor:
        results = run_trials(
            run_fault_trial,
            specs,
            store,
            executor=executor,
            progress=not args.no_progress,
            describe=_running,
        )
    write_csv(out / "trials.csv", results, ["trial_id", *TRIAL_COLUMNS[1:]])
    summary = summarize(results)
    write_csv(out / "summary.csv", summary)
    table = markdown(summary)
    atomic_write_text(out / "summary.md", table)
    write_csv(
        out / "timings.csv",
        [{"trial_id": r["trial_id"], "wall_s": r["timing"]["wall_s"]} for r in results],
    )
    print(f"\nRecovery under faults ({trials} trials per setup, kind, rate and mode):\n")
    print(table)
    print(f"results in {out}/ (trials.csv, summary.csv, summary.md, timings.csv, config.json)")
    bad = [r for r in results if r["outcome"] != "ok"]
    totals = {
        "trials": len(results),
        "crashes": sum(r["outcome"] == "crash" for r in results),
        "hangs": sum(r["outcome"] == "hang" for r in results),
        "unconfident": sum(int(r["unconfident"]) for r in results),
    }
    print(json.dumps(totals))
    for r in bad:
        print(f"{r['outcome'].upper()} {r['trial_id']}: {r['reason']}", file=sys.stderr)
    return 1 if bad else 0


def _running(rows: list[Row]) -> str:
    a = sum(int(r["anchors"]) for r in rows)
    bad = sum(r["outcome"] != "ok" for r in rows)
    ok = sum(int(r["correct"]) for r in rows)
    return f"correct {ok / a:.0%}, crashes+hangs {bad}" if a else ""
