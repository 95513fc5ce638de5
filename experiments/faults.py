"""Recovery under injected faults: ``python -m experiments faults``.

Runs every fault kind of :mod:`sensors.faults` at several rates over the
Table 1 setups (:mod:`experiments.table1`), in both recovery modes, and counts
per kind, rate and mode: trials, faults injected, and the anchorings of each
outcome class (:func:`experiments.table1.classify`): correct, wrong, clean
failures (the system decided it cannot anchor, with its reason), internal
errors (an exception of the library, also one the recovery loop caught on a
problem it generated) and hangs; and, in the probabilistic mode, every
decision (an anchor, or "no object matches") by what its belief says of it (the
recovery's, or for a look the anchoring module found unambiguous the look's own,
:mod:`belief.first_look`): below the confidence threshold (``unconfident``:
there must be none), or no belief at all (``unbelieved``, with the wrong ones
among them, ``unbelieved_wrong``: there must be none either, since every
probabilistic decision has a belief). Writes into ``--out``
(default ``results/faults/``):

* ``config.json``: arguments, seed, versions, git commit;
* ``trials.csv``: one row per trial (deterministic: same seed, same bytes);
* ``summary.csv`` and ``summary.md``: the table (deterministic);
* ``timings.csv``: wall time per trial (machine-dependent);
* ``faults_success.png``: success by fault kind and rate, one line per kind and a
  panel per mode, and ``faults_outcomes.png``: the table as stacked bars, the
  share of each outcome class per kind and rate, a panel per mode (neither with
  ``--quick``).

A robot that raises :class:`~anchoring.errors.RobotError` (the ``sensor-error``,
``sensor-block`` and ``nan-position`` faults; a report with two detections
under one id, ``duplicate-id``) ends its anchoring as a clean failure with the
error as its reason: the robot could not go on, which is not the library's
fault. Any other exception is an internal error.

A trial that raises is an *internal error*; one that runs longer than
``--hang-limit`` seconds (wall clock) is stopped and recorded as a *hang*
(:mod:`experiments.watchdog`: the parent kills the worker of a pool, an alarm
stops a serial trial). The exit codes are those of ``reproduce``
(:mod:`planning.cli`; ``--help`` lists them). Every finished trial is persisted
as it completes (``trials.jsonl``), with the run's identity (seed,
configuration hash, code version): run the same command again after an
interruption and it resumes (``--restart`` discards the trials of another run
instead of refusing them).

The layouts and robot noise are those of Table 1 (the seed's spawn key is
``(row, repetition)``, shared by every kind, rate and mode: common random
numbers); the faults draw from their own stream, spawned from the kind, so
two rates of one kind perturb the same calls, the higher rate more often.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from anchoring._markdown import markdown_table
from experiments import cli
from experiments.provenance import write_config
from experiments.runner import (
    CORRECT,
    EXIT_CODES_HELP,
    HANG,
    INTERNAL_ERROR,
    OUTCOMES,
    WRONG,
    Row,
    TrialFailure,
    TrialSpec,
    TrialStore,
    atomic_write_text,
    exit_code,
    make_executor,
    run_trials,
    write_csv,
)
from experiments.table1 import (
    COUNT_COLUMNS,
    MODES_BY_SEMANTICS,
    ROWS,
    TableRow,
    anchorings,
    classify,
    play_reports,
    trial_outcome,
)
from experiments.watchdog import DEFAULT_HANG_LIMIT, MAX_HANG_LIMIT
from sensors.faults import FAULT_KINDS

__all__ = [
    "KINDS",
    "MODES",
    "RATES",
    "failure_row",
    "main",
    "markdown",
    "run_fault_trial",
    "summarize",
    "trial_specs",
]

NONE = "none"
"""The baseline: no fault injected."""

KINDS = (NONE, *FAULT_KINDS)
"""The baseline, then every kind of :mod:`sensors.faults` in its order."""
RATES = (0.05, 0.2, 0.5)

MODES = MODES_BY_SEMANTICS["probabilistic"]
"""The faults run the paper and probabilistic modes (the probabilistic semantics)."""
QUICK_RATES = (0.3,)
QUICK_ROWS = ("a2", "c2")
DEFAULT_TRIALS = 5
HANG_LIMIT = DEFAULT_HANG_LIMIT
CONFIDENCE_SLACK = 1e-9
FIGURE = "faults_success.png"
OUTCOMES_FIGURE = "faults_outcomes.png"

TRIAL_COLUMNS = [
    "trial_id", "kind", "rate", "row", "rep", "mode", "outcome", "anchors", "injected",
    "correct", "wrong", "clean", "internal", "hang", "unconfident", "unbelieved",
    "unbelieved_wrong", "statuses", "reason",
]  # fmt: skip
DECIDED = ("anchored", "not-found")
"""The statuses of a decision (an anchor, or "no object matches": an anchor to nothing)."""


def trial_specs(
    seed: int,
    trials: int,
    rows: Sequence[TableRow] = ROWS,
    kinds: Sequence[str] = KINDS,
    rates: Sequence[float] = RATES,
    modes: Sequence[str] = MODES,
    sensor_model: Mapping[str, str] | None = None,
) -> list[TrialSpec]:
    """Every (kind, rate, row, repetition, mode) trial, in the order of the result files.

    The baseline kind ``none`` runs once per row and repetition (rate 0).
    ``sensor_model`` chooses the belief's model, as in
    :func:`experiments.table1.trial_specs`.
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
                                }
                                | dict(sensor_model or {}),
                            )
                        )
    return specs


