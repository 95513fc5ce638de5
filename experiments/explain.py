"""Why the Table 1 rows come out as they do, from the trials themselves.

``python -m experiments explain --results results/table1`` reads the trials a
``reproduce`` run stored (``trials.jsonl``: every row with its checksum) and
prints, per row and mode: the anchorings, how many needed a recovery and
which of the paper's cases (§3) the first look gave, the successes, and the
cause of every failure, classified from the trial's own record
(:func:`causes`):

* a wrong reading of the sensors (:mod:`experiments.witness`): a false mark,
  a missed mark, an e-nose misreading, a shape or colour misreading, an object
  in view the camera did not report, a move that failed, bad self
  localization; the reading that concerns the object anchored (a false mark
  on the wrong bottle; in a conflict or a failure, a false mark or odour on
  any object but the right one) comes first, then the one that hid the right
  object (a missed mark on it), then any other reading of the anchoring
  (:data:`ANY_READING`). Only readings
  that can matter count (:func:`relevant`): a wrong mark, odour, shape or
  colour where the description names that property (a false mark on a cup
  does not matter to "the green cup that smells of ethanol"), of an object of
  a shape the description names (or of the object anchored), and every move;
* otherwise what the recovery reported: no observation resolves it (the
  planner proved it), the e-nose could not sample the object from the place
  the plan went to (its position estimate put the place out of reach), a
  case-5 conflict, a belief below the confidence, no decision within the
  recovery rounds;
* an anchoring not reached because an earlier one failed (row d), an
  internal error, a hang;
* ``no wrong reading``: a failure none of the above explains (the data were
  right and the decision was not: association, relation or belief).

With ``--failures`` every failed anchoring is listed with its readings. The
summary also counts the wrong readings of anchorings that still came out
right ("absorbed"), and the most hypotheses of a failure's recovery problems
(the planning size).
"""

from __future__ import annotations

import argparse
import json
import stat
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from anchoring._markdown import markdown_table
from experiments import cli
from experiments.runner import (
    CORRECT,
    EXIT_OK,
    HANG,
    INTERNAL_ERROR,
    CorruptStore,
    Row,
    StoreError,
    TrialStore,
    parse_row,
)
from experiments.stats import wilson_interval
from experiments.table1 import DETAIL_FIELDS, MODES, ROWS
from experiments.witness import (
    COLOUR,
    FALSE_MARK,
    GHOST,
    LOCALIZATION,
    MISSED_MARK,
    MISSED_OBJECT,
    MOVE_FAILURE,
    ODOUR,
    SHAPE,
    SPLIT,
)
from planning.cli import ExitCode, exit_codes_help

__all__ = [
    "CAUSES",
    "MissingTrials",
    "causes",
    "explain",
    "failures",
    "load_trials",
    "main",
    "markdown",
    "relevant",
]

PROG = "python -m experiments explain"

SLIP_CAUSES = {
    FALSE_MARK: "false mark",
    MISSED_MARK: "missed mark",
    ODOUR: "e-nose misread",
    SHAPE: "shape misread",
    COLOUR: "colour misread",
    MISSED_OBJECT: "missed object",
    MOVE_FAILURE: "move failure",
    LOCALIZATION: "bad self-localization",
    GHOST: "percept of no object",
    SPLIT: "object seen as two",
}
"""The cause a wrong reading of each kind stands for."""

NO_PLAN = "no plan: no observation resolves it"
NO_SAMPLE = "e-nose out of reach"
CONFLICT = "conflict (case 5)"
BELOW_CONFIDENCE = "belief below the confidence"
NO_DECISION = "no decision within the rounds"
NOT_REACHED = "not reached: an earlier anchoring failed"
HALTED = "not reached: the top-level plan halted"
INTERNAL = "internal error"
HUNG = "hang"
NO_SLIP = "no wrong reading"
CAUSES = (
    *SLIP_CAUSES.values(), NO_PLAN, NO_SAMPLE, CONFLICT, BELOW_CONFIDENCE, NO_DECISION,
    NOT_REACHED, HALTED, INTERNAL, HUNG, NO_SLIP,
)  # fmt: skip
"""Every cause :func:`causes` gives a failure, in the order the summary lists them."""

