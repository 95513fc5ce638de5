"""Drawing a conditional plan as a tree (matplotlib, imported lazily).

Each box is a run of actions; the observation that selects a branch is written
on the branch, right above the box it leads to, as in the paper's printed
plans; leaves end in ``:success`` or ``:fail``.

* **Shared sub-plans are drawn once.** A plan is a tree, but identical
  sub-plans recur (the planner memoizes beliefs, and two orders of the same
  readings reach the same belief): a sub-plan that branches is drawn once,
  below the deepest branch that leads to it, and every other branch into it
  is a dashed arrow to that copy. Leaves are drawn wherever they occur.
* **Leaf colours follow the outcome** that the plan's success probability
  counts: a ``:success`` leaf decided the anchor; a ``:fail`` leaf whose last
  action decides ``f`` (``(anchor g1 f)``: the recovery established that no
  object fits) is a decision too, and a success when it is right, so it is
  green as well, in another shade; any other ``:fail`` leaf gave up (failure
  cost, chance constraint) and is red.
* **A tidy layout.** Boxes of one depth share a row; each sub-tree is pushed
  right of its left siblings only as far as its widest row needs (Reingold and
  Tilford's contours, with the real sizes of the boxes and branch labels), and
  a branch that goes on while its siblings end stays straight below its
  parent, so the paper's long "look, anchor or go on" chains stay narrow.
  Branches are drawn as an elbow: down from the parent, along a bar, down
  through the label to the child, so 3-way and wider splits keep their labels
  apart.
* **A bounded size.** In a figure of its own the tree is drawn at ``fontsize``
  when it fits ``max_size``, else with every size shrunk to fit (the text no
  smaller than :data:`MIN_FONTSIZE`; a plan too big for that grows the figure
  instead). In a given ``ax`` it is shrunk to fit the axes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from planning.plan import ConditionalPlan
from planning.problem import BUILTIN_CONSTANTS

__all__ = ["LEAF_KINDS", "MIN_FONTSIZE", "leaf_kind", "plot_plan"]

MIN_FONTSIZE = 4.0
"""The smallest text :func:`plot_plan` shrinks to in a figure of its own (points)."""

NO_OBJECT = BUILTIN_CONSTANTS[1]
"""``f``: a decision on it means "no object fits" (:data:`planning.problem.BUILTIN_CONSTANTS`)."""

STEP = "step"
LEAF_KINDS = ("success", "no-object", "gave-up")
"""What a leaf did (:func:`leaf_kind`), in the order of the legend."""

_FACE = {
    STEP: "#eef2fa",
    "success": "#c8ebc8",
    "no-object": "#e3f1bd",
    "gave-up": "#f6cccc",
}
_LEGEND = {
    STEP: "actions, then a branch on what they observe",
    "success": ":success: decided, an anchor",
    "no-object": "(... f) :fail: decided, no object fits (a success when right)",
    "gave-up": ":fail: gave up (a failure)",
}
_LEGEND_SHARED = "a branch into a sub-plan drawn once, elsewhere"
_EDGE_COLOR = "0.45"
_LABEL_COLOR = "tab:blue"
_PAD = 0.3  # box padding, in units of the font size (matplotlib's bbox ``pad``)
_GAP_X, _GAP_LABEL = 1.4, 0.8  # horizontal gaps between boxes / labels (font sizes)
_STEM, _BUS_TO_LABEL, _LABEL_TO_BOX = 0.8, 0.5, 0.5  # vertical gaps (font sizes)
_MARGIN = 0.5  # around the tree (font sizes)
_LABEL_SCALE = 0.95  # label text size relative to the boxes'


def leaf_kind(leaf: ConditionalPlan) -> str:
    """What a leaf did: ``"success"``, ``"no-object"`` or ``"gave-up"`` (:data:`LEAF_KINDS`).

    A ``:fail`` leaf whose last action's last argument is ``f`` decided "no
    object fits" (the shipped domain's ``(anchor g1 f)``, ``:fail-when (= ?x f)``);
    the plan's success probability counts it as a success when it is right.
    Any other ``:fail`` leaf closed its branch without a decision.

    Raises
    ------
    ValueError
        For a plan that branches.
    """
    if not leaf.is_leaf:
        raise ValueError("leaf_kind takes a leaf (a plan without branches)")
    if leaf.outcome == "success":
        return "success"
    last = leaf.actions[-1] if leaf.actions else ()
    return "no-object" if len(last) >= 2 and last[-1] == NO_OBJECT else "gave-up"


@dataclass
class _Box:
    """One drawn box: a leaf, or a sub-plan that branches (drawn once however often it recurs)."""

    text: str
    kind: str
    level: int = 0
    edges: list[_Edge] = field(default_factory=list)
    w: float = 0.0
    h: float = 0.0
    x: float = 0.0  # centre (layout points; the layout's unit is a point at ``fontsize``)
    top: float = 0.0


@dataclass
class _Edge:
    """A branch: its label and the box it leads to (``tree``: drawn below it; else dashed)."""

    label: str
    target: int
    tree: bool
    w: float = 0.0
    h: float = 0.0
    x: float = 0.0  # the label's centre (a tree branch's is its target's)


def _box_text(p: ConditionalPlan) -> str:
    lines = ["(" + " ".join(a) + ")" for a in p.actions]
    if p.is_leaf:
        lines.append(f":{p.outcome}")
    return "\n".join(lines) or "(start)"


def _graph(plan: ConditionalPlan) -> list[_Box]:
    """The boxes to draw (root first), with levels and tree/dashed branches.

    Sub-plans that branch are identified by value; each is drawn once, at one
    more than the deepest level of the boxes that lead to it (longest path), and
    the first of those boxes in the plan's order holds it in the tree.
    Iterative throughout: plans may be hundreds of branches deep.
    """
    # structural ids, bottom up (children before parents); by object first, a cheap memo
    sid_of_obj: dict[int, int] = {}
    sid_of_key: dict[tuple[object, ...], int] = {}
    plans: list[ConditionalPlan] = []
    kids: list[list[int]] = []
    todo: list[tuple[ConditionalPlan, bool]] = [(plan, False)]
    while todo:
        p, expanded = todo.pop()
        if id(p) in sid_of_obj:
            continue
        if not expanded and p.branches:
            todo.append((p, True))
            todo.extend((b.plan, False) for b in reversed(p.branches))
            continue
        ch = [sid_of_obj[id(b.plan)] for b in p.branches]
        key = (
            p.actions,
            p.outcome,
            tuple((b.observations, c) for b, c in zip(p.branches, ch, strict=True)),
        )
        sid = sid_of_key.setdefault(key, len(plans))
        if sid == len(plans):
            plans.append(p)
            kids.append(ch)
        sid_of_obj[id(p)] = sid
    root = sid_of_obj[id(plan)]
    # pre-order over the inner sub-plans (each once), then their levels by longest path
    order: list[int] = []
    seen = {root}
    stack = [root]
    while stack:
        s = stack.pop()
        order.append(s)
        for c in reversed(kids[s]):
            if kids[c] and c not in seen:
                seen.add(c)
                stack.append(c)
    level = dict.fromkeys(order, 0)
    for s in _topological(root, kids):
        for c in kids[s]:
            if kids[c]:
                level[c] = max(level[c], level[s] + 1)
    holder: dict[int, tuple[int, int]] = {}  # inner sub-plan -> (parent, branch) holding it
    for s in order:
        for i, c in enumerate(kids[s]):
            if kids[c] and c not in holder and level[c] == level[s] + 1:
                holder[c] = (s, i)
    boxes: list[_Box] = []
    box_of: dict[int, int] = {}
    for s in order:
        box_of[s] = len(boxes)
        boxes.append(_Box(_box_text(plans[s]), STEP, level[s]))
    if not plans[root].branches:  # a plan that is one leaf
        return [_Box(_box_text(plan), leaf_kind(plan), 0)]
    for s in order:
        parent = boxes[box_of[s]]
        for i, (b, c) in enumerate(zip(plans[s].branches, kids[s], strict=True)):
            label = "\n".join(map(str, b.observations))
            if not kids[c]:
                boxes.append(_Box(_box_text(plans[c]), leaf_kind(plans[c]), parent.level + 1))
                parent.edges.append(_Edge(label, len(boxes) - 1, True))
            else:
                parent.edges.append(_Edge(label, box_of[c], holder[c] == (s, i)))
    return boxes


def _topological(root: int, kids: list[list[int]]) -> list[int]:
    """The inner sub-plans reachable from ``root``, parents before children."""
    post: list[int] = []
    seen = {root}
    stack: list[tuple[int, int]] = [(root, 0)]
    while stack:
        s, i = stack.pop()
        if i < len(kids[s]):
            stack.append((s, i + 1))
            c = kids[s][i]
            if kids[c] and c not in seen:
                seen.add(c)
                stack.append((c, 0))
        else:
            post.append(s)
    return post[::-1]


def _measure(boxes: list[_Box], fontsize: float, dpi: float) -> None:
    """Every box's and label's size in points, padding included, from matplotlib's own layout.

    Measured at the resolution drawn: small text is hinted to whole pixels, so
    its size is not in proportion to the font size.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(dpi=dpi)
    renderer = FigureCanvasAgg(fig).get_renderer()  # type: ignore[no-untyped-call]
    pt = 72 / dpi
    cache: dict[tuple[str, float], tuple[float, float]] = {}
    t = fig.text(0, 0, "", family="monospace", linespacing=1.15)

    def size(text: str, fs: float) -> tuple[float, float]:
        if (text, fs) not in cache:
            t.set_text(text)
            t.set_fontsize(fs)
            e = t.get_window_extent(renderer)
            cache[text, fs] = (e.width * pt + 2 * _PAD * fs, e.height * pt + 2 * _PAD * fs)
        return cache[text, fs]

    for b in boxes:
        b.w, b.h = size(b.text, fontsize)
        for e in b.edges:
            e.w, e.h = size(e.label, fontsize * _LABEL_SCALE)


