"""plot_plan's geometry: no two boxes or labels overlap, all text inside the figure, a bounded size.

The plans: the paper's example, a 3-way split (case 1, the ball behind one of
two cans) and a 5-way one, a 33-leaf plan (4 candidates x 8 places), a noisy
plan with shared sub-plans and give-ups, and one hundreds of branches deep.
"""

from __future__ import annotations

from collections import Counter

import matplotlib
import numpy as np
import pytest

from belief.observation import Observation
from experiments.bench.instances import case1_search_text, mark_search_text, noisy_camera, problem
from planning.plan import Branch, ConditionalPlan
from planning.plan_text import parse_plan
from planning.plotting import LEAF_KINDS, MIN_FONTSIZE, _graph, _layout, leaf_kind, plot_plan
from planning.recovery.domain import anchoring_domain
from planning.search import plan

from .conftest import PAPER_PLAN

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.colors import to_hex

GREEN, NO_OBJECT, RED, STEP = "#c8ebc8", "#e3f1bd", "#f6cccc", "#eef2fa"


def _planned(text: str, **options: object) -> ConditionalPlan:
    d = anchoring_domain()
    return plan(d, problem(text, d), **options).plan  # type: ignore[arg-type]


@pytest.fixture(scope="module")
def plans(domain, mark_problem) -> dict[str, ConditionalPlan]:
    noisy = {"noise": noisy_camera(0.1, 0.05), "confidence": 0.9, "failure_cost": 100.0}
    five = "((look-at pi1) (cond " + " ".join(
        f"((color! pi1 = {c}) (anchor g1 pi1-{c}-with-a-long-name) :success)"
        for c in ("red", "green", "blue", "yellow", "white")
    ) + "))"  # fmt: skip
    return {
        "paper": plan(domain, mark_problem).plan,
        "3-way": _planned(case1_search_text(3)),
        "5-way": parse_plan(five),
        "33 leaves": _planned(mark_search_text(4, 8)),
        "shared": _planned(mark_search_text(1, 3), **noisy),
    }


def _geometry(ax) -> tuple[np.ndarray, list[str]]:
    """Each box's and label's drawn extent (display pixels), and the texts outside the figure."""
    fig = ax.figure
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    ext = np.array([t.get_bbox_patch().get_window_extent(r).extents for t in ax.texts])
    fx0, fy0, fx1, fy1 = fig.bbox.extents
    texts = [*ax.texts, ax.title, *(ax.get_legend().get_texts() if ax.get_legend() else [])]
    outside = []
    for t in texts:
        if not t.get_text():
            continue
        e = t.get_window_extent(r)
        if t in ax.texts:  # the box around the text
            e = t.get_bbox_patch().get_window_extent(r)
        if e.x0 < fx0 - 0.5 or e.y0 < fy0 - 0.5 or e.x1 > fx1 + 0.5 or e.y1 > fy1 + 0.5:
            outside.append(t.get_text())
    return ext, outside


def _overlaps(ax, ext: np.ndarray) -> list[tuple[str, str]]:
    x0, y0, x1, y1 = ext.T
    wide = np.minimum(x1[:, None], x1[None]) - np.maximum(x0[:, None], x0[None])
    high = np.minimum(y1[:, None], y1[None]) - np.maximum(y0[:, None], y0[None])
    hit = np.triu((wide > 0) & (high > 0), k=1)
    return [
        (ax.texts[i].get_text(), ax.texts[j].get_text())
        for i, j in zip(*np.nonzero(hit), strict=True)
    ]


def _faces(ax) -> Counter[str]:
    return Counter(to_hex(t.get_bbox_patch().get_facecolor()) for t in ax.texts)


@pytest.mark.parametrize("name", ["paper", "3-way", "5-way", "33 leaves", "shared"])
def test_no_overlaps_all_text_inside_bounded_size(plans, name: str) -> None:
    p = plans[name]
    ax = plot_plan(p)
    fig = ax.figure
    ext, outside = _geometry(ax)
    assert _overlaps(ax, ext) == []
    assert outside == []
    w, h = fig.get_size_inches() * fig.dpi
    assert w <= 2400 and h <= 2400
    # every leaf and every distinct sub-plan that branches is one box; a label per branch
    inner = {s for s in p.subplans() if not s.is_leaf}
    leaves = sum(len([b for b in s.branches if b.plan.is_leaf]) for s in inner) or 1
    branches = sum(len(s.branches) for s in inner)
    assert len(ax.texts) == len(inner) + leaves + branches
    plt.close(fig)


def test_the_papers_plan(plans) -> None:
    """Four leaves, all decisions: the "no object" leaf is a success, as the title says."""
    ax = plot_plan(plans["paper"])
    assert ax.get_title() == "expected cost 4.5, success probability 1"
    assert _faces(ax) == {STEP: 3, GREEN: 3, NO_OBJECT: 1, "#ffffff": 6}
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert len(labels) == 3 and not any("gave up" in s for s in labels)
    plt.close(ax.figure)


