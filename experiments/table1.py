"""The paper's Table 1 in simulation: rows, one trial, summaries and figures.

Each of the ten rows (§5: a Find 2-5 odors; b Reacquire 2-4 gas bottles; c can
near an occluded ball, can near a ball with a mark; d multiple recoveries) is
run on randomized layouts from ``sensors.scenarios``, in three run modes
(:data:`MODES`): ``paper`` (trust every observation), ``probabilistic`` (a
noisy-sensor belief of probabilities, anchoring at 95% probability) and
``possibilistic`` (the same with possibility degrees, anchoring at necessity
0.95; paper §4's planner is possibilistic/probabilistic), with the same sensor
noise for every row (``sensors.noise.SensorNoise`` defaults, chosen from
physical reasoning and documented there, never tuned per row).

As in the paper, the measure is the share of *anchoring operations* that
anchored the right object: one per trial in rows a-c (for b, only the
Reacquire counts, as the paper counts it), three per trial in row d, where an
anchoring that is not reached because an earlier one failed counts as a
failure. A trial's deterministic record goes to ``trials.csv``; its planning
and wall times, which depend on the machine, go to ``timings.csv``.

Every anchoring has one outcome class of :data:`experiments.runner.OUTCOMES`
(:func:`classify`): ``correct``, ``wrong``, ``clean-failure`` (the system
decided it cannot anchor and said why), ``internal-error`` (an exception of the
library, caught by the recovery loop or out of the trial, or a failure without
a reason) or ``hang``; a trial's outcome is the worst of its anchorings'.
"""

from __future__ import annotations

import json
import statistics
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from anchoring._markdown import markdown_table
from experiments.runner import (
    CLEAN_FAILURE,
    CORRECT,
    HANG,
    INTERNAL_ERROR,
    OUTCOMES,
    WRONG,
    Row,
    TrialFailure,
    TrialSpec,
)
from experiments.stats import wilson_interval

__all__ = [
    "ABLATIONS",
    "ALL_MODES",
    "AWAY_TIME",
    "COUNT_COLUMNS",
    "DETAIL_FIELDS",
    "ID_PERCEPTS",
    "MODES",
    "MODES_BY_SEMANTICS",
    "ROWS",
    "STABLE_IDS",
    "TOP_LEVEL_D",
    "Anchoring",
    "Played",
    "TableRow",
    "anchoring_records",
    "anchorings",
    "base_mode",
    "belief_model",
    "classify",
    "failure_row",
    "mode_label",
    "perception_of",
    "play_reports",
    "recovery_config",
    "run_trial",
    "summarize",
    "table_markdown",
    "trial_outcome",
    "trial_specs",
    "with_ids",
]

MODES = ("paper", "probabilistic", "possibilistic")
"""The run modes: a recovery mode and a semantics each (see :func:`recovery_config`)."""

STABLE_IDS = "+stable-ids"
"""The suffix of a run mode's stable-id ablation (``paper+stable-ids``): the simulator's earlier
oracles, both of them: its percepts come from the ray cast's ground-truth segmentation (as with
:data:`ID_PERCEPTS`) and an object keeps the same percept id in every look, which the recovery
trusts."""

ID_PERCEPTS = "+id-percepts"
"""The suffix of a run mode's id-percept ablation (``paper+id-percepts``): percepts from the ray
cast's ground-truth segmentation with drawn noise (``SimulatedRobot(perception="ids")``) instead
of the point-cloud pipeline, with fresh ids every look. Without a suffix a mode's percepts come
from the RGB-D camera's point cloud (:mod:`sensors.pointcloud`) and its ids are fresh."""

ABLATIONS = (ID_PERCEPTS, STABLE_IDS)
"""The suffixes of the ablations, in the order their columns follow a mode's."""

ALL_MODES = MODES + tuple(m + a for a in ABLATIONS for m in MODES)
"""Every run mode: point-cloud percepts (:data:`MODES`), then the ablations'."""


def base_mode(mode: str) -> str:
    """A run mode without its ablation's suffix (``paper+id-percepts`` -> ``paper``)."""
    for suffix in ABLATIONS:
        mode = mode.removesuffix(suffix)
    return mode


def perception_of(mode: str) -> str:
    """The simulated robot's perception in a run mode: ``cloud``, or ``ids`` for the ablations."""
    return "cloud" if mode == base_mode(mode) else "ids"