Contour = list[list[float]]
"""Per band from a box down (its row, its branches' labels, their row...): [left, right]."""


def _merge(a: Contour, b: Contour, gaps: list[float]) -> float:
    """The least shift of ``b`` that keeps it right of ``a`` in every band they share."""
    return max(
        (ab[1] + gaps[i] - bb[0] for i, (ab, bb) in enumerate(zip(a, b, strict=False))),
        default=0.0,
    )


def _layout(boxes: list[_Box], fontsize: float) -> tuple[float, float, float, float]:
    """Place every box and label (layout points); returns the extent ``(x0, x1, y0, y1)``.

    Bands alternate: a row of boxes, then the row of the labels of the branches
    below it. The contours of the children of a box are merged left to right;
    the box sits above its one child that branches on when all its other
    branches end (leaves, or dashed branches), else centred over its children.

    Written here: no installed library lays out trees (networkx and graphviz
    are not dependencies, and graphviz needs a system package); igraph's
    Reingold-Tilford layout (``layout_as_tree``) places points one unit apart,
    not boxes of measured sizes, and knows nothing of the branch labels.
    """
    gap_x, gap_label = _GAP_X * fontsize, _GAP_LABEL * fontsize
    offset: dict[int, float] = {}  # tree child box -> its x relative to its parent's
    label_offset: dict[tuple[int, int], float] = {}  # (box, edge) -> label x relative to box
    contour: dict[int, Contour] = {}
    for i in _postorder(boxes):
        b = boxes[i]
        own: list[list[float]] = [[-b.w / 2, b.w / 2]]
        if not b.edges:
            contour[i] = own
            continue
        acc: Contour = []
        xs: list[float] = []
        for e in b.edges:
            sub = [[-e.w / 2, e.w / 2]] + (contour.pop(e.target) if e.tree else [])
            gaps = [gap_label if k % 2 == 0 else gap_x for k in range(len(sub))]
            dx = _merge(acc, sub, gaps) if acc else 0.0
            xs.append(dx)
            for k, (lo, hi) in enumerate(sub):
                if k < len(acc):
                    acc[k] = [min(acc[k][0], lo + dx), max(acc[k][1], hi + dx)]
                else:
                    acc.append([lo + dx, hi + dx])
        going_on = [
            k for k, e in enumerate(b.edges) if e.tree and boxes[e.target].edges
        ]  # branches that branch again
        px = xs[going_on[0]] if len(going_on) == 1 else (xs[0] + xs[-1]) / 2
        for k, e in enumerate(b.edges):
            label_offset[i, k] = xs[k] - px
            if e.tree:
                offset[e.target] = xs[k] - px
        contour[i] = own + [[lo - px, hi - px] for lo, hi in acc]
    # absolute x, top down; then the rows' heights give every top
    stack = [0]
    while stack:
        i = stack.pop()
        b = boxes[i]
        for k, e in enumerate(b.edges):
            e.x = b.x + label_offset[i, k]
            if e.tree:
                boxes[e.target].x = b.x + offset[e.target]
                stack.append(e.target)
    depth = max(b.level for b in boxes) + 1
    row_h = [0.0] * depth
    label_h = [0.0] * depth  # the label row above each row of boxes
    for b in boxes:
        row_h[b.level] = max(row_h[b.level], b.h)
        for e in b.edges:
            label_h[b.level + 1] = max(label_h[b.level + 1], e.h)
    tops = [0.0]
    for lv in range(1, depth):
        above = _STEM + _BUS_TO_LABEL + _LABEL_TO_BOX
        tops.append(tops[-1] - row_h[lv - 1] - label_h[lv] - above * fontsize)
    for b in boxes:
        b.top = tops[b.level]
    m = _MARGIN * fontsize
    x0 = min(
        min(b.x - b.w / 2 for b in boxes),
        min((e.x - e.w / 2 for b in boxes for e in b.edges), default=0.0),
    )
    x1 = max(
        max(b.x + b.w / 2 for b in boxes),
        max((e.x + e.w / 2 for b in boxes for e in b.edges), default=0.0),
    )
    return x0 - m, x1 + m, tops[-1] - row_h[-1] - m, m