READS = {FALSE_MARK: "mark", MISSED_MARK: "mark", ODOUR: "odor", SHAPE: "shape", COLOUR: "color"}
"""The description's property a wrong reading of each kind is about (the others always matter)."""

FOR_THE_ANCHORED = (FALSE_MARK, ODOUR, COLOUR, SHAPE, GHOST)
"""Readings that make a wrong object fit (on the object anchored)."""
AGAINST_THE_RIGHT = (MISSED_MARK, ODOUR, MISSED_OBJECT, COLOUR, SHAPE)
"""Readings that make the right object not fit (on the right object)."""
ADDS_A_MATCH = (FALSE_MARK, ODOUR)
"""Readings that report a value an object does not have (a mark, a substance): on an object but
the right one, what makes a second candidate fit in a conflict or doubt in a failure."""
ANY_READING = (MISSED_MARK, MISSED_OBJECT, ODOUR, FALSE_MARK, GHOST, SPLIT, LOCALIZATION,
               MOVE_FAILURE, COLOUR, SHAPE)  # fmt: skip
"""Any other reading of the anchoring, in this order (but a false mark on the right object, which
speaks for it): what was not seen (on a secondary object, say), what was seen that is not
there, the robot's motion (what it sees after a bad localization it sees from elsewhere), then
shapes and colours misread on other objects (which make them fit less, not more)."""


class MissingTrials(StoreError):
    """The trials file (or directory) to explain does not exist or is not readable."""


def load_trials(path: Path) -> list[Row]:
    """The rows of a ``reproduce`` run: ``path`` is its ``--out`` directory or its ``trials.jsonl``.

    Every line is checked as the results store checks it (valid JSON, the
    fields of a Table 1 row and of its anchorings' records, the checksum);
    the run's identity is not asked for (any run can be explained).

    Raises
    ------
    MissingTrials
        No such file, not a regular file, or it cannot be read.
    CorruptStore
        A line that is not a row this library wrote, or a row written before
        the rows kept their anchorings' records (naming the file and line).
    """
    from experiments.reproduce import TRIAL_COLUMNS

    path = Path(path)
    file = path / TrialStore.FILE if path.is_dir() else path
    try:
        if not stat.S_ISREG(file.stat().st_mode):  # before opening: a FIFO would block
            raise MissingTrials(f"{file}: not a regular file (a device, a FIFO or a socket)")
        data = file.read_bytes()
    except FileNotFoundError:
        raise MissingTrials(
            f"{file}: no such trials file (give the --out directory of "
            "python -m experiments reproduce, or its trials.jsonl)"
        ) from None
    except OSError as e:
        raise MissingTrials(f"{file}: cannot read it ({e.strerror or e})") from None
    end = data.rfind(b"\n") + 1  # a last line cut short by a kill is not a row yet
    rows = []
    for n, line in enumerate(data[:end].splitlines(), start=1):
        if not line.strip():
            continue
        row = parse_row(file, n, line, ("trial_id", *TRIAL_COLUMNS[1:]))
        missing = [k for k in DETAIL_FIELDS if k not in row]
        if missing:
            raise CorruptStore(
                file, n, f"no {', '.join(missing)}: written before the trials kept their "
                "anchorings' records; run python -m experiments reproduce again"
            )  # fmt: skip
        _check_records(file, n, row)
        rows.append({k: v for k, v in row.items() if k not in ("run", "check")})
    if not rows:
        raise CorruptStore(file, 0, "holds no trials")
    return rows


RECORD_FIELDS = {
    "symbol": str, "status": str, "outcome": str, "truth": str, "anchored": str, "case": int,
    "recovered": bool, "hypotheses": int, "reason": str, "properties": list, "objects": list,
    "slips": list,
}  # fmt: skip