def with_ids(modes: Sequence[str], ids: str, perception: str = "cloud") -> tuple[str, ...]:
    """The run modes for ``reproduce --perception P --ids I``.

    ``perception``: ``cloud`` (default: the point-cloud pipeline), ``ids`` (the
    id-percept ablation) or ``both``; ``ids``: ``fresh`` (default), ``stable``
    (the stable-id ablation, id percepts and the id oracle) or ``both``.
    Fresh ids come with every perception asked for; stable ids with id percepts only.
    """
    if perception not in ("cloud", "ids", "both"):
        raise ValueError(f"unknown perception {perception!r}; expected cloud, ids or both")
    if ids not in ("fresh", "stable", "both"):
        raise ValueError(f"unknown percept ids {ids!r}; expected fresh, stable or both")
    out: tuple[str, ...] = ()
    if ids in ("fresh", "both"):
        if perception in ("cloud", "both"):
            out += tuple(modes)
        if perception in ("ids", "both"):
            out += tuple(m + ID_PERCEPTS for m in modes)
    if ids in ("stable", "both"):
        out += tuple(m + STABLE_IDS for m in modes)
    return out


MODES_BY_SEMANTICS = {
    "probabilistic": ("paper", "probabilistic"),
    "possibilistic": ("paper", "possibilistic"),
    "both": MODES,
}
"""The run modes of ``reproduce --semantics``: the paper mode always runs, as the baseline."""

AWAY_TIME = 300.0
"""Seconds the robot spends on other tasks in setup (b) while the bottles are moved."""

TOP_LEVEL_D = (
    "((move r1_2) (find g1) (go-near g1) (inspect g1)"
    " (move r1_3) (find g2) (go-near g2) (inspect g2)"
    " (move r1_4) (find g3) (go-near g3) (inspect g3)"
    " (move r1_1))"
)
"""Setup (d): inspect the three garbage cans and return home (13 steps, 3 anchorings)."""


@dataclass(frozen=True, slots=True)
class TableRow:
    """One row of the paper's Table 1."""

    key: str
    family: str
    n: int | None
    label: str
    paper_anchors: int
    paper_success: float


ROWS: tuple[TableRow, ...] = (
    TableRow("a2", "a", 2, "Find 2 odors", 11, 0.82),
    TableRow("a3", "a", 3, "Find 3 odors", 15, 0.80),
    TableRow("a4", "a", 4, "Find 4 odors", 21, 0.763),
    TableRow("a5", "a", 5, "Find 5 odors", 25, 0.76),
    TableRow("b2", "b", 2, "Reacquire 2 gas bottles", 15, 0.87),
    TableRow("b3", "b", 3, "Reacquire 3 gas bottles", 10, 0.80),
    TableRow("b4", "b", 4, "Reacquire 4 gas bottles", 10, 0.90),
    TableRow("c1", "c1", None, "Find can near (occluded) ball", 10, 0.80),
    TableRow("c2", "c2", None, "Find can near ball with mark", 15, 0.93),
    TableRow("d", "d", None, "Multiple recoveries", 24, 0.79),
)
ROW_BY_KEY = {r.key: r for r in ROWS}


def trial_specs(
    seed: int,
    trials: int,
    rows: Sequence[TableRow] = ROWS,
    modes: Sequence[str] = MODES,
    true_sensors: str | None = None,
    sensor_model: Mapping[str, str] | None = None,
) -> list[TrialSpec]:
    """Every (row, repetition, mode) trial, in the order of the result files.

    The seed's spawn key is ``(row index, repetition)``: every mode of a
    repetition sees the same layout and the same robot noise stream, so a
    mode's results do not depend on which other modes run beside it.
    ``sensor_model`` (:func:`experiments.cli.sensor_model_params`) chooses the
    belief's model (:func:`belief_model`; default ``calibrated``).
    """
    specs = []
    for ri, row in enumerate(ROWS):
        if row not in rows:
            continue
        for rep in range(trials):
            for mode in modes:
                specs.append(
                    TrialSpec(
                        f"{row.key}/{rep:04d}/{mode}",
                        (ri, rep),
                        seed,
                        {"row": row.key, "rep": rep, "mode": mode}
                        | ({"true_sensors": true_sensors} if true_sensors else {})
                        | dict(sensor_model or {}),
                    )
                )
    return specs