def _postorder(boxes: list[_Box]) -> list[int]:
    """The tree's boxes, children before their parent."""
    out: list[int] = []
    stack = [0]
    while stack:
        i = stack.pop()
        out.append(i)
        stack.extend(e.target for e in boxes[i].edges if e.tree)
    return out[::-1]


def _fit(
    boxes: list[_Box], fontsize: float, room: tuple[float, float], floor: float, dpi: float
) -> tuple[float, tuple[float, float, float, float]]:
    """The font size at which the laid-out tree fits ``room`` (points), and its extent.

    At most ``fontsize``, at least ``floor``. Sizes are measured at the size
    drawn (small text does not shrink exactly in proportion), in at most three
    rounds; what is still too big is shrunk as a whole when drawn.
    """
    fs = fontsize
    for _ in range(3):
        _measure(boxes, fs, dpi)
        ext = _layout(boxes, fs)
        shrink = min(room[0] / (ext[1] - ext[0]), room[1] / (ext[3] - ext[2]))
        if shrink >= 1.0 or fs <= floor:
            break
        fs = max(floor, fs * shrink * 0.99)
    return fs, ext


def plot_plan(
    plan: ConditionalPlan,
    ax: Any = None,
    *,
    fontsize: float = 7.0,
    max_size: tuple[float, float] = (24.0, 24.0),
    legend: bool = True,
) -> Any:
    """Draw ``plan`` top-down (see the module text); returns the axes.

    Parameters
    ----------
    plan : ConditionalPlan
        The plan (for example ``PlanResult.plan``).
    ax : matplotlib.axes.Axes, optional
        Where to draw: the tree (and the legend, at the top) is fitted to the
        axes' size at the time of the call. When omitted, a new figure sized
        to the tree: at most ``max_size`` while the text stays at least
        :data:`MIN_FONTSIZE`, with the legend and title above it.
    fontsize : float
        Text size of the boxes, the most it is drawn at (points).
    max_size : (float, float)
        Width and height bound of a figure of its own (inches: 2400 px at
        matplotlib's default 100 dpi).
    legend : bool
        Draw the legend of the box colours (and of dashed branches when there
        are any).

    Raises
    ------
    ValueError
        For a ``fontsize`` or ``max_size`` that is not a positive number.
    """
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D
    from matplotlib.patches import FancyArrowPatch, Patch

    if not fontsize > 0 or len(max_size) != 2 or not all(s > 0 for s in max_size):
        raise ValueError(
            f"plot_plan: fontsize and max_size must be positive, got {fontsize!r}, {max_size!r}"
        )
    boxes = _graph(plan)
    kinds = {b.kind for b in boxes}
    handles: list[Any] = [
        Patch(fc=_FACE[k], ec="0.5", label=_LEGEND[k]) for k in (STEP, *LEAF_KINDS) if k in kinds
    ]
    if any(not e.tree for b in boxes for e in b.edges):
        handles.append(Line2D([], [], color=_EDGE_COLOR, ls="--", lw=0.8, label=_LEGEND_SHARED))
    handles = handles if legend else []
    legend_fs = max(fontsize, 6.5)
    own = ax is None
    if own:
        dpi = float(plt.rcParams["figure.dpi"])
        room = (72 * max_size[0], 72 * max_size[1])
        fs, (x0, x1, y0, y1) = _fit(boxes, fontsize, room, min(fontsize, MIN_FONTSIZE), dpi)
        fig = plt.figure(figsize=((x1 - x0) / 72, (y1 - y0) / 72), dpi=dpi)
        ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
        reserved = 0.0
    else:
        fig = ax.figure
        reserved = _legend(ax, handles, legend_fs, inside=True)
        box = ax.get_window_extent()
        room = (box.width * 72 / fig.dpi, box.height * 72 / fig.dpi - reserved)
        fs, (x0, x1, y0, y1) = _fit(boxes, fontsize, room, 0.0, fig.dpi)
    box = ax.get_window_extent()
    aw, ah = box.width * 72 / fig.dpi, box.height * 72 / fig.dpi  # the axes, in points
    # one data unit is one point of the drawing, shrunk only if the tree still does not fit
    scale = min(1.0, aw / (x1 - x0), (ah - reserved) / (y1 - y0))
    cx, top = (x0 + x1) / 2, y1 + reserved / scale  # the tree right below the legend
    ax.set_xlim(cx - aw / scale / 2, cx + aw / scale / 2)
    ax.set_ylim(top - ah / scale, top)
    ax.axis("off")
    lines, dashed = [], []
    for b in boxes:
        bus = b.top - b.h - _STEM * fs
        if b.edges:
            lines.append([(b.x, b.top - b.h), (b.x, bus)])
            xs = [e.x for e in b.edges]
            lines.append([(min(*xs, b.x), bus), (max(*xs, b.x), bus)])
        for e in b.edges:
            c = boxes[e.target]
            if e.tree:
                label_y = c.top + _LABEL_TO_BOX * fs + e.h / 2
                lines.append([(e.x, bus), (e.x, c.top)])
            else:  # dashed, from under the label to the side of the one copy that faces it
                label_y = bus - _BUS_TO_LABEL * fs - e.h / 2
                lines.append([(e.x, bus), (e.x, label_y)])
                side = c.x - c.w / 2 if e.x < c.x else c.x + c.w / 2
                dashed.append(((e.x, label_y - e.h / 2), (side, c.top - c.h / 2)))
            ax.text(
                e.x, label_y, e.label, fontsize=fs * _LABEL_SCALE * scale, family="monospace",
                linespacing=1.15, ha="center", va="center", color=_LABEL_COLOR, zorder=4,
                bbox={"boxstyle": f"square,pad={_PAD}", "fc": "white", "ec": "none"},
            )  # fmt: skip
        ax.text(
            b.x, b.top - b.h / 2, b.text, fontsize=fs * scale, family="monospace",
            linespacing=1.15, ha="center", va="center", multialignment="left", zorder=5,
            bbox={"boxstyle": f"round,pad={_PAD}", "fc": _FACE[b.kind], "ec": "0.5"},
        )  # fmt: skip
    ax.add_collection(LineCollection(lines, colors=_EDGE_COLOR, linewidths=0.8, zorder=1))
    for start, end in dashed:
        ax.add_patch(
            FancyArrowPatch(
                start, end, arrowstyle="-|>", mutation_scale=8 * scale, lw=0.8, ls="--",
                color=_EDGE_COLOR, connectionstyle="arc3,rad=0.15", zorder=2,
            )
        )  # fmt: skip
    title = ""
    if plan.expected_cost is not None and plan.success_probability is not None:
        title = (
            f"expected cost {plan.expected_cost:.3g}, success probability "
            f"{plan.success_probability:.3g}"
        )
    if own:
        _frame(ax, title, handles, legend_fs)
    elif title:
        ax.set_title(title, fontsize=legend_fs + 1.5)
    return ax


