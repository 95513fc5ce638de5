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

from experiments.runner import CLEAN_FAILURE, CORRECT, HANG, INTERNAL_ERROR, WRONG, save_figure
from experiments.table1 import (
    ALL_MODES,
    COUNT_COLUMNS,
    ID_PERCEPTS,
    ROWS,
    TableRow,
    base_mode,
    mode_label,
    play,
    trial_specs,
)

__all__ = [
    "OUTCOME_COLORS",
    "PAPER_LABEL",
    "faults_figure",
    "faults_outcomes_figure",
    "map_figures",
    "map_name",
    "plot_fault_outcomes",
    "plot_fault_success",
    "plot_success",
    "success_figure",
]

COLORS = {
    "paper (2005)": "0.6",
    "paper": "tab:orange",
    "probabilistic": "tab:blue",
    "possibilistic": "tab:green",
}


PAPER_LABEL = "paper (Broxvall et al., 2005)"
"""The legend's words for the paper's own numbers (its Table 1; Pippi is the paper's robot)."""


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
    ax.bar(left, paper, width, color=COLORS["paper (2005)"], label=PAPER_LABEL)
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
    ax.set_ylabel("share of the anchorings that were correct")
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


def map_name(spec: Any) -> str:
    """The file of one trial's map, named by its row, repetition, mode and seed.

    ``map_d_0000_probabilistic_seed2005.png`` for the trial ``d/0000/probabilistic``.
    """
    return f"map_{spec.trial_id.replace('/', '_')}_seed{spec.seed}.png"


def map_figures(
    seed: int, row_keys: Sequence[str], out: Path, mode: str = "probabilistic"
) -> list[Path]:
    """Replay the first trial of one row per setup and save its map with the robot's path.

    Each file is named by its trial (:func:`map_name`); the title names the row,
    the trial and the seed, and what each anchoring did against the truth.
    """
    import matplotlib.pyplot as plt

    from sensors.plotting import plot_map

    seen: dict[str, TableRow] = {}
    for r in ROWS:
        if r.key in row_keys and r.family not in seen:
            seen[r.family] = r
    paths = []
    for row in seen.values():
        spec = next(s for s in trial_specs(seed, 1, [row], [mode]))
        result, scenario = play(spec)
        fig, ax = plt.subplots(figsize=(6.5, 6.2), layout="constrained")
        fig.suptitle(
            f"Table 1, {row.key}: {row.label}\ntrial {spec.trial_id}, seed {seed}", fontsize=10
        )
        plot_map(scenario.world, scenario.robot, ax, title=_outcome(result))
        path = out / map_name(spec)
        save_figure(fig, path, dpi=100)
        plt.close(fig)
        paths.append(path)
    return paths


def _outcome(result: Mapping[str, Any]) -> str:
    """Each anchoring of a trial (:func:`experiments.table1.anchoring_records`) and its outcome.

    ``g1: anchored can_1, correct``, or with the right object when it was not:
    ``g1: not-found, wrong (truth can_2)``; then the actions taken.
    """
    parts = []
    for a in result["anchorings"]:
        did = f"anchored {a['anchored']}" if a["status"] == "anchored" else a["status"]
        truth = "" if a["outcome"] == CORRECT else f" (truth {_none(a['truth'])})"
        parts.append(f"{a['symbol']}: {did}, {a['outcome']}{truth}")
    return f"{'; '.join(parts)}; {result['actions']} actions"


def _none(obj: str) -> str:
    return "no object" if obj == "f" else obj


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


OUTCOME_COLORS = {
    CORRECT: "#4daf4a",
    WRONG: "#e41a1c",
    CLEAN_FAILURE: "#a6bddb",
    INTERNAL_ERROR: "#6a3d9a",
    HANG: "#ff7f00",
}
"""The colour of each outcome class of an anchoring (:data:`experiments.runner.OUTCOMES`)."""