Wrap = Callable[[Any, Any], Any]
"""``wrap(robot, scenario) -> robot``: what the recovery drives instead of the scenario's robot
(the fault runs wrap it in a ``sensors.faults.FaultyRobot``)."""


def belief_model(params: Mapping[str, Any], perception: str) -> Any:
    """The belief's sensor model of a trial (``params`` of :func:`trial_specs`).

    ``params["sensor_model"]`` is ``hand`` (the hand-set model,
    :meth:`~belief.sensor_model.SensorModel.default`), ``file`` (the model of
    ``params["sensor_model_text"]``, whatever the perception) or ``calibrated``
    (the default): :meth:`~belief.sensor_model.SensorModel.calibrated` for a robot
    whose ``perception`` is the point-cloud pipeline, the hand-set model for one
    with id-based perception (``ids``), whose simulated noise *is* the hand-set model.
    """
    from belief.sensor_model import SensorModel

    choice = params.get("sensor_model", "calibrated")
    if choice == "file":
        return SensorModel.parse(params["sensor_model_text"], "<--sensor-model>")
    if choice not in ("calibrated", "hand"):
        raise ValueError(f"unknown sensor model {choice!r}; expected calibrated, hand or file")
    if choice == "hand" or perception == "ids":
        return SensorModel.default()
    return SensorModel.calibrated()


def recovery_config(mode: str, noise: Any = None) -> Any:
    """The :class:`planning.recovery.RecoveryConfig` of a run mode of :data:`MODES`.

    ``paper`` and ``probabilistic`` are the recovery modes of that name in the
    probabilistic semantics; ``possibilistic`` is the probabilistic mode (a
    noisy-sensor belief, anchoring at the confidence) in the possibilistic
    semantics. ``noise`` is the belief's sensor model (default: the hand-set
    one, :meth:`~belief.sensor_model.SensorModel.default`). Every other parameter
    is the default.

    Raises
    ------
    ValueError
        For a name that is not a run mode.
    """
    from belief.worlds import Semantics
    from planning.recovery import Mode, RecoveryConfig

    base = base_mode(mode)
    configs = {
        "paper": (Mode.PAPER, Semantics.PROBABILISTIC),
        "probabilistic": (Mode.PROBABILISTIC, Semantics.PROBABILISTIC),
        "possibilistic": (Mode.PROBABILISTIC, Semantics.POSSIBILISTIC),
    }
    if base not in configs:
        raise ValueError(f"unknown run mode {mode!r}; expected one of {', '.join(ALL_MODES)}")
    recovery_mode, semantics = configs[base]
    extra = {} if noise is None else {"noise": noise}
    return RecoveryConfig(
        mode=recovery_mode,
        semantics=semantics,
        trust_percept_ids=mode.endswith(STABLE_IDS),
        **extra,
    )


def build(spec: TrialSpec, wrap: Wrap | None = None) -> tuple[Any, Any]:
    """The scenario and the recovery module of a trial (also used for the figures).

    The recovery drives the robot through a :class:`experiments.witness.Witness`
    (outermost, around ``wrap``'s robot if any), which records every wrong
    reading against the ground truth; the recovery is a
    :class:`~experiments.witness.WitnessedRecovery`, which tells it which
    anchoring operation runs. Neither draws a random number: a trial's
    readings and decisions are those of the bare robot.
    """
    from experiments.witness import Witness, WitnessedRecovery
    from sensors.scenarios import make_scenario

    row = ROW_BY_KEY[spec.params["row"]]
    rng = spec.rng()
    noise = None
    if spec.params.get("true_sensors"):
        # the simulator's true noise from another sensor model than the belief's (mis-specification)
        from belief.sensor_model import SensorModel
        from sensors.noise import SensorNoise

        true_model = SensorModel.parse(spec.params["true_sensors"], "<--true-sensors>")
        noise = SensorNoise.from_model(true_model)
    scenario = make_scenario(row.family, row.n, rng, noise=noise)
    scenario.robot.stable_ids = spec.params["mode"].endswith(STABLE_IDS)  # before its first look
    scenario.robot.perception = perception_of(spec.params["mode"])
    robot = scenario.robot if wrap is None else wrap(scenario.robot, scenario)
    witness = Witness(robot, scenario.robot)
    belief = belief_model(spec.params, scenario.robot.perception)
    recovery = WitnessedRecovery(witness, config=recovery_config(spec.params["mode"], belief))
    return scenario, recovery


