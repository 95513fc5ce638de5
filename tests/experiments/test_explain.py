"""The failure classifier on hand-made trials, the trials file's typed errors, and the witness."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from experiments import explain
from experiments.explain import (
    BELOW_CONFIDENCE,
    CONFLICT,
    HALTED,
    INTERNAL,
    NO_PLAN,
    NO_SAMPLE,
    NO_SLIP,
    NOT_REACHED,
    MissingTrials,
    causes,
    load_trials,
)
from experiments.reproduce import TRIAL_COLUMNS
from experiments.runner import EXIT_OK, CorruptStore, TrialStore
from planning.cli import ExitCode


def rec(**kw: Any) -> dict[str, Any]:
    """One anchoring's record as ``table1.anchoring_records`` writes it (a right anchor)."""
    base: dict[str, Any] = {
        "symbol": "g1", "status": "anchored", "outcome": "correct", "truth": "can_1",
        "anchored": "can_1", "case": 2, "recovered": True, "plans": 1, "hypotheses": 6,
        "actions": 3, "reason": "", "properties": ["color", "mark", "odor", "shape"],
        "objects": ["bottle_2", "bottle_3", "can_1", "can_2", "cup_1", "cup_2", "ball_1"], "slips": [],
    }  # fmt: skip
    return base | kw


def trial(
    *records: dict[str, Any], top: list[list[str]] | None = None, **kw: Any
) -> dict[str, Any]:
    row: dict[str, Any] = {c: "" for c in TRIAL_COLUMNS}
    row |= {"trial_id": "b4/0000/paper", "row": "b4", "rep": 0, "mode": "paper", "anchors": 1}
    row |= {"anchorings": list(records), "top_slips": top or [], "timing": {}}
    return row | kw


WRONG = {"outcome": "wrong", "reason": "wrong (anchored pi2)"}


@pytest.mark.parametrize(
    ("record", "cause"),
    [
        # a false mark on the bottle anchored: the paper's "a reflection is seen as a mark"
        (rec(**WRONG, anchored="bottle_2", slips=[["false-mark", "bottle_2"]]), "false mark"),
        # the right bottle's mark was in view and not seen; another was then taken
        (rec(**WRONG, anchored="bottle_2", slips=[["missed-mark", "can_1"]]), "missed mark"),
        # the reading on the object anchored comes before the one on the right object
        (
            rec(**WRONG, anchored="cup_2", slips=[["missed-mark", "can_1"], ["odour", "cup_2"]]),
            "e-nose misread",
        ),
        # not found: the right cup was smelled as another substance
        (
            rec(outcome="wrong", status="not-found", anchored="f", slips=[["odour", "can_1"]]),
            "e-nose misread",
        ),
        (
            rec(
                outcome="wrong",
                status="not-found",
                anchored="f",
                slips=[["missed-object", "can_1"]],
            ),
            "missed object",
        ),
        # a reading on another object (the secondary ball) when none concerns these two
        (rec(**WRONG, anchored="can_2", slips=[["colour", "ball_1"]]), "colour misread"),
        (rec(**WRONG, anchored="can_2", slips=[["localization", "r1_3"]]), "bad self-localization"),
        # a clean failure without any wrong reading: what the recovery reported
        (
            rec(outcome="clean-failure", status="conflict", anchored="-", reason="case 5: ..."),
            CONFLICT,
        ),
        (
            rec(
                outcome="clean-failure",
                status="failed",
                anchored="-",
                reason="no available observation resolves it: ...",
            ),
            NO_PLAN,
        ),
        (
            rec(
                outcome="clean-failure",
                status="failed",
                anchored="-",
                reason="pi1 matches the description, but ... P(anchor g1 = pi1) = 0.886 < 0.95",
            ),
            BELOW_CONFIDENCE,
        ),
        (rec(outcome="internal-error", status="failed", reason="IndexError: x"), INTERNAL),
        (
            rec(
                outcome="clean-failure",
                status="failed",
                anchored="-",
                reason="the e-nose could not sample pi1 from r1_6",
            ),
            NO_SAMPLE,
        ),
        # doubt: a false mark on another bottle kept the belief below the confidence (b2/0030)
        (
            rec(
                outcome="clean-failure",
                status="failed",
                anchored="-",
                slips=[["shape", "can_1"], ["false-mark", "bottle_2"]],
                reason="pi1 matches the description, but ... P(anchor gb-b = pi1) = 0.900 < 0.95",
            ),
            "false mark",
        ),
        # a false mark on the right object speaks for it: the bad localization is the cause (d/0030)
        (
            rec(
                outcome="wrong",
                status="not-found",
                anchored="f",
                slips=[["move-failure", "r1_3"], ["false-mark", "can_1"], ["localization", "r1_6"]],
            ),
            "bad self-localization",
        ),
        # a conflict: the false mark on the other can, not the right can's missed look, made two fit
        (
            rec(
                outcome="clean-failure",
                status="conflict",
                anchored="-",
                slips=[["missed-mark", "can_1"], ["false-mark", "can_2"]],
                reason="case 5",
            ),
            "false mark",
        ),
        # the data were right and the decision was not
        (rec(**WRONG, anchored="can_2"), NO_SLIP),
        # the conflict's reading comes first: a false mark made two bottles fit
        (
            rec(
                outcome="clean-failure",
                status="conflict",
                anchored="-",
                slips=[["false-mark", "bottle_3"]],
                reason="case 5",
            ),
            "false mark",
        ),
    ],
)
def test_a_failure_is_classified_from_its_own_record(record: dict[str, Any], cause: str) -> None:
    assert causes(trial(record)) == [cause]