def _wrapper(spec: TrialSpec) -> Any:
    """The trial's robot, wrapped in its fault.

    The fault's parameters other than the rate are :class:`~sensors.faults.Fault`'s
    defaults, or those of ``spec.params["fault"]`` (a mapping; the watchdog's test
    sets ``block_time = inf``: a sensor that never returns).
    """
    from sensors.faults import Fault, FaultyRobot

    kind = spec.params["kind"]
    params = dict(spec.params.get("fault", {}))

    def wrap(robot: Any, scenario: Any) -> Any:
        faults = [] if kind == NONE else [Fault(kind, spec.params["rate"], **params)]
        index = FAULT_KINDS.index(kind) if kind != NONE else len(FAULT_KINDS)
        seq = np.random.SeedSequence(spec.seed, spawn_key=(*spec.key, 2, index))
        return FaultyRobot(robot, faults, np.random.default_rng(seq), world=scenario.world)

    return wrap


def run_fault_trial(spec: TrialSpec) -> Row:
    """Run one trial under its fault.

    An exception out of the trial propagates, and the runner stops a trial
    past its time limit: the runner records either with :func:`failure_row`.
    """
    from planning.recovery import RecoveryConfig

    p = spec.params
    t0 = time.perf_counter()
    played = play_reports(spec, _wrapper(spec))
    scenario, robot = played.scenario, played.robot
    confidence = RecoveryConfig().confidence
    classes = classify(scenario, played.reports, played.halted)
    out = {
        **_base(spec),
        "outcome": trial_outcome(classes),
        "injected": int(robot.total_injected),
        **{c: sum(a.outcome == o for a in classes) for o, c in COUNT_COLUMNS.items()},
    }
    for a in classes:
        rep = next((r for r in played.reports if r.symbol == a.symbol), None)
        if p["mode"] != "probabilistic" or rep is None or a.status not in DECIDED:
            continue
        if rep.probability is None:  # no belief gave this decision a probability
            out["unbelieved"] += 1
            out["unbelieved_wrong"] += a.outcome == WRONG
        elif rep.probability < confidence - CONFIDENCE_SLACK:
            out["unconfident"] += 1
    out["statuses"] = "|".join(a.status for a in classes)
    reasons = [f"{a.symbol}: {a.status}: {a.reason}" for a in classes if a.outcome != CORRECT]
    out["reason"] = "; ".join(reasons)[:200]
    out["timing"] = _t(t0)
    return out


def _base(spec: TrialSpec) -> Row:
    p = spec.params
    counts = dict.fromkeys(COUNT_COLUMNS.values(), 0)
    return {
        "kind": p["kind"], "rate": p["rate"], "row": p["row"], "rep": p["rep"], "mode": p["mode"],
        "anchors": anchorings(spec), "injected": 0, **counts, "unconfident": 0, "unbelieved": 0,
        "unbelieved_wrong": 0, "statuses": "", "reason": "",
    }  # fmt: skip


def failure_row(spec: TrialSpec, failure: TrialFailure) -> Row:
    """The row of a trial that gave none: every anchoring counts as ``failure.outcome``."""
    base = _base(spec)
    return {
        **base,
        "outcome": failure.outcome,
        COUNT_COLUMNS[failure.outcome]: base["anchors"],
        "statuses": failure.outcome,
        "reason": f"{failure.outcome}: {failure.reason}"[:200],
        "timing": {"wall_s": failure.wall_s},
    }