DETAIL_FIELDS = ("anchorings", "top_slips")
"""The fields of a trial's row beyond its table columns, for :mod:`experiments.explain`: every
counted anchoring's record (:func:`anchoring_records`) and the wrong readings and moves of the
top-level plan outside any anchoring (``[kind, object]``, :mod:`experiments.witness`)."""

COUNT_COLUMNS = {
    CORRECT: "correct",
    WRONG: "wrong",
    CLEAN_FAILURE: "clean",
    INTERNAL_ERROR: "internal",
    HANG: "hang",
}
"""The column of a trial's row that counts its anchorings of each outcome class."""


def anchorings(spec: TrialSpec) -> int:
    """The number of anchoring operations a trial counts (3 in row d, 1 elsewhere)."""
    return 3 if ROW_BY_KEY[spec.params["row"]].family == "d" else 1


def run_trial(spec: TrialSpec) -> Row:
    """Run one trial; the row has a ``timing`` entry that the caller moves to ``timings.csv``.

    An exception out of the trial propagates: the runner records it with
    :func:`failure_row` (``run_trials(..., on_failure=failure_row)``).
    """
    return play(spec)[0]


def failure_row(spec: TrialSpec, failure: TrialFailure) -> Row:
    """The row of a trial that gave none: every anchoring counts as ``failure.outcome``."""
    row = ROW_BY_KEY[spec.params["row"]]
    n = anchorings(spec)
    counts = {c: n if o == failure.outcome else 0 for o, c in COUNT_COLUMNS.items()}
    return {
        "row": row.key, "rep": spec.params["rep"], "mode": spec.params["mode"],
        "n": row.n if row.n is not None else "", "setup": "", "anchors": n,
        "outcome": failure.outcome, **counts, "truth": "", "anchored": "",
        "statuses": failure.outcome, "cases": "", "recoveries": 0, "replans": 0, "actions": 0,
        "reason": f"{failure.outcome}: {failure.reason}"[:160], "anchorings": [], "top_slips": [],
        "timing": {"planning_s": [], "wall_s": failure.wall_s},
    }  # fmt: skip


def play(spec: TrialSpec) -> tuple[Row, Any]:
    """Run one trial and return its row with the scenario it ran in (for pictures)."""
    played = play_reports(spec)
    return played.row, played.scenario


@dataclass(frozen=True, slots=True)
class Played:
    """One trial's row, the scenario it ran in, the robot driven and every anchoring report."""

    row: Row
    scenario: Any
    robot: Any
    reports: list[Any]
    halted: str