def test_only_readings_of_properties_the_description_names_can_be_a_cause() -> None:
    cup = rec(**WRONG, anchored="cup_2", properties=["color", "odor", "shape"])
    assert causes(trial(cup | {"slips": [["false-mark", "cup_2"]]})) == [NO_SLIP]
    assert causes(trial(cup | {"slips": [["false-mark", "cup_2"], ["odour", "cup_2"]]})) == [
        "e-nose misread"
    ]
    # an object missed, a move or the localization always matter
    assert causes(trial(cup | {"slips": [["missed-object", "can_1"]]})) == ["missed object"]
    assert explain.relevant(cup | {"slips": [["missed-mark", "cup_1"], ["shape", "cup_1"]]}) == [
        ("shape", "cup_1")
    ]
    # a reading of an object of a shape the description does not name does not matter...
    assert causes(trial(cup | {"slips": [["colour", "box_1"]]})) == [NO_SLIP]
    # ... unless it is the object anchored (a box seen as a bottle)
    box = rec(**WRONG, anchored="box_1", slips=[["shape", "box_1"]])
    assert causes(trial(box)) == ["shape misread"]


def test_a_right_anchoring_has_no_cause_even_with_wrong_readings() -> None:
    assert causes(trial(rec(slips=[["false-mark", "can_2"], ["shape", "can_1"]]))) == [""]


def test_anchorings_not_reached_follow_the_first_failure() -> None:
    first = rec(**WRONG, anchored="can_2", slips=[["missed-mark", "can_1"]])
    later = rec(symbol="g2", outcome="clean-failure", status="not-reached", anchored="-", case=0)
    assert causes(trial(first, later, later)) == ["missed mark", NOT_REACHED, NOT_REACHED]
    # a top-level move that failed before any anchoring went wrong
    halted = rec(outcome="clean-failure", status="not-reached", anchored="-", case=0)
    assert causes(trial(rec(), halted, top=[["move-failure", "r1_3"]])) == ["", "move failure"]
    assert causes(trial(rec(), halted)) == ["", HALTED]


def test_the_summary_counts_recoveries_cases_and_causes() -> None:
    rows = [
        trial(
            rec(recovered=False, case=3),
            trial_id="d/0000/paper",
            row="d",
            setup=json.dumps({"ball_hidden": False, "mark_hidden": True}),
        ),
        trial(
            rec(slips=[["shape", "can_2"]]),
            rec(**WRONG, anchored="can_2", slips=[["false-mark", "can_2"]], hypotheses=40),
            trial_id="d/0001/paper",
            row="d",
        ),
        trial(rec(), trial_id="d/0000/probabilistic", row="d", mode="probabilistic"),
    ]
    summary = explain.explain(rows)
    assert [(s["row"], s["mode"]) for s in summary] == [("d", "paper"), ("d", "probabilistic")]
    s = summary[0]
    assert (s["trials"], s["anchors"], s["plain"], s["recovered"], s["correct"]) == (2, 3, 1, 2, 2)
    assert dict(s["cases"]) == {3: 1, 2: 2}
    assert dict(s["drawn"]) == {"mark_hidden": 1}
    assert dict(s["failures"]) == {"false mark": 1}
    assert dict(s["slips"]) == {"shape": 1, "false-mark": 1}
    assert s["absorbed"] == 1 and s["recovered_correct"] == 1
    assert (s["failure_hypotheses"], s["success_hypotheses"]) == (40, 6)
    text = explain.markdown(summary)
    assert (
        "| d | paper | 3 | mark_hidden 1 | 1 | 0 | 2 (1) | 2: 2, 3: 1 | 2 (67%) | 79% [60%, 91%] | false mark 1 |"
        in text
    )
    [f] = explain.failures(rows)
    assert (f["trial"], f["cause"], f["slips"]) == (
        "d/0001/paper",
        "false mark",
        ["false-mark can_2"],
    )


# ------------------------------------------------------------------ the trials file


def stored(tmp_path: Path, rows: list[dict[str, Any]]) -> Path:
    with TrialStore(tmp_path, {"seed": 1}, code="test") as store:
        for r in rows:
            store.add(r)
    return tmp_path / "trials.jsonl"


def test_load_trials_reads_a_directory_or_its_file(tmp_path: Path) -> None:
    rows = [trial(rec()), trial(rec(**WRONG, anchored="can_2"), trial_id="b4/0001/paper")]
    path = stored(tmp_path, rows)
    assert load_trials(tmp_path) == load_trials(path) == rows


