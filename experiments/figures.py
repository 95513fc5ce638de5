"""Figures of the experiments: Table 1's success and maps, success under faults.

Table 1 (``python -m experiments reproduce``): success per row, and a map of one
trial per setup. Faults (``python -m experiments faults``): success by fault kind
and rate.
"""

from __future__ import annotations

import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from experiments.runner import save_figure
from experiments.table1 import (
    ALL_MODES,
    ID_PERCEPTS,
    ROWS,
    TableRow,
    base_mode,
    mode_label,
    play,
    trial_specs,
)

__all__ = ["faults_figure", "map_figures", "plot_fault_success", "plot_success", "success_figure"]

COLORS = {
    "paper (2005)": "0.6",
    "paper": "tab:orange",
    "probabilistic": "tab:blue",
    "possibilistic": "tab:green",
}


def plot_success(summary: Sequence[Mapping[str, Any]], ax: Any = None) -> Any:
    """Grouped bars: the paper's success, and ours per mode with 95% intervals. Returns ``ax``.

    One bar per mode that has rows in ``summary`` (:data:`experiments.table1.ALL_MODES` order).
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(11, 4.8))
    keys = [r.key for r in ROWS if any(s["row"] == r.key for s in summary)]
    x = np.arange(len(keys))
    modes = [m for m in ALL_MODES if any(s["mode"] == m for s in summary)]
    width = 0.8 / (len(modes) + 1)
    left = x - 0.4 + width / 2  # the bars of a row: the paper's, then one per mode
    paper = [next(s["paper_success"] for s in summary if s["row"] == k) for k in keys]
    ax.bar(left, paper, width, color=COLORS["paper (2005)"], label="paper (Pippi, 2005)")
    for j, mode in enumerate(modes, start=1):
        vals, lo, hi = [], [], []
        for k in keys:
            s = next((s for s in summary if s["row"] == k and s["mode"] == mode), None)
            vals.append(np.nan if s is None else s["success"])
            lo.append(0 if s is None else s["success"] - s["ci_low"])
            hi.append(0 if s is None else s["ci_high"] - s["success"])
        base = base_mode(mode)
        ablation = mode != base  # an ablation: hatched, beside the mode's own bar
        hatch = ("..." if mode.endswith(ID_PERCEPTS) else "///") if ablation else None
        ax.bar(left + j * width, vals, width, yerr=[lo, hi], capsize=2, color=COLORS[base],
               alpha=0.45 if ablation else 1.0, hatch=hatch,
               label=mode_label(mode) if ablation
               else f"simulation, {mode} mode (95% CI)")  # fmt: skip
    labels = [textwrap.fill(next(r.label for r in ROWS if r.key == k), 13) for k in keys]
    ax.set_xticks(x, [f"{k}\n{lab}" for k, lab in zip(keys, labels, strict=True)], fontsize=7)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("correct anchorings")
    rows_of_legend = -(-(len(modes) + 1) // 4)  # the legend's rows above the axes
    ax.set_title(
        "Table 1: success per experiment, paper vs simulation", pad=12 + 12 * rows_of_legend
    )
    ax.legend(
        fontsize=8,
        loc="lower center",
        bbox_to_anchor=(0.5, 1.0),
        ncols=min(len(modes) + 1, 4),
        frameon=False,
    )
    ax.grid(axis="y", alpha=0.3)
    return ax


def success_figure(summary: Sequence[Mapping[str, Any]], path: Path) -> None:
    """Save :func:`plot_success` to ``path``."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(11, 4.8))
    plot_success(summary, ax)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)


def map_figures(
    seed: int, row_keys: Sequence[str], out: Path, mode: str = "probabilistic"
) -> list[Path]:
    """Replay the first trial of one row per setup and save its map with the robot's path."""
    import matplotlib.pyplot as plt

    from sensors.plotting import plot_map

    seen: dict[str, TableRow] = {}
    for r in ROWS:
        if r.key in row_keys and r.family not in seen:
            seen[r.family] = r
    paths = []
    for family, row in seen.items():
        spec = next(s for s in trial_specs(seed, 1, [row], [mode]))
        result, scenario = play(spec)
        fig, ax = plt.subplots(figsize=(6.5, 5.5))
        title = (
            f"{row.label} ({mode}): {result['statuses']}, anchored {result['anchored']} "
            f"(truth {result['truth']}), {result['actions']} actions"
        )
        plot_map(scenario.world, scenario.robot, ax, title=title)
        ax.title.set_fontsize(8)
        fig.tight_layout()
        path = out / f"map_{family}.png"
        save_figure(fig, path, dpi=100)
        plt.close(fig)
        paths.append(path)
    return paths