def play_reports(spec: TrialSpec, wrap: Wrap | None = None) -> Played:
    """Run one trial (on the robot ``wrap`` gives, if any) and keep its anchoring reports."""
    from planning.recovery.toplevel import TopLevelPlan, execute_top_level

    t0 = time.perf_counter()
    row = ROW_BY_KEY[spec.params["row"]]
    scenario, recovery = build(spec, wrap)
    reports = []
    actions = 0
    halted = ""
    if row.family == "d":
        plan = TopLevelPlan.parse(TOP_LEVEL_D)
        descs = {t.symbol: t.description for t in scenario.targets}
        top = execute_top_level(plan, recovery, descs)
        reports = top.anchorings
        actions = top.actions
        halted = top.halted_at
    elif row.family == "b":
        first = recovery.find(
            scenario.symbol, scenario.description
        )  # the trivial Find: not counted
        if first.status == "anchored":
            scenario.robot.idle(AWAY_TIME)
            moves = np.random.SeedSequence(spec.seed, spawn_key=(*spec.key, 1))
            scenario.rearrange(np.random.default_rng(moves))
            reports = [recovery.reacquire(scenario.symbol)]
        else:
            reports = [first]
        actions = sum(r.actions for r in reports)
    else:
        reports = [recovery.find(scenario.symbol, scenario.description)]
        actions = reports[0].actions
    symbols = [t.symbol for t in scenario.targets]
    classes = classify(scenario, reports, halted)
    internal = next((a.reason for a in classes if a.outcome == INTERNAL_ERROR), "")
    truth = [scenario.targets[i].answer or "f" for i in range(len(symbols))]
    got = [_anchored_object(scenario, r) for r in reports]
    plan_times = [t for r in reports for t in r.planning_times]
    result = {
        "row": row.key,
        "rep": spec.params["rep"],
        "mode": spec.params["mode"],
        "n": row.n if row.n is not None else "",
        "setup": json.dumps(
            {k: v for k, v in scenario.info.items() if isinstance(v, bool | int | str)},
            sort_keys=True,
        ),
        "anchors": len(symbols),
        "outcome": trial_outcome(classes),
        **{c: sum(a.outcome == o for a in classes) for o, c in COUNT_COLUMNS.items()},
        "truth": "|".join(truth),
        "anchored": "|".join(got),
        "statuses": "|".join(r.status for r in reports),
        "cases": "|".join(str(r.case) for r in reports),
        "recoveries": sum(r.recovered for r in reports),
        "replans": sum(r.replans for r in reports),
        "actions": actions,
        "reason": (
            internal or next((r.reason for r in reports if r.status not in ("anchored",)), "")
        )[:160],
        "anchorings": anchoring_records(scenario, recovery, reports, classes),
        "top_slips": [s.as_list() for s in recovery.witness.of(-1)],
        "timing": {
            "planning_s": plan_times,
            "wall_s": time.perf_counter() - t0,
        },
    }
    return Played(result, scenario, recovery.robot, reports, halted)


def _anchored_object(scenario: Any, report: Any) -> str:
    """The ground-truth object a report anchored; ``f`` for not-found, ``-`` for no decision."""
    if report.percept:
        return str(scenario.truth(report.detection).name)
    return "f" if report.status == "not-found" else "-"


def _hypotheses(problem_text: str) -> int:
    """The number of hypotheses of a recovery problem (its ``format_problem`` text)."""
    from planning.parser import parse_problem

    return len(parse_problem(problem_text, "<recovery problem>").hypotheses)


def anchoring_records(
    scenario: Any, recovery: Any, reports: Sequence[Any], classes: Sequence[Anchoring]
) -> list[dict[str, Any]]:
    """What a trial row keeps of each counted anchoring, to explain it later.

    One dict per target, in the scenario's order (:mod:`experiments.explain`
    reads them): ``symbol``, ``status`` and ``outcome`` (of :func:`classify`),
    ``truth`` (the right object, ``f`` for none), ``anchored`` (the object
    anchored, ``f`` for not-found, ``-`` for no decision), ``case`` (the
    paper's case of the first classification, 0 when not reached),
    ``recovered`` (a recovery plan was made), ``plans`` (planning rounds),
    ``hypotheses`` (the most hypotheses of its recovery problems), ``actions``,
    ``reason``, ``properties`` (the properties its description names, of the
    primary and the secondaries), ``objects`` (the objects whose true shape it
    names: which objects' readings can matter) and ``slips`` (``[kind,
    object]`` of every wrong reading or move while it ran,
    :mod:`experiments.witness`).
    """
    from anchoring.syntax import parse_description

    out = []
    for target, a in zip(scenario.targets, classes, strict=True):
        rep = next((r for r in reports if r.symbol == a.symbol), None)
        desc = parse_description(target.description, primary=target.symbol)
        shapes = {v for o in desc.iter_objects() if (c := o.property("shape")) for v in c.values}
        out.append(
            {
                "symbol": a.symbol,
                "status": a.status,
                "outcome": a.outcome,
                "truth": target.answer or "f",
                "anchored": "-" if rep is None else _anchored_object(scenario, rep),
                "case": 0 if rep is None else int(rep.case),
                "recovered": rep is not None and bool(rep.recovered),
                "plans": 0 if rep is None else len(rep.plans),
                "hypotheses": 0 if rep is None else max(map(_hypotheses, rep.problems), default=0),
                "actions": 0 if rep is None else int(rep.actions),
                "reason": a.reason[:160],
                "properties": sorted({c.name for o in desc.iter_objects() for c in o.properties}),
                "objects": sorted(o.name for o in scenario.world.objects if o.kind.name in shapes),
                "slips": [] if rep is None else [s.as_list() for s in recovery.slips_of(rep)],
            }
        )
    return out


