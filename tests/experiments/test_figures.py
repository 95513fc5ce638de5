"""The experiments' figures: maps named by their trial, the Table 1 legend, the faults table."""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from experiments.figures import map_figures, map_name
from experiments.table1 import ROWS, trial_specs


@pytest.mark.open3d
def test_map_named_by_its_trial(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    titles: list[str] = []
    save = matplotlib.figure.Figure.savefig

    def keep(fig, path, **kw):  # the titles, read as the figure is written
        titles.append(fig.get_suptitle())
        titles.append(fig.axes[0].get_title())
        return save(fig, path, **kw)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", keep)
    paths = map_figures(2005, ["c2"], tmp_path)
    assert [p.name for p in paths] == ["map_c2_0000_probabilistic_seed2005.png"]
    assert paths[0].stat().st_size > 10_000
    assert (
        titles[0]
        == "Table 1, c2: Find can near ball with mark\ntrial c2/0000/probabilistic, seed 2005"
    )
    outcome = r"(correct|(wrong|clean-failure|internal-error|hang) \(truth [\w-]+\))"
    assert re.fullmatch(rf"g1: (anchored \w+|[a-z-]+), {outcome}; \d+ actions", titles[1])


def test_map_name() -> None:
    spec = trial_specs(7, 1, [next(r for r in ROWS if r.key == "d")], ["paper"])[0]
    assert map_name(spec) == "map_d_0000_paper_seed7.png"
    plt.close("all")


def _cell(kind: str, rate: float, mode: str, **counts: int) -> dict[str, object]:
    row: dict[str, object] = {"kind": kind, "rate": rate, "mode": mode, "trials": 2}
    row |= {c: counts.get(c, 0) for c in ("correct", "wrong", "clean", "internal", "hang")}
    row["anchors"] = sum(counts.values())
    return row


def test_faults_outcomes_bars_add_up_and_follow_the_table() -> None:
    from experiments.figures import OUTCOME_COLORS, plot_fault_outcomes

    summary = [
        _cell("none", 0.0, "paper", correct=4),
        _cell("dropout", 0.05, "paper", correct=3, wrong=1),
        _cell("dropout", 0.5, "paper", correct=1, clean=2, hang=1),
        _cell("sensor-error", 0.5, "paper", clean=3, internal=1),
        _cell("none", 0.0, "probabilistic", correct=4),
    ]
    ax = plot_fault_outcomes(summary, "paper")
    assert ax.get_title() == "paper mode: 16 anchorings, 1 internal errors, 1 hangs"
    bars = ax.patches
    assert len(bars) == 4 * 5  # a bar per cell of the mode, a segment per outcome class
    ys = sorted({b.get_y() for b in bars}, reverse=True)
    assert len(ys) == 4
    for y, cell in zip(ys, summary[:4], strict=True):  # from the top, in the table's order
        segments = sorted((b for b in bars if b.get_y() == y), key=lambda b: b.get_x())
        assert sum(b.get_width() for b in segments) == pytest.approx(1.0)
        colors = [matplotlib.colors.to_hex(b.get_facecolor()) for b in segments]
        assert colors == list(OUTCOME_COLORS.values())
        assert segments[0].get_width() == pytest.approx(cell["correct"] / cell["anchors"])
    assert [t.get_text() for t in ax.get_yticklabels()] == ["0", "0.05", "0.5", "0.5"]
    assert [t.get_text() for t in ax.texts] == ["none", "dropout", "sensor-error"]
    plt.close(ax.figure)


def test_faults_outcomes_figure_reads_summary_csv(tmp_path: Path) -> None:
    """The figure is drawn from the summary as the run writes it, or as ``summary.csv`` reads back."""
    import csv

    from experiments.figures import faults_outcomes_figure
    from experiments.runner import write_csv

    summary = [
        _cell("none", 0.0, "paper", correct=4),
        _cell("dropout", 0.2, "paper", correct=3, wrong=1),
        _cell("none", 0.0, "probabilistic", correct=3, clean=1),
        _cell("dropout", 0.2, "probabilistic", correct=2, clean=2),
    ]
    write_csv(tmp_path / "summary.csv", summary)
    rows = list(csv.DictReader((tmp_path / "summary.csv").read_text().splitlines()))
    faults_outcomes_figure(rows, tmp_path / "faults_outcomes.png")
    assert (tmp_path / "faults_outcomes.png").stat().st_size > 10_000


def test_table1_legend_names_the_papers_authors() -> None:
    """The paper's bars are Broxvall et al.'s numbers (Pippi is their robot, not an author)."""
    from experiments.figures import PAPER_LABEL, plot_success
    from experiments.table1 import summarize

    rows = [{"row": "a2", "mode": m, "anchors": 2, "correct": 1, "actions": 3, "recoveries": 1}
            for m in ("paper", "probabilistic", "paper+id-percepts")]  # fmt: skip
    ax = plot_success(summarize(rows))
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[0] == PAPER_LABEL == "paper (Broxvall et al., 2005)"
    assert not any("Pippi" in lab for lab in labels)
    assert ax.get_ylabel() == "share of the anchorings that were correct"
    plt.close(ax.figure)


def test_cost_gap_splits_gaps_to_the_optimum_from_gaps_to_a_bound(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from experiments.bench_planner import cost_gap_figure

    rows = [
        {"planner": "greedy-index", "hypotheses": 4, "gap_kind": "optimum", "gap": 0.2},
        {"planner": "ours-anytime", "hypotheses": 4, "gap_kind": "optimum", "gap": 0.0},
        {"planner": "ours-anytime", "hypotheses": 9, "gap_kind": "lower-bound", "gap": 15.0},
        {"planner": "ours-exact", "hypotheses": 9, "gap_kind": "optimum", "gap": 0.0},
    ]
    kept: list[object] = []
    monkeypatch.setattr(plt, "close", kept.append)  # keep the figure to read it
    cost_gap_figure(rows, tmp_path / "cost_gap.png")
    assert (tmp_path / "cost_gap.png").stat().st_size > 10_000
    left, right = kept[0].axes  # type: ignore[attr-defined]
    assert left.get_ylabel() == "above the optimum (%)"
    assert right.get_ylabel() == "above the best lower bound (%, log scale)"
    assert right.get_yscale() == "symlog"
    legend = [t.get_text() for t in left.get_legend().get_texts()]
    assert legend == ["greedy index (Blackwell): 1 instances", "ours, anytime (10 s): 1 instances"]
    assert [t.get_text() for t in right.get_legend().get_texts()][
        1
    ] == "ours, anytime (10 s): 1 instances"
    assert [c.get_offsets()[:, 1].tolist() for c in right.collections] == [[], [1500.0]]
    monkeypatch.undo()
    plt.close("all")