def plot_fault_outcomes(
    summary: Sequence[Mapping[str, Any]], mode: str = "probabilistic", ax: Any = None
) -> Any:
    """The faults table as stacked bars: what became of the anchorings, by fault kind and rate.

    ``summary`` is :func:`experiments.faults.summarize`'s (or its ``summary.csv``
    read back). One horizontal bar per kind and rate of ``mode``, the kinds in
    the table's order from the top, the rates of a kind from lowest to highest;
    each bar is the share of the anchorings that were correct, wrong, clean
    failures, internal errors and hangs (:data:`OUTCOME_COLORS`), adding up to 1.
    The title counts the internal errors and hangs, which must be none.
    Returns ``ax``.
    """
    import matplotlib.pyplot as plt
    from matplotlib.transforms import blended_transform_factory

    rows = [s for s in summary if s["mode"] == mode]
    kinds = list(dict.fromkeys(str(s["kind"]) for s in rows))
    if ax is None:
        _, ax = plt.subplots(figsize=(6.5, 0.6 + 0.17 * len(rows)), layout="constrained")
    y, ys, labels, centres = 0.0, [], [], []
    for kind in kinds:
        sel = sorted((s for s in rows if s["kind"] == kind), key=lambda s: float(s["rate"]))
        first = y
        for s in sel:
            a = max(int(s["anchors"]), 1)
            left = 0.0
            for outcome, column in COUNT_COLUMNS.items():
                share = int(s[column]) / a
                ax.barh(-y, share, left=left, height=0.8, color=OUTCOME_COLORS[outcome], lw=0)
                left += share
            ys.append(-y)
            labels.append(f"{float(s['rate']):g}")
            y += 1.0
        centres.append((kind, -(first + y - 1.0) / 2))
        y += 0.6  # a gap between kinds
    ax.set_yticks(ys, labels, fontsize=6.5)
    to_axes = blended_transform_factory(ax.transAxes, ax.transData)
    for kind, c in centres:  # the kinds left of their rates
        ax.text(-0.07, c, kind, transform=to_axes, ha="right", va="center", fontsize=8)
    ax.set_xlim(0.0, 1.0)
    ax.set_ylim(-y + 0.4, 0.8)
    ax.set_xlabel("share of the anchorings")
    ax.grid(axis="x", alpha=0.3)
    bad = {o: sum(int(s[COUNT_COLUMNS[o]]) for s in rows) for o in (INTERNAL_ERROR, HANG)}
    anchors = sum(int(s["anchors"]) for s in rows)
    ax.set_title(
        f"{mode} mode: {anchors} anchorings, {bad[INTERNAL_ERROR]} internal errors, "
        f"{bad[HANG]} hangs",
        fontsize=9,
    )
    return ax


def faults_outcomes_figure(summary: Sequence[Mapping[str, Any]], path: Path) -> None:
    """Save :func:`plot_fault_outcomes` for each mode of ``summary``, side by side, to ``path``."""
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    modes = list(dict.fromkeys(str(s["mode"]) for s in summary))
    bars = max(sum(s["mode"] == m for s in summary) for m in modes)
    fig, axes = plt.subplots(
        1, len(modes), figsize=(5.2 * len(modes) + 1.2, 1.4 + 0.17 * bars), sharey=True,
        squeeze=False, layout="constrained",
    )  # fmt: skip
    for ax, mode in zip(axes[0], modes, strict=True):
        plot_fault_outcomes(summary, mode, ax)
    for ax in axes[0][1:]:
        for text in list(ax.texts):  # the kinds once, left of the first panel
            text.remove()
    handles = [Patch(color=c, label=o.replace("-", " ")) for o, c in OUTCOME_COLORS.items()]
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize=8,
               frameon=False)  # fmt: skip
    fig.suptitle(
        "Recovery under faults: what became of the anchorings, by fault kind and rate "
        "(rate 0: no fault)",
        fontsize=11,
    )
    save_figure(fig, path, dpi=110)
    plt.close(fig)