@dataclass(frozen=True, slots=True)
class Anchoring:
    """One anchoring operation of a trial: its symbol, status, outcome class and why."""

    symbol: str
    status: str
    outcome: str
    reason: str


def classify(scenario: Any, reports: Sequence[Any], halted: str = "") -> list[Anchoring]:
    """The outcome class of every target's anchoring (in the scenario's target order).

    * ``correct`` / ``wrong``: an object was anchored, or ``not-found`` decided, and it
      is (or is not) the ground truth;
    * ``internal-error``: the recovery loop caught an exception
      (``RecoveryReport.error``), or the anchoring failed without a reason, or it was
      not reached because an earlier anchoring ended in an internal error;
    * ``clean-failure``: any other failure (``failed``, ``conflict``), with its
      reason; an anchoring not reached because the top-level plan halted (row d)
      is one, with the halt's reason.
    """
    errors = [r for r in reports if getattr(r, "error", None)]
    out = []
    for target in scenario.targets:
        sym = target.symbol
        rep = next((r for r in reports if r.symbol == sym), None)
        if rep is None:
            if errors:
                out.append(
                    Anchoring(sym, "not-reached", INTERNAL_ERROR, f"after {errors[0].error}")
                )
            elif halted.strip():
                out.append(Anchoring(sym, "not-reached", CLEAN_FAILURE, halted))
            else:
                out.append(Anchoring(sym, "not-reached", INTERNAL_ERROR, "not reached, no reason"))
        elif rep.error:
            out.append(Anchoring(sym, rep.status, INTERNAL_ERROR, rep.error))
        elif rep.status in ("anchored", "not-found"):
            ok = scenario.is_correct(rep.detection if rep.percept else None, sym)
            why = "" if ok else f"wrong ({rep.status} {rep.percept or ''})".strip()
            out.append(Anchoring(sym, rep.status, CORRECT if ok else WRONG, why))
        elif rep.reason.strip():
            out.append(Anchoring(sym, rep.status, CLEAN_FAILURE, rep.reason))
        else:
            out.append(Anchoring(sym, rep.status, INTERNAL_ERROR, f"{rep.status} without a reason"))
    return out


def trial_outcome(classes: Sequence[Anchoring]) -> str:
    """A trial's outcome: the worst of its anchorings' (in the order of ``OUTCOMES``)."""
    return max((a.outcome for a in classes), key=OUTCOMES.index, default=CORRECT)