def _legend(ax: Any, handles: list[Any], fontsize: float, inside: bool) -> float:
    """The legend at the top of ``ax`` (``inside``) or above it; returns its height in points."""
    if not handles:
        return 0.0
    fig = ax.figure
    leg = ax.legend(
        handles=handles, loc="upper center" if inside else "lower center",
        bbox_to_anchor=(0.5, 1.0), fontsize=fontsize, frameon=False, borderaxespad=0.2,
    )  # fmt: skip
    return float(leg.get_window_extent(fig.canvas.get_renderer()).height * 72 / fig.dpi)


def _frame(ax: Any, title: str, handles: list[Any], fontsize: float) -> None:
    """The legend and title above the tree's own axes; the figure grows to hold them."""
    fig = ax.figure
    above = _legend(ax, handles, fontsize, inside=False)
    if title:
        ax.set_title(title, fontsize=fontsize + 1.5, pad=above + 2)
    renderer = fig.canvas.get_renderer()
    box = ax.get_window_extent()
    aw, ah = box.width / fig.dpi, box.height / fig.dpi  # inches, kept: the tree's scale
    leg = ax.get_legend()
    parts = [a.get_window_extent(renderer) for a in (leg, ax.title if title else None) if a]
    top = max((p.y1 for p in parts), default=box.y1) - box.y1
    wide = max((p.width for p in parts), default=0.0)
    w = max(aw, wide / fig.dpi + 0.2)
    h = ah + top / fig.dpi + 0.15
    fig.set_size_inches(w, h)
    ax.set_position(((w - aw) / 2 / w, 0.05 / h, aw / w, ah / h))
