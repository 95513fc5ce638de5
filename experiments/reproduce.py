"""Reproduce the paper's Table 1 in simulation: ``python -m experiments reproduce``.

Runs the ten rows on randomized layouts in the run modes ``paper``,
``probabilistic`` and ``possibilistic`` (``--semantics probabilistic`` or
``possibilistic`` runs the paper mode and that one only; the default ``both``
runs all three) and prints the paper's numbers beside ours. A mode's trials
are the same whichever other modes run (the seed's spawn key is the row and
repetition). Writes into ``--out`` (default ``results/table1/``):

* ``config.json``: arguments, seed, versions, git commit;
* ``trials.csv``: one row per trial and mode (ground truth and what happened);
* ``summary.csv`` and ``summary.md``: the table (deterministic: same seed,
  same bytes, whatever the backend or interruptions);
* ``timings.csv`` and ``timing.md``: planning and wall times (machine-dependent);
* ``table1.md``: the README's table, one line per row and a column per mode
  (with planning times, so machine-dependent);
* ``success.png``: success per row, paper vs every mode; one map per setup of
  its first row's first trial with the robot's path, named by the trial
  (``map_d_0000_probabilistic_seed2005.png``).

Every finished trial is persisted as it completes (``trials.jsonl``); run the
same command again after an interruption and it resumes where it stopped.
Beside the ``trials.csv`` columns its rows keep each anchoring's record and the
wrong readings of the sensors while it ran (:data:`experiments.table1.DETAIL_FIELDS`);
``python -m experiments explain --results DIR`` classifies every failure's cause
from them (:mod:`experiments.explain`). A
trial that runs longer than ``--hang-limit`` seconds (default 60) is stopped
and recorded as a hang (:mod:`experiments.watchdog`).

Every anchoring, and every trial, has an outcome class: correct, wrong, clean
failure (the system decided it cannot anchor, with its reason), internal error
(an exception of the library's own code, also one the recovery loop caught on a
problem it generated) or hang; the summary tables have a column for each.

Every row of ``trials.jsonl`` carries the run's identity (seed, configuration
hash, code version); a resume refuses trials of another run unless told
``--restart``, and ``--out`` is locked while a run uses it
(:class:`experiments.runner.TrialStore`).

Exit codes (those of every command, :mod:`planning.cli`; ``--help`` lists them):
0 every trial ran without an internal error or a hang; 1 at least one trial
ended in an internal error; 2 usage error; 3 at least one trial hung (and none
ended in an internal error); 4 the results store refused (``--out`` in use by
another run, trials of another run, or a corrupt row); 5 a sensor-model file
that cannot be used; 130 interrupted (Ctrl-C: the finished trials are kept, and
the same command resumes). The last line printed names where the files went.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from experiments import cli
from experiments.provenance import write_config
from experiments.runner import (
    EXIT_CODES_HELP,
    HANG,
    INTERNAL_ERROR,
    OUTCOMES,
    TrialSpec,
    TrialStore,
    atomic_write_text,
    exit_code,
    make_executor,
    run_trials,
    write_csv,
)
from experiments.table1 import (
    ALL_MODES,
    DETAIL_FIELDS,
    MODES_BY_SEMANTICS,
    ROWS,
    TableRow,
    failure_row,
    markdown,
    run_trial,
    summarize,
    table_markdown,
    timing_summary,
    trial_specs,
    with_ids,
)
from experiments.watchdog import DEFAULT_HANG_LIMIT, MAX_HANG_LIMIT

__all__ = ["main"]

PROG = "python -m experiments reproduce"
DEFAULT_TRIALS = 50
QUICK_TRIALS = 1

RESULT_FILES = (
    "trials.csv", "summary.csv", "summary.md", "timings.csv", "timing.md", "table1.md",
    "config.json", "trials.jsonl",
)  # fmt: skip
"""The files every run writes into ``--out`` (with the figures unless ``--quick``)."""

TRIAL_COLUMNS = [
    "trial_id", "row", "rep", "mode", "n", "setup", "anchors", "outcome", "correct", "wrong",
    "clean", "internal", "hang", "truth", "anchored", "statuses", "cases", "recoveries",
    "replans", "actions", "reason",
]  # fmt: skip


def _parser() -> argparse.ArgumentParser:
    p = cli.Parser(
        prog=PROG,
        description="Reproduce the paper's Table 1 in simulation: its ten rows on randomized "
        "layouts of a ray-cast world, in the paper's recovery mode and the noisy-sensor modes, "
        "beside the paper's numbers. Every finished trial is kept in --out as it completes: "
        "run the same command again after an interruption and it resumes.",
        epilog=EXIT_CODES_HELP,
    )
    p.add_argument(
        "--trials",
        type=cli.count,
        default=None,
        help=f"trials per row and mode (default {DEFAULT_TRIALS}, {QUICK_TRIALS} with --quick; "
        f"at most {cli.MAX_TRIALS}, "
        f"and at most {cli.MAX_RUN_TRIALS} trials in a run)",
    )
    cli.add_run_options(p, Path("results/table1"))
    p.add_argument(
        "--quick",
        action="store_true",
        help=f"{QUICK_TRIALS} trial per row and mode, no figures (default: not quick)",
    )
    p.add_argument(
        "--hang-limit",
        type=cli.seconds,
        default=DEFAULT_HANG_LIMIT,
        help=f"seconds of wall clock after which a trial is stopped and counted as a hang "
        f"(positive, at most {MAX_HANG_LIMIT:g}; default {DEFAULT_HANG_LIMIT:g})",
    )
    cli.add_rows_option(p)
    p.add_argument(
        "--true-sensors",
        type=cli.sensor_model_file("--true-sensors"),
        default=None,
        metavar="FILE",
        help="a sensor-model file for the simulator's true noise (mark, presence, shape, colour "
        "and odour rates), while the belief keeps the library's model: measures a mis-specified "
        "model (default: the simulator has the belief's numbers); the camera's rates are drawn "
        "only for id percepts (--perception ids): the point-cloud pipeline makes its own errors",
    )
    p.add_argument(
        "--semantics",
        choices=list(MODES_BY_SEMANTICS),
        default="both",
        help="the noisy-sensor mode's belief: probabilistic, possibilistic or both (default); "
        "the paper mode always runs",
    )
    p.add_argument(
        "--perception",
        choices=["cloud", "ids", "both"],
        default="cloud",
        help="how a look becomes percepts: the RGB-D camera's point cloud through the perception "
        "pipeline (cloud, default: the result); the ray cast's ground-truth segmentation with "
        "drawn noise (ids, the id-percept ablation); or both (the ablation's column beside "
        "each mode's)",
    )
    p.add_argument(
        "--ids",
        choices=["fresh", "stable", "both"],
        default="fresh",
        help="percept ids: fresh every look, as a real detector's, associated by the recovery "
        "(default); stable, the simulator's oracle with id percepts (the stable-id ablation); "
        "or both",
    )
    return p


def _running(rows: list[dict[str, Any]]) -> str:
    parts = []
    for mode in ALL_MODES:
        sel = [r for r in rows if r["mode"] == mode]
        a = sum(int(r["anchors"]) for r in sel)
        if a:
            parts.append(f"{mode} {sum(int(r['correct']) for r in sel) / a:.0%}")
    return ", ".join(parts)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the reproduction; returns the exit code."""
    return cli.run_command(PROG, _parser(), argv, _main)


