"""Drawing a conditional plan as a tree (matplotlib, imported lazily).

Each box is a run of actions; each edge is labelled with the observation that
selects the branch, as in the paper's printed plans; leaves say ``:success``
or ``:fail``.
"""

from __future__ import annotations

from typing import Any

from planning.plan import ConditionalPlan

__all__ = ["plot_plan"]


def _leaves(plan: ConditionalPlan) -> int:
    return 1 if plan.is_leaf else sum(_leaves(b.plan) for b in plan.branches)


def plot_plan(plan: ConditionalPlan, ax: Any = None, *, fontsize: float = 7.0) -> Any:
    """Draw ``plan`` top-down; returns the axes.

    Parameters
    ----------
    plan : ConditionalPlan
        The plan (for example ``PlanResult.plan``).
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure sized to the tree when omitted.
    fontsize : float
        Text size of the boxes and labels.
    """
    import matplotlib.pyplot as plt

    width, depth = _leaves(plan), _depth(plan)
    if ax is None:
        _, ax = plt.subplots(figsize=(max(4.0, 2.3 * width), max(2.5, 1.3 * depth)))

    def draw(node: ConditionalPlan, x0: float, level: int) -> tuple[float, float]:
        span = _leaves(node)
        x = x0 + span / 2.0
        y = -level
        text = "\n".join("(" + " ".join(a) + ")" for a in node.actions)
        if node.is_leaf:
            text += f"\n:{node.outcome}"
        color = {"success": "#d8f0d8", "fail": "#f6d6d6"}.get(node.outcome or "", "#eef2fa")
        box = {"boxstyle": "round", "fc": color, "ec": "0.5"}
        ax.text(x, y, text or "(start)", ha="center", va="center", fontsize=fontsize,
                family="monospace", bbox=box)  # fmt: skip
        cursor = x0
        for b in node.branches:
            cx, cy = draw(b.plan, cursor, level + 1)
            ax.annotate(
                "", (cx, cy + 0.32), (x, y - 0.32), arrowprops={"arrowstyle": "->", "color": "0.4"}
            )
            label = " ".join(map(str, b.observations))
            ax.text((x + cx) / 2, (y + cy) / 2, label, fontsize=fontsize - 1,
                    ha="center", va="center", color="tab:blue",
                    bbox={"fc": "white", "ec": "none", "alpha": 0.8})  # fmt: skip
            cursor += _leaves(b.plan)
        return x, y

    draw(plan, 0.0, 0)
    ax.set_xlim(-0.1, width + 0.1)
    ax.set_ylim(-depth + 0.4, 0.6)
    ax.axis("off")
    if plan.expected_cost is not None:
        ax.set_title(
            f"expected cost {plan.expected_cost:.3g}, success probability "
            f"{plan.success_probability:.3g}",
            fontsize=fontsize + 2,
        )
    return ax


def _depth(plan: ConditionalPlan) -> int:
    return 1 + max((_depth(b.plan) for b in plan.branches), default=0)