def summarize(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per row and mode: trials, anchors, successes, rate with a 95% interval, mean actions.

    With the anchorings of every outcome class (``correct``, ``wrong``, ``clean``,
    ``internal``, ``hang``; see :data:`COUNT_COLUMNS`).

    Rows come in the order of :data:`ROWS`, then :data:`MODES`; a mode with no
    trials (``reproduce --semantics probabilistic``) has no rows.
    """
    out = []
    for row in ROWS:
        for mode in ALL_MODES:
            sel = [r for r in rows if r["row"] == row.key and r["mode"] == mode]
            if not sel:
                continue
            anchors = sum(int(r["anchors"]) for r in sel)
            ok = sum(int(r["correct"]) for r in sel)
            lo, hi = wilson_interval(ok, anchors)
            out.append(
                {
                    "row": row.key,
                    "experiment": row.label,
                    "mode": mode,
                    "paper_anchors": row.paper_anchors,
                    "paper_success": row.paper_success,
                    "trials": len(sel),
                    "anchors": anchors,
                    "success": ok / anchors if anchors else float("nan"),
                    "ci_low": lo,
                    "ci_high": hi,
                    **{
                        c: sum(int(r.get(c, 0)) for r in sel)
                        for c in list(COUNT_COLUMNS.values())[1:]
                    },
                    "mean_actions": float(np.mean([int(r["actions"]) for r in sel])),
                    "recoveries": sum(int(r["recoveries"]) for r in sel),
                }
            )
    return out


def timing_summary(
    timings: Sequence[Mapping[str, Any]],
) -> dict[tuple[str, str], tuple[float, float]]:
    """Planning time median and max (seconds) per (row, mode)."""
    by: dict[tuple[str, str], list[float]] = {}
    for t in timings:
        by.setdefault((t["row"], t["mode"]), []).extend(t["planning_s"])
    nan = float("nan")
    return {k: (statistics.median(v), max(v)) if v else (nan, nan) for k, v in by.items()}


def markdown(
    summary: Sequence[Mapping[str, Any]],
    timing: Mapping[tuple[str, str], tuple[float, float]] | None = None,
) -> str:
    """The table in Markdown: the paper's numbers beside ours, per mode.

    Beside the success (correct anchorings), the anchorings of the other outcome
    classes: wrong, clean failures, internal errors and hangs.
    """
    head = ["row", "experiment", "paper #anchors", "paper success", "mode", "trials", "#anchors"]
    head += ["success [95% CI]", "wrong", "clean failures", "internal errors", "hangs"]
    head += ["mean actions"]
    if timing is not None:
        head.append("planning median / max (ms)")
    rows = []
    for s in summary:
        cells = [s["row"], s["experiment"], s["paper_anchors"], f"{s['paper_success']:.1%}"]
        cells += [s["mode"], s["trials"], s["anchors"]]
        cells.append(f"{s['success']:.1%} [{s['ci_low']:.0%}, {s['ci_high']:.0%}]")
        cells += [s["wrong"], s["clean"], s["internal"], s["hang"], f"{s['mean_actions']:.1f}"]
        if timing is not None:
            med, mx = timing.get((s["row"], s["mode"]), (float("nan"), float("nan")))
            cells.append("-" if np.isnan(med) else f"{med * 1e3:.0f} / {mx * 1e3:.0f}")
        rows.append(cells)
    return markdown_table(head, rows) + "\n"


MODE_ABBREVIATIONS = {"paper": "paper", "probabilistic": "prob.", "possibilistic": "poss."}
MODE_ABBREVIATIONS |= {
    m + suffix: f"{a}, {what}"
    for m, a in MODE_ABBREVIATIONS.items()
    for suffix, what in ((ID_PERCEPTS, "id percepts"), (STABLE_IDS, "stable ids"))
}
ABLATION_LABELS = {ID_PERCEPTS: "id-percept ablation", STABLE_IDS: "stable-id ablation"}
"""How a column of each ablation is headed."""


def mode_label(mode: str) -> str:
    """``paper mode`` or ``paper mode, id-percept ablation``: a column's or a legend's words."""
    base = base_mode(mode)
    return f"{base} mode" if mode == base else f"{base} mode, {ABLATION_LABELS[mode[len(base) :]]}"


def table_markdown(
    summary: Sequence[Mapping[str, Any]],
    timing: Mapping[tuple[str, str], tuple[float, float]] | None = None,
) -> str:
    """The README's Table 1: one line per row, a success column per mode that ran.

    Columns: the paper's anchors and success, ours per mode with its 95%
    interval, the mean actions per mode and (with ``timing``) the planning
    median and maximum of each mode other than ``paper``.
    """
    modes = [m for m in ALL_MODES if any(s["mode"] == m for s in summary)]
    timed = [m for m in modes if m in MODES and m != "paper"] if timing is not None else []
    abbr = " / ".join(MODE_ABBREVIATIONS[m] for m in modes)
    head = ["row", "experiment", "paper #anchors", "paper success"]
    head += [f"ours, {mode_label(m)} [95% CI]" for m in modes]
    head += [f"mean actions ({abbr})"]
    head += [f"planning median / max, ms ({MODE_ABBREVIATIONS[m]})" for m in timed]
    body = []
    for row in ROWS:
        by = {s["mode"]: s for s in summary if s["row"] == row.key}
        if not by:
            continue
        cells = [row.key, row.label, str(row.paper_anchors), f"{row.paper_success * 100:g}%"]
        for m in modes:
            s = by.get(m)
            cells.append(
                "-"
                if s is None
                else f"{s['success']:.0%} [{s['ci_low'] * 100:.0f}, {s['ci_high'] * 100:.0f}]"
            )
        cells.append(
            " / ".join("-" if m not in by else f"{by[m]['mean_actions']:.1f}" for m in modes)
        )
        for m in timed:
            assert timing is not None
            med, mx = timing.get((row.key, m), (float("nan"), float("nan")))
            cells.append("-" if np.isnan(med) else f"{med * 1e3:.0f} / {mx * 1e3:.0f}")
        body.append(cells)
    return markdown_table(head, body) + "\n"