_MARKERS = "osD^v<>pPXh*"
_STYLES = ("-", "--", ":")


def plot_fault_success(
    summary: Sequence[Mapping[str, Any]], mode: str = "probabilistic", ax: Any = None
) -> Any:
    """Success (correct anchorings over all) by fault rate, one line per fault kind. Returns ``ax``.

    ``summary`` is :func:`experiments.faults.summarize`'s. Only the rows of ``mode``
    are drawn. Each kind's line starts at rate 0 from the fault-free baseline
    ``none`` (the same trials: a rate-0 fault injects nothing, and the layouts and
    the robot's noise are shared by every kind and rate), also drawn as a dashed
    grey line across the panel. Kinds take the ten colours of ``tab10`` in order,
    then the same colours with another line style, each with its own marker.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(6.5, 4.8))
    rows = [s for s in summary if s["mode"] == mode]
    base = next((s for s in rows if s["kind"] == "none"), None)
    base_rate = None if base is None else int(base["correct"]) / max(int(base["anchors"]), 1)
    if base_rate is not None:
        ax.axhline(base_rate, color="0.45", ls=(0, (4, 3)), lw=1.2, label="no fault (baseline)")
    kinds = [k for k in dict.fromkeys(s["kind"] for s in rows) if k != "none"]
    colors = plt.get_cmap("tab10")
    rates: set[float] = set()
    for i, kind in enumerate(kinds):
        sel = sorted((s for s in rows if s["kind"] == kind), key=lambda s: float(s["rate"]))
        xs = [float(s["rate"]) for s in sel]
        ys = [int(s["correct"]) / max(int(s["anchors"]), 1) for s in sel]
        rates.update(xs)
        if base_rate is not None:
            xs, ys = [0.0, *xs], [base_rate, *ys]
        ax.plot(xs, ys, marker=_MARKERS[i % len(_MARKERS)], ms=5, lw=1.5, color=colors(i % 10),
                ls=_STYLES[i // 10 % len(_STYLES)], label=kind)  # fmt: skip
    trials = sorted({int(s["trials"]) for s in rows if s["kind"] != "none"})
    ticks = sorted({0.0, *rates})
    ax.set_xticks(ticks, [f"{r:g}" for r in ticks])
    ax.set_xlabel("fault rate (probability per opportunity)")
    ax.set_ylabel("correct anchorings")
    ax.set_ylim(-0.02, 1.04)
    ax.set_xlim(-0.01, max(rates, default=1.0) * 1.04)
    shown = f"{trials[0]}" if len(trials) == 1 else f"{trials[0]}-{trials[-1]}"
    ax.set_title(f"{mode} mode ({shown} trials per kind and rate)" if trials else mode, fontsize=9)
    ax.grid(alpha=0.3)
    return ax


def faults_figure(summary: Sequence[Mapping[str, Any]], path: Path) -> None:
    """Save :func:`plot_fault_success` for each mode of ``summary``, side by side, to ``path``."""
    import matplotlib.pyplot as plt

    modes = list(dict.fromkeys(str(s["mode"]) for s in summary))
    width = 4.8 * len(modes) + 1.9
    fig, axes = plt.subplots(1, len(modes), figsize=(width, 4.6), sharey=True, squeeze=False)
    for ax, mode in zip(axes[0], modes, strict=True):
        plot_fault_success(summary, mode, ax)
    for ax in axes[0][1:]:
        ax.set_ylabel("")
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.suptitle("Recovery under faults: success by fault kind and rate", fontsize=11)
    fig.tight_layout(rect=(0, 0, 1 - 1.8 / width, 1))
    fig.legend(handles, labels, loc="center left", bbox_to_anchor=(1 - 1.8 / width, 0.5),
               fontsize=8, frameon=False)  # fmt: skip
    save_figure(fig, path, dpi=110)
    plt.close(fig)