def _t(t0: float) -> dict[str, float]:
    return {"wall_s": time.perf_counter() - t0}


SUMMED = (
    "anchors", "injected", *COUNT_COLUMNS.values(), "unconfident", "unbelieved",
    "unbelieved_wrong",
)  # fmt: skip


def summarize(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per kind, rate and mode: trials, injected faults and what became of the anchorings.

    The anchorings of each outcome class (``correct``, ``wrong``, ``clean``,
    ``internal``, ``hang``: they add up to ``anchors``), the probabilistic mode's
    decisions below the confidence (``unconfident``) and without a belief
    (``unbelieved``, ``unbelieved_wrong`` of them wrong), and the trials that ended
    in an internal error or a hang (``internal_trials``, ``hang_trials``).
    """
    keys = list(dict.fromkeys((r["kind"], float(r["rate"]), r["mode"]) for r in rows))
    out = []
    for kind, rate, mode in keys:
        sel = [r for r in rows if (r["kind"], float(r["rate"]), r["mode"]) == (kind, rate, mode)]
        out.append(
            {
                "kind": kind,
                "rate": rate,
                "mode": mode,
                "trials": len(sel),
                **{c: sum(int(r[c]) for r in sel) for c in SUMMED},
                "internal_trials": sum(r["outcome"] == INTERNAL_ERROR for r in sel),
                "hang_trials": sum(r["outcome"] == HANG for r in sel),
            }
        )
    return out


def markdown(summary: Sequence[Mapping[str, Any]]) -> str:
    """The faults table in Markdown: a column per outcome class of the anchorings."""
    head = ["fault", "rate", "mode", "trials", "injected", "anchorings", "correct", "wrong"]
    head += ["clean failures", "internal errors", "hangs", "below threshold", "no belief (wrong)"]
    rows = []
    for s in summary:
        a = max(int(s["anchors"]), 1)
        cells = [s["kind"], f"{s['rate']:g}", s["mode"], s["trials"], s["injected"], s["anchors"]]
        cells += [
            f"{s[c]} ({s[c] / a:.0%})" for c in ("correct", "wrong", "clean", "internal", "hang")
        ]
        cells += [s["unconfident"], f"{s['unbelieved']} ({s['unbelieved_wrong']})"]
        rows.append(cells)
    return markdown_table(head, rows) + "\n"


PROG = "python -m experiments faults"


def _parser() -> argparse.ArgumentParser:
    p = cli.Parser(
        prog=PROG,
        description="Recovery under injected faults: every fault kind (lost images, "
        "misclassifications, reflections, moved objects, failed moves, sensors that raise or "
        "block, ...) at several rates over the Table 1 setups, in the paper and probabilistic "
        "modes, with every anchoring's outcome class (correct, wrong, clean failure, internal "
        "error, hang). Every finished trial is kept in --out as it completes: run the same "
        "command again after an interruption and it resumes.",
        epilog=EXIT_CODES_HELP,
    )
    p.add_argument(
        "--trials", type=cli.count, default=None, help=f"trials per setup, kind, rate and mode "
        f"(default {DEFAULT_TRIALS}; 1 with --quick; at most {cli.MAX_TRIALS}, and at most "
        f"{cli.MAX_RUN_TRIALS} trials in a run)"
    )  # fmt: skip
    cli.add_run_options(p, Path("results/faults"))
    p.add_argument(
        "--quick",
        action="store_true",
        help=f"rows {' '.join(QUICK_ROWS)}, rate {QUICK_RATES[0]:g}, 1 trial, no figure "
        "(for the tests; default: not quick)",
    )
    cli.add_rows_option(p, QUICK_ROWS)
    p.add_argument(
        "--kinds",
        nargs="+",
        default=None,
        choices=list(KINDS),
        metavar="KIND",
        help=f"only these fault kinds, of {' '.join(KINDS)} (default: all)",
    )
    p.add_argument(
        "--rates",
        nargs="+",
        type=cli.probability,
        default=None,
        help=f"fault rates, probabilities (default {' '.join(f'{r:g}' for r in RATES)}; "
        f"{QUICK_RATES[0]:g} with --quick)",
    )
    p.add_argument(
        "--hang-limit",
        type=cli.seconds,
        default=HANG_LIMIT,
        help=f"seconds of wall clock after which a trial is stopped and counted as a hang "
        f"(positive, at most {MAX_HANG_LIMIT:g}; default {HANG_LIMIT:g})",
    )
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the fault experiment; returns the exit code."""
    return cli.run_command(PROG, _parser(), argv, _main)


def _main(args: argparse.Namespace) -> int:
    trials = args.trials if args.trials is not None else (1 if args.quick else DEFAULT_TRIALS)
    rates = (
        list(args.rates) if args.rates is not None else list(QUICK_RATES if args.quick else RATES)
    )
    if len({f"{r:g}" for r in rates}) != len(rates):
        raise cli.UsageError(f"--rates must be distinct, got {' '.join(f'{r:g}' for r in rates)}")
    keys = args.rows if args.rows is not None else (QUICK_ROWS if args.quick else None)
    rows = [r for r in ROWS if keys is None or r.key in keys]
    kinds = list(dict.fromkeys(args.kinds)) if args.kinds else list(KINDS)
    cells = sum(1 if k == NONE else len(rates) for k in kinds) * len(rows) * len(MODES)
    cli.check_run_size(cells * trials)
    sensor_model = cli.sensor_model_params(args.sensor_model)
    specs = trial_specs(args.seed, trials, rows, kinds, rates, sensor_model=sensor_model)
    out = cli.writable_dir(args.out)
    fingerprint = {
        "experiment": "faults",
        "seed": args.seed,
        "trials": trials,
        "rows": [r.key for r in rows],
        "kinds": kinds,
        "rates": [float(r) for r in rates],
        "hang_limit": args.hang_limit,
        "sensor_model": sensor_model,
        "version": 2,  # 2: the unbelieved columns and the kinds of issue 14
    }
    with TrialStore(
        out, fingerprint, required=[*TRIAL_COLUMNS[1:], "timing"], restart=args.restart
    ) as store:
        return _run(args, trials, specs, store)


def _run(args: argparse.Namespace, trials: int, specs: list[TrialSpec], store: TrialStore) -> int:
    out: Path = args.out
    write_config(
        out / "config.json",
        vars(args),
        trials_per_cell=trials,
        n_trials=len(specs),
        run=store.identity,
    )
    with make_executor(args.workers, args.dask) as executor:
        results = run_trials(
            run_fault_trial,
            specs,
            store,
            executor=executor,
            progress=not args.no_progress,
            describe=_running,
            on_failure=failure_row,
            time_limit=args.hang_limit,
        )
    write_csv(out / "trials.csv", results, ["trial_id", *TRIAL_COLUMNS[1:]])
    summary = summarize(results)
    write_csv(out / "summary.csv", summary)
    table = markdown(summary)
    atomic_write_text(out / "summary.md", table)
    files = [
        "trials.csv",
        "summary.csv",
        "summary.md",
        "timings.csv",
        "config.json",
        "trials.jsonl",
    ]
    if not args.quick:
        from experiments.figures import faults_figure, faults_outcomes_figure

        faults_figure(summary, out / FIGURE)
        faults_outcomes_figure(summary, out / OUTCOMES_FIGURE)
        files += [FIGURE, OUTCOMES_FIGURE]
    write_csv(
        out / "timings.csv",
        [{"trial_id": r["trial_id"], "wall_s": r["timing"]["wall_s"]} for r in results],
    )
    print(f"\nRecovery under faults ({trials} trials per setup, kind, rate and mode):\n")
    print(table)
    totals: dict[str, int] = {"trials": len(results)}
    totals.update({o: sum(r["outcome"] == o for r in results) for o in OUTCOMES})
    for c in ("unconfident", "unbelieved", "unbelieved_wrong"):
        totals[c] = sum(int(r[c]) for r in results)
    print(json.dumps(totals))
    for r in results:
        if r["outcome"] in (INTERNAL_ERROR, HANG):
            print(f"{r['outcome'].upper()} {r['trial_id']}: {r['reason']}", file=sys.stderr)
    print(cli.wrote(out, files))
    return exit_code(r["outcome"] for r in results)


def _running(rows: list[Row]) -> str:
    a = sum(int(r["anchors"]) for r in rows)
    bad = sum(r["outcome"] in (INTERNAL_ERROR, HANG) for r in rows)
    ok = sum(int(r["correct"]) for r in rows)
    return f"correct {ok / a:.0%}, internal errors+hangs {bad}" if a else ""
