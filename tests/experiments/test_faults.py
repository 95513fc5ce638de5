"""``python -m experiments faults --quick``: the table, its files, its outcome classes."""

from __future__ import annotations

import csv
import re
from pathlib import Path

import pytest

from experiments.__main__ import COMMANDS
from experiments.faults import KINDS, main, run_fault_trial, trial_specs
from experiments.runner import CLEAN_FAILURE, INTERNAL_ERROR, WRONG, exit_code
from experiments.table1 import ROW_BY_KEY
from sensors.faults import FAULT_KINDS

pytestmark = pytest.mark.open3d


@pytest.fixture(scope="module")
def quick(tmp_path_factory: pytest.TempPathFactory) -> tuple[int, str, Path]:
    """One ``faults --quick`` run: its exit code, its printed output and its folder."""
    import contextlib
    import io

    out = tmp_path_factory.mktemp("faults-quick")
    buf, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(err):
        code = main(["--quick", "--no-progress", "--workers", "1", "--out", str(out)])
    return code, buf.getvalue(), out


def test_quick_fault_run_writes_the_table_with_every_outcome_class(
    quick: tuple[int, str, Path],
) -> None:
    code, out, folder = quick
    assert "faults" in COMMANDS
    assert (
        "| fault | rate | mode | trials | injected | anchorings | correct | wrong "
        "| clean failures | internal errors | hangs | below threshold | no belief (wrong) |"
    ) in out
    for name in ("trials.csv", "summary.csv", "summary.md", "timings.csv", "config.json"):
        assert (folder / name).exists(), name
    assert not list(folder.glob("*.png"))  # no figures with --quick
    summary = list(csv.DictReader((folder / "summary.csv").read_text().splitlines()))
    assert [(s["kind"], s["mode"]) for s in summary] == [
        (k, m) for k in KINDS for m in ("paper", "probabilistic")
    ]
    for s in summary:
        assert int(s["hang"]) == int(s["hang_trials"]) == 0
        parts = sum(int(s[c]) for c in ("correct", "wrong", "clean", "internal", "hang"))
        assert parts == int(s["anchors"])
        assert int(s["unconfident"]) == 0
        assert int(s["unbelieved_wrong"]) <= int(s["unbelieved"]) <= int(s["anchors"])
        if s["mode"] == "paper":  # the paper mode keeps no belief to ask
            assert int(s["unbelieved"]) == 0
    injected = {s["kind"]: int(s["injected"]) for s in summary}
    assert injected["none"] == 0 and sum(injected.values()) > 0
    assert set(KINDS[1:]) == set(FAULT_KINDS)
    trials = list(csv.DictReader((folder / "trials.csv").read_text().splitlines()))
    assert code == exit_code(t["outcome"] for t in trials)
    for t in trials:
        if t["outcome"] == INTERNAL_ERROR:  # an exception's type and message, not a decision
            assert re.search(r"\b[A-Z]\w*Error: ", t["reason"]), t["reason"]
        elif t["outcome"] == CLEAN_FAILURE:
            assert "Error: " not in t["reason"], t["reason"]


def test_quick_fault_run_has_no_internal_error(quick: tuple[int, str, Path]) -> None:
    """Wild positions in a2 leave a cup with no place in the e-nose's reach: the planner proves
    no plan exists, and the loop reports that as its decision (a clean failure), not an error."""
    code, out, _ = quick
    assert '"internal-error": 0, "hang": 0' in out
    assert code == 0


def test_a_belief_below_the_threshold_is_never_anchored_wrong() -> None:
    """Regression (found by this experiment): in b2 an object was moved during the plan, the
    belief rejected the anchor (P < 0.95), and a later look's match was anchored anyway --
    the wrong bottle. Such a look is now recovered from (case 4: the partial candidates are
    observed, as the cautious mode does) or, with nothing left to observe, a clean failure
    with the belief's probability as its reason. Every one of the first 12 repetitions that
    takes that path is checked, and at least one must (with point-cloud percepts,
    repetition 9: recovered from, and anchored right)."""
    from experiments.faults import _wrapper
    from experiments.table1 import classify, play_reports

    rejected = re.compile(
        r"P\(anchor gb-b = pi\d+\) = 0\.\d+ < 0\.95 by the recovery's belief"
        r"|matches the description, but the recovery's belief gives"
    )
    specs = [
        s
        for s in trial_specs(2005, 12, [ROW_BY_KEY["b2"]], ["moved-object"], [0.2])
        if s.params["mode"] == "probabilistic"
    ]
    hits = 0
    for spec in specs:
        played = play_reports(spec, _wrapper(spec))
        if not any(rejected.search(x) for r in played.reports for x in [r.reason, *r.log]):
            continue
        hits += 1
        classes = classify(played.scenario, played.reports, played.halted)
        assert all(a.outcome != WRONG for a in classes), (spec.trial_id, classes)
    assert hits


def test_bad_arguments(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--trials", "0", "--out", str(tmp_path)]) == 2
    assert main(["--rates", "1.5", "--out", str(tmp_path)]) == 2
    assert main(["--hang-limit", "0", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "argument --trials: must be from 1 to 10000, got 0" in err
    assert "argument --rates: must be a probability in [0, 1], got 1.5" in err
    assert "argument --hang-limit: a time limit must be a positive" in err


def test_a_decision_at_once_carries_the_looks_belief_and_is_counted() -> None:
    """c2 under reflections, repetition 0: the anchoring module's unique full match (case 3)
    anchors at once. No recovery belief was formed, so the look's own belief
    (``belief.first_look``) gives the decision its probability: it is counted against the
    confidence like every other decision, and no decision is left without a belief."""
    spec = next(
        s
        for s in trial_specs(2005, 1, [ROW_BY_KEY["c2"]], ["reflection"], [0.2])
        if s.params["mode"] == "probabilistic"
    )
    row = run_fault_trial(spec)
    assert row["statuses"] == "anchored" and row["correct"] == 1
    assert (row["unbelieved"], row["unbelieved_wrong"], row["unconfident"]) == (0, 0, 0)


def test_the_figure_has_a_line_per_kind_from_the_baseline(tmp_path: Path) -> None:
    """A run that is not ``--quick`` draws ``faults_success.png``; the plot has one line per
    fault kind, each starting at rate 0 from the baseline, and the baseline's own line."""
    import matplotlib

    matplotlib.use("Agg")
    from experiments.faults import summarize
    from experiments.figures import plot_fault_success

    args = ["--no-progress", "--workers", "1", "--rows", "a2", "--trials", "1", "--rates", "0.5"]
    assert main([*args, "--kinds", "none", "sensor-error", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "faults_success.png").stat().st_size > 10_000
    assert (tmp_path / "faults_outcomes.png").stat().st_size > 10_000
    rows = list(csv.DictReader((tmp_path / "trials.csv").read_text().splitlines()))
    summary = summarize(rows)
    ax = plot_fault_success(summary, "paper")
    (base,) = [ln for ln in ax.get_lines() if ln.get_label() == "no fault (baseline)"]
    (line,) = [ln for ln in ax.get_lines() if ln.get_label() == "sensor-error"]
    s = next(s for s in summary if (s["kind"], s["mode"]) == ("sensor-error", "paper"))
    assert list(line.get_xdata()) == [0.0, 0.5]
    assert list(line.get_ydata()) == [base.get_ydata()[0], s["correct"] / s["anchors"]]