def _check_records(file: Path, n: int, row: Mapping[str, Any]) -> None:
    recs = row["anchorings"]
    if not isinstance(recs, list) or not isinstance(row["top_slips"], list):
        raise CorruptStore(file, n, "anchorings and top_slips must be lists")
    for i, rec in enumerate(recs):
        if not isinstance(rec, dict):
            raise CorruptStore(file, n, f"anchoring {i} is not an object")
        for key, kind in RECORD_FIELDS.items():
            if not isinstance(rec.get(key), kind):
                raise CorruptStore(
                    file, n, f"anchoring {i} has no {kind.__name__} {key!r} (got {rec.get(key)!r})"
                )
        for slip in [*rec["slips"], *row["top_slips"]]:
            if not (
                isinstance(slip, list) and len(slip) == 2 and all(isinstance(x, str) for x in slip)
            ):
                raise CorruptStore(file, n, f"a wrong reading is not [kind, object]: {slip!r}")


REPORTED = (
    ("no available observation", NO_PLAN),
    ("could not sample", NO_SAMPLE),
    (" < ", BELOW_CONFIDENCE),
    ("no decision after", NO_DECISION),
)
"""What a failure with no wrong reading reported, by the words of its reason (the recovery
loop's and the executor's messages, ``planning.recovery``), in this order."""


def _slips(items: Iterable[Sequence[str]]) -> set[tuple[str, str]]:
    return {(str(k), str(o)) for k, o in items}


MOVES = (MOVE_FAILURE, LOCALIZATION)
"""Slips of the robot's motion: they matter whatever the description."""


def relevant(rec: Mapping[str, Any]) -> list[tuple[str, str]]:
    """The wrong readings of an anchoring's record that can matter to its description.

    Every move and self-localization slip; a reading of an object of a shape
    the description names (``objects``), or of the object anchored, when it is
    a missed object or about a property the description names
    (``properties``: a mark, an odour, a shape, a colour).
    """
    props, objs = set(rec["properties"]), {*rec["objects"], rec["anchored"]}
    return [
        (str(k), str(o))
        for k, o in rec["slips"]
        if k in MOVES or (o in objs and (k not in READS or READS[k] in props))
    ]


def _cause(rec: Mapping[str, Any], earlier_failed: bool, top: set[tuple[str, str]]) -> str:
    """The cause of one failed anchoring (see the module docstring)."""
    outcome, status, reason = rec["outcome"], rec["status"], str(rec["reason"])
    if outcome == HANG:
        return HUNG
    if outcome == INTERNAL_ERROR:
        return INTERNAL
    if status == "not-reached":
        if earlier_failed:
            return NOT_REACHED
        moved = [k for k, _ in sorted(top) if k in MOVES]
        return SLIP_CAUSES[moved[0]] if moved else HALTED
    slips = set(relevant(rec))
    got, truth = rec["anchored"], rec["truth"]
    if got not in ("f", "-", truth):  # a wrong object fitted
        for kind in FOR_THE_ANCHORED:
            if (kind, got) in slips:
                return SLIP_CAUSES[kind]
    if status in ("conflict", "failed"):  # another object may have fitted (case 5, or doubt)
        for kind in ADDS_A_MATCH:
            if any(k == kind and o != truth for k, o in slips):
                return SLIP_CAUSES[kind]
    if truth != "f":
        for kind in AGAINST_THE_RIGHT:
            if (kind, truth) in slips:
                return SLIP_CAUSES[kind]
    for kind in ANY_READING:
        if any(k == kind and (k, o) != (FALSE_MARK, truth) for k, o in slips):
            return SLIP_CAUSES[kind]
    if status == "conflict":
        return CONFLICT
    return next((c for phrase, c in REPORTED if phrase in reason), NO_SLIP)


def causes(row: Mapping[str, Any]) -> list[str]:
    """The cause of each anchoring of a trial row (``""`` for a correct one), in its order.

    Classified from the row alone: its anchorings' records (outcome, status,
    the right and the anchored object, the reason) and the wrong readings
    (``slips``) the witness recorded while each ran, and for an anchoring not
    reached, whether an earlier one failed or the top-level plan's own moves
    went wrong (``top_slips``).
    """
    out = []
    failed = False
    top = _slips(row.get("top_slips", []))
    for rec in row["anchorings"]:
        if rec["outcome"] == CORRECT:
            out.append("")
            continue
        out.append(_cause(rec, failed, top))
        failed = True
    return out