def test_a_missing_trials_file_is_a_typed_error(tmp_path: Path) -> None:
    with pytest.raises(MissingTrials, match="no such trials file"):
        load_trials(tmp_path / "nowhere")
    with pytest.raises(MissingTrials, match=r"trials\.jsonl: no such trials file"):
        load_trials(tmp_path)  # a directory without trials


def test_a_device_or_a_fifo_is_refused_without_reading_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    fifo = tmp_path / "trials.jsonl"
    os.mkfifo(fifo)  # opening it to read would block until a writer comes
    for bad in (Path("/dev/zero"), fifo):  # /dev/zero would be read until memory ran out
        assert explain.main(["--results", str(bad)]) == ExitCode.BAD_INPUT
        err = capsys.readouterr().err
        assert (
            err
            == f"python -m experiments explain: {bad}: not a regular file (a device, a FIFO or a socket)\n"
        )


def test_malformed_trials_are_typed_errors_naming_the_line(tmp_path: Path) -> None:
    path = stored(tmp_path, [trial(rec())])
    good = path.read_text()
    path.write_text(good + "{not json\n")
    with pytest.raises(CorruptStore, match=r"line 2: not a valid JSON row"):
        load_trials(path)
    edited = good.replace('"can_1"', '"can_9"', 1)
    path.write_text(edited)
    with pytest.raises(CorruptStore, match="line 1: its checksum does not match"):
        load_trials(path)
    path.write_text("")
    with pytest.raises(CorruptStore, match="holds no trials"):
        load_trials(path)


def test_trials_written_before_the_records_are_refused_with_what_to_do(tmp_path: Path) -> None:
    old = trial(rec())
    del old["anchorings"], old["top_slips"]
    stored(tmp_path, [old])
    with pytest.raises(CorruptStore, match=r"line 1: no anchorings, top_slips: .* reproduce"):
        load_trials(tmp_path)


def test_a_record_of_the_wrong_shape_is_refused(tmp_path: Path) -> None:
    stored(tmp_path, [trial(rec(slips=[["false-mark"]]))])
    with pytest.raises(CorruptStore, match=r"line 1: a wrong reading is not \[kind, object\]"):
        load_trials(tmp_path)
    stored(tmp_path / "b", [trial(rec(case="2"))])
    with pytest.raises(CorruptStore, match="anchoring 0 has no int 'case'"):
        load_trials(tmp_path / "b")


def test_the_command_prints_the_table_and_exits_5_on_a_missing_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    stored(tmp_path, [trial(rec(**WRONG, anchored="bottle_2", slips=[["false-mark", "bottle_2"]]))])
    assert explain.main(["--results", str(tmp_path), "--failures"]) == EXIT_OK
    out = capsys.readouterr().out
    assert (
        "| b4 | paper | 1 | - | 0 | 0 | 1 (0) | 2: 1 | 0 (0%) | 90% [60%, 98%] | false mark 1 |"
        in out
    )
    assert (
        "b4/0000/paper g1: anchored bottle_2 (right: can_1; case 2, 6 hypotheses) -> false mark"
        in out
    )
    assert explain.main(["--results", str(tmp_path / "none")]) == ExitCode.BAD_INPUT
    assert "no such trials file" in capsys.readouterr().err
    assert explain.main(["--results", str(tmp_path), "--json"]) == EXIT_OK
    line = json.loads(capsys.readouterr().out.splitlines()[0])
    assert line["failures"] == {"false mark": 1}


# ------------------------------------------------------------------ the witness


@pytest.mark.open3d
def test_the_witness_records_false_and_missed_marks_against_the_truth() -> None:
    from experiments.witness import FALSE_MARK, MISSED_MARK, Witness
    from sensors.noise import SensorNoise
    from sensors.scenarios import make_scenario

    perfect = SensorNoise.perfect()
    # every detection without a visible mark reports one
    s = make_scenario("c2", None, np.random.default_rng(0), perfect.with_(false_mark_rate=1.0))
    s.robot.perception = "ids"  # the id percepts' noise is what these rates set
    w = Witness(s.robot, s.robot)
    w.begin()
    w.look()
    assert {k for k, _ in (x.as_list() for x in w.of(0))} == {FALSE_MARK}
    assert {o for _, o in (x.as_list() for x in w.of(0))} == {"can_1", "ball_1"}
    # a mark in view is never seen
    s = make_scenario("c2", None, np.random.default_rng(0), perfect.with_(mark_detect_prob=0.0))
    s.robot.perception = "ids"
    view = next(p for p in s.places if s.world.mark_visible_from("ball_1", p))
    w = Witness(s.robot, s.robot)
    w.move_to(view)
    w.look()
    assert [x.as_list() for x in w.of(-1)] == [[MISSED_MARK, "ball_1"]]
    # with perfect sensors nothing is wrong
    s = make_scenario("c2", None, np.random.default_rng(0), perfect)
    s.robot.perception = "ids"
    w = Witness(s.robot, s.robot)
    for p in s.places:
        w.move_to(p)
        w.look()
    assert w.slips == []