def _main(args: argparse.Namespace) -> int:
    trials = (
        args.trials if args.trials is not None else (QUICK_TRIALS if args.quick else DEFAULT_TRIALS)
    )
    rows = [r for r in ROWS if args.rows is None or r.key in args.rows]
    modes = with_ids(MODES_BY_SEMANTICS[args.semantics], args.ids, args.perception)
    cli.check_run_size(trials * len(rows) * len(modes))
    sensor_model = cli.sensor_model_params(args.sensor_model)
    specs = trial_specs(args.seed, trials, rows, modes, args.true_sensors, sensor_model)
    out = cli.writable_dir(args.out)
    fingerprint = {
        "seed": args.seed,
        "trials": trials,
        "rows": [r.key for r in rows],
        "modes": list(modes),
        "hang_limit": args.hang_limit,
        **({"true_sensors": args.true_sensors} if args.true_sensors else {}),
        "sensor_model": sensor_model,
        "version": 2,  # 2: rows keep every anchoring's record and wrong readings (explain)
    }
    with TrialStore(
        out,
        fingerprint,
        required=[*TRIAL_COLUMNS[1:], *DETAIL_FIELDS, "timing"],
        restart=args.restart,
    ) as store:
        return _run(args, trials, rows, specs, store)


def _run(
    args: argparse.Namespace,
    trials: int,
    rows: list[TableRow],
    specs: list[TrialSpec],
    store: TrialStore,
) -> int:
    out: Path = args.out
    write_config(
        out / "config.json", vars(args), trials_per_row=trials, n_trials=len(specs),
        run=store.identity,
    )  # fmt: skip
    with make_executor(args.workers, args.dask) as executor:
        results = run_trials(
            run_trial,
            specs,
            store,
            executor=executor,
            progress=not args.no_progress,
            describe=_running,
            on_failure=failure_row,
            time_limit=args.hang_limit,
        )
    timings = [
        {"trial_id": r["trial_id"], "row": r["row"], "mode": r["mode"], **r["timing"]}
        for r in results
    ]
    write_csv(out / "trials.csv", results, TRIAL_COLUMNS)
    summary = summarize(results)
    write_csv(out / "summary.csv", summary)
    atomic_write_text(out / "summary.md", markdown(summary))
    write_csv(
        out / "timings.csv",
        [
            {"trial_id": t["trial_id"], "planning_s": t["planning_s"], "wall_s": t["wall_s"]}
            for t in timings
        ],
    )
    timing = timing_summary(timings)
    table = markdown(summary, timing)
    atomic_write_text(out / "timing.md", table)
    wide = table_markdown(summary, timing)
    atomic_write_text(out / "table1.md", wide)
    files = [*RESULT_FILES]
    if not args.quick:
        from experiments.figures import map_figures, success_figure

        success_figure(summary, out / "success.png")
        maps = map_figures(args.seed, [r.key for r in rows], out)
        files += ["success.png", *(p.name for p in maps)]
    print(f"\nTable 1 in simulation ({trials} trials per row and mode, seed {args.seed}):\n")
    print(table)
    print(wide)
    totals = {"trials": len(results)}
    totals.update({o: sum(r["outcome"] == o for r in results) for o in OUTCOMES})
    print(json.dumps(totals))
    for r in results:
        if r["outcome"] in (INTERNAL_ERROR, HANG):
            print(f"{r['outcome'].upper()} {r['trial_id']}: {r['reason']}", file=sys.stderr)
    print(cli.wrote(out, files))
    return exit_code(r["outcome"] for r in results)