def explain(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per row and mode (in Table 1's order): anchorings, recoveries, cases, successes, causes.

    Keys: ``row``, ``mode``, ``trials``, ``anchors``, ``plain`` (anchored or
    decided without a recovery plan), ``not_reached`` (row d: after an earlier
    failure), ``drawn`` (a Counter of the layout choices that were true in
    how many trials, e.g. setup d's ``mark_hidden``), ``recovered``, ``cases`` (a Counter of
    the paper's case of the first look, 0 for not reached), ``correct``,
    ``recovered_correct`` (the recovered anchorings that came out right),
    ``failures`` (a Counter of :data:`CAUSES`), ``slips`` (a Counter of the
    wrong readings that can matter, :func:`relevant`, of all anchorings by
    kind), ``absorbed`` (anchorings that had one and still came out right),
    ``failure_hypotheses``
    and ``success_hypotheses`` (the most hypotheses of a recovery problem),
    and the paper's row: ``paper_anchors``, ``paper_success`` and its 95%
    interval ``paper_low``, ``paper_high`` (Wilson, on the paper's count:
    with 10-25 anchorings a row, the paper's own numbers are that uncertain).
    """
    out = []
    for table_row in ROWS:
        for mode in MODES:
            sel = [r for r in rows if r["row"] == table_row.key and r["mode"] == mode]
            if not sel:
                continue
            recs = [
                (rec, c) for r in sel for rec, c in zip(r["anchorings"], causes(r), strict=True)
            ]
            slips: Counter[str] = Counter(k for rec, _ in recs for k, _ in relevant(rec))
            ok = [rec for rec, c in recs if not c]
            bad = [rec for rec, c in recs if c]
            paper_ok = round(table_row.paper_success * table_row.paper_anchors)
            lo, hi = wilson_interval(paper_ok, table_row.paper_anchors)
            out.append(
                {
                    "row": table_row.key,
                    "mode": mode,
                    "paper_anchors": table_row.paper_anchors,
                    "paper_success": table_row.paper_success,
                    "paper_low": lo,
                    "paper_high": hi,
                    "trials": len(sel),
                    "anchors": len(recs),
                    "plain": sum(
                        not rec["recovered"] and rec["status"] != "not-reached" for rec, _ in recs
                    ),
                    "not_reached": sum(rec["status"] == "not-reached" for rec, _ in recs),
                    "drawn": Counter(k for r in sel for k, v in _setup(r).items() if v is True),
                    "recovered": sum(bool(rec["recovered"]) for rec, _ in recs),
                    "recovered_correct": sum(bool(rec["recovered"]) for rec in ok),
                    "cases": Counter(int(rec["case"]) for rec, _ in recs),
                    "correct": len(ok),
                    "failures": Counter(c for _, c in recs if c),
                    "slips": slips,
                    "absorbed": sum(bool(relevant(rec)) for rec in ok),
                    "failure_hypotheses": max((int(r["hypotheses"]) for r in bad), default=0),
                    "success_hypotheses": max((int(r["hypotheses"]) for r in ok), default=0),
                }
            )
    return out


def _setup(row: Mapping[str, Any]) -> dict[str, Any]:
    """What the seed chose for a trial's layout (its ``setup`` column; empty when it gave none)."""
    try:
        info = json.loads(row.get("setup") or "{}")
    except ValueError:
        return {}
    return info if isinstance(info, dict) else {}


def failures(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Every failed anchoring: trial, symbol, status, right and anchored object, cause, readings."""
    out = []
    for r in rows:
        for rec, c in zip(r["anchorings"], causes(r), strict=True):
            if c:
                out.append(
                    {
                        "trial": r["trial_id"], "symbol": rec["symbol"], "status": rec["status"],
                        "truth": rec["truth"], "anchored": rec["anchored"], "case": rec["case"],
                        "cause": c, "hypotheses": rec["hypotheses"],
                        "slips": [f"{k} {o}" for k, o in rec["slips"]], "reason": rec["reason"],
                    }
                )  # fmt: skip
    return out


def _counts(c: Mapping[Any, int], order: Sequence[Any] | None = None) -> str:
    keys = [k for k in (order if order is not None else sorted(c)) if c.get(k)]
    return ", ".join(f"{k} {c[k]}" for k in keys) or "-"


def markdown(summary: Sequence[Mapping[str, Any]]) -> str:
    """The explanation as a Markdown table, one line per row and mode."""
    head = ["row", "mode", "anchorings", "layouts drawn", "no recovery", "not reached"]
    head += ["recovered (right)", "cases (first look)", "success", "paper [95% CI]"]
    head += ["failures by cause", "wrong readings that matter (all)", "right despite one"]
    head += ["hypotheses, failures / successes (max)"]
    rows = []
    for s in summary:
        cases = ", ".join(f"{k}: {v}" for k, v in sorted(s["cases"].items()))
        cells = [s["row"], s["mode"], s["anchors"], _counts(s["drawn"]), s["plain"]]
        cells += [s["not_reached"], f"{s['recovered']} ({s['recovered_correct']})", cases]
        cells.append(f"{s['correct']} ({s['correct'] / max(s['anchors'], 1):.0%})")
        cells.append(f"{s['paper_success'] * 100:g}% [{s['paper_low']:.0%}, {s['paper_high']:.0%}]")
        cells += [_counts(s["failures"], CAUSES), _counts(s["slips"], list(SLIP_CAUSES))]
        cells += [s["absorbed"], f"{s['failure_hypotheses']} / {s['success_hypotheses']}"]
        rows.append(cells)
    return markdown_table(head, rows) + "\n"


def _failure_lines(items: Sequence[Mapping[str, Any]]) -> str:
    lines = []
    for f in items:
        lines.append(
            f"{f['trial']} {f['symbol']}: {f['status']} {f['anchored']} (right: {f['truth']}; "
            f"case {f['case']}, {f['hypotheses']} hypotheses) -> {f['cause']}; readings: "
            f"{', '.join(f['slips']) or 'none'}; {f['reason']}"
        )
    return "\n".join(lines) + ("\n" if lines else "")


def _parser() -> argparse.ArgumentParser:
    p = cli.Parser(
        prog=PROG,
        description="Why the Table 1 rows come out as they do: read the trials a reproduce run "
        "stored and print, per row and mode, the anchorings, the recoveries, the cases of the "
        "first look, the successes and the cause of every failure (a wrong sensor reading, "
        "what the recovery reported, or none).",
        epilog=exit_codes_help(ExitCode.BAD_INPUT),
    )
    p.add_argument(
        "--results",
        type=Path,
        default=Path("results/table1"),
        metavar="PATH",
        help="the --out directory of a reproduce run, or its trials.jsonl (default results/table1)",
    )
    cli.add_rows_option(p)
    p.add_argument(
        "--modes",
        nargs="+",
        default=None,
        choices=list(MODES),
        metavar="MODE",
        help=f"only these modes, of {' '.join(MODES)} (default: all)",
    )
    p.add_argument(
        "--failures", action="store_true", help="list every failed anchoring too (default: not)"
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="print the summary as JSON lines instead (default: a Markdown table)",
    )
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Explain a reproduce run's trials; returns the exit code (2 usage, 5 a bad trials file)."""
    return cli.run_command(PROG, _parser(), argv, _main, {StoreError: ExitCode.BAD_INPUT})


def _main(args: argparse.Namespace) -> int:
    rows = load_trials(args.results)  # a StoreError: one line on stderr, exit code 5
    rows = [
        r
        for r in rows
        if (args.rows is None or r["row"] in args.rows)
        and (args.modes is None or r["mode"] in args.modes)
    ]
    summary = explain(rows)
    if args.json:
        for s in summary:
            print(json.dumps({k: dict(v) if isinstance(v, Counter) else v for k, v in s.items()}))
    else:
        print(markdown(summary), end="")
    if args.failures:
        print()
        print(_failure_lines(failures(rows)), end="")
    return EXIT_OK