def test_three_way_split_labels_side_by_side(plans) -> None:
    ax = plot_plan(plans["3-way"])
    ext, _ = _geometry(ax)
    first = [i for i, t in enumerate(ax.texts) if t.get_text().startswith("(seen! b1")][:3]
    assert len({round(ext[i, 1], 3) for i in first}) == 1  # the root's 3 labels on one row
    assert _overlaps(ax, ext) == []
    plt.close(ax.figure)


def test_a_33_leaf_plan_fits_under_2400_px(plans) -> None:
    p = plans["33 leaves"]
    assert p.count_leaves() == 33
    ax = plot_plan(p)
    fig = ax.figure
    assert max(fig.get_size_inches() * fig.dpi) <= 2400
    sizes = {t.get_fontsize() for t in ax.texts}
    assert min(sizes) >= MIN_FONTSIZE * 0.95
    plt.close(fig)


def test_shared_sub_plans_drawn_once_with_dashed_branches(plans) -> None:
    p = plans["shared"]
    subs = [s for s in p.subplans() if not s.is_leaf]
    repeats = len(subs) - len(set(subs))
    assert repeats > 0  # the test's premise: the noisy plan reaches some belief twice
    ax = plot_plan(p)
    dashed = [a for a in ax.patches if a.get_linestyle() == "--"]
    assert len(dashed) == repeats
    steps = [t for t in ax.texts if to_hex(t.get_bbox_patch().get_facecolor()) == STEP]
    assert len(steps) == len(set(subs))
    kinds = Counter(leaf_kind(leaf) for _, leaf in p.leaves())
    assert kinds["gave-up"] > 0 and _faces(ax)[RED] > 0
    assert any("drawn once" in t.get_text() for t in ax.get_legend().get_texts())
    plt.close(ax.figure)


def test_into_given_axes(plans) -> None:
    fig, ax = plt.subplots(figsize=(8, 6))
    assert plot_plan(plans["shared"], ax) is ax
    ext, outside = _geometry(ax)
    assert _overlaps(ax, ext) == []
    box = ax.get_window_extent()
    assert (ext[:, 0] >= box.x0 - 0.5).all() and (ext[:, 2] <= box.x1 + 0.5).all()
    assert (ext[:, 1] >= box.y0 - 0.5).all() and (ext[:, 3] <= box.y1 + 0.5).all()
    assert ax.get_legend().get_window_extent().y1 <= box.y1 + 0.5  # legend inside the axes
    assert outside == []
    plt.close(fig)


def test_leaf_kinds() -> None:
    assert leaf_kind(ConditionalPlan((("anchor", "g1", "pi1"),))) == "success"
    assert leaf_kind(ConditionalPlan((("anchor", "g1", "f"),), (), "fail")) == "no-object"
    assert leaf_kind(ConditionalPlan((), (), "fail")) == "gave-up"
    assert leaf_kind(ConditionalPlan((("move", "r2"),), (), "fail")) == "gave-up"
    assert LEAF_KINDS == ("success", "no-object", "gave-up")
    with pytest.raises(ValueError, match="takes a leaf"):
        leaf_kind(parse_plan(PAPER_PLAN))


def test_a_leaf_alone() -> None:
    ax = plot_plan(ConditionalPlan())  # the goal holds already
    assert [t.get_text() for t in ax.texts] == [":success"]
    plt.close(ax.figure)


def test_a_plan_a_thousand_branches_deep_keeps_its_spine_straight() -> None:
    """The walks are iterative (no recursion limit); a chain that goes on stays in one column.

    The layout alone, with every box and label 40 x 10 points: measuring 3000
    texts would take most of a minute.
    """
    deep = ConditionalPlan((("anchor", "g1", "f"),), (), "fail")
    for k in range(1000):  # look at pi_k: a mark anchors it, no mark goes on
        t, f = (Observation.parse(f"(mark! pi{k} = {v})") for v in "tf")
        seen = Branch((t,), ConditionalPlan((("anchor", "g1", f"pi{k}"),)))
        deep = ConditionalPlan((("look-at", f"pi{k}"),), (seen, Branch((f,), deep)))
    boxes = _graph(deep)
    assert len(boxes) == 1000 + 1001
    for b in boxes:
        b.w, b.h = 40.0, 10.0
        for e in b.edges:
            e.w, e.h = 40.0, 10.0
    x0, x1, _, _ = _layout(boxes, 7.0)
    spine = [b.x for b in boxes if b.kind == "step"]
    assert len(set(spine)) == 1 and x1 - x0 < 3 * 40.0 + 6 * 7.0
    assert max(b.level for b in boxes) == 1000


def test_bad_sizes_are_refused(plans) -> None:
    with pytest.raises(ValueError, match="fontsize and max_size must be positive"):
        plot_plan(plans["paper"], fontsize=0)
    with pytest.raises(ValueError, match="fontsize and max_size must be positive"):
        plot_plan(plans["paper"], max_size=(10.0, -1.0))
