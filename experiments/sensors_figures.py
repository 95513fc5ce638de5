"""Pictures of the simulated setups: the paper's four, and the Track setups' tracks.

For each setup (a, b, c1, c2, d) writes ``<family>_seed<seed>_start.png`` (the
first look from ``r1_1``) and ``<family>_seed<seed>_moved.png`` (after moving to
a second place and looking again; for (b) after the bottles were rearranged),
each a map beside the camera view, titled by setup, seed and stage, with the
setup's descriptions below. With ``--tracks`` it also writes ``tracks.png``
(:func:`tracks_figure`): the two Track setups from above, with the percepts of
every look and the Kalman tracks' predictions and gates, static model beside
constant velocity (``docs/figures/tracks.png`` is this picture).

Run: ``python -m experiments.sensors_figures [--out DIR] [--seed N] [--families a b] [--tracks]``.
"""

from __future__ import annotations

import argparse
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from anchoring import AnchorStore, Percept, Status
from anchoring.tracks import gate_threshold
from belief import KalmanTrack, kalman_track_factory
from experiments import cli
from experiments.runner import save_figure
from planning.cli import ExitCode, exit_codes_help
from sensors import Scenario, SensorNoise, make_scenario
from sensors.plotting import plot_map, plot_view
from sensors.scenarios import FAMILIES

MODELS: tuple[Literal["static", "cv"], ...] = ("static", "cv")
"""The Kalman track models the tracks figure compares (:class:`belief.KalmanTrack`)."""


def _time_colors() -> Any:
    """The viridis colours without its lightest yellows (coloured text on white stays readable)."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    return ListedColormap(plt.get_cmap("viridis")(np.linspace(0.0, 0.85, 256)))


SECOND_PLACE = {"a": "r1_2", "b": "r1_3", "c1": "r1_4", "c2": "r1_3", "d": "r1_3"}


def figure_name(family: str, seed: int, stage: str) -> str:
    """The file of one picture, named by its setup, seed and stage: ``c2_seed3_start.png``."""
    return f"{family}_seed{seed}_{stage}.png"


def save_figures(family: str, out: Path, seed: int, noise: SensorNoise | None = None) -> list[Path]:
    """Write the two pictures of one setup; returns their paths (:func:`figure_name`)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    s = make_scenario(family, None, np.random.default_rng(seed), noise)
    paths = []
    out.mkdir(parents=True, exist_ok=True)
    what = "; ".join(f"{t.symbol}: {t.description}" for t in s.targets)
    for stage in ("start", "moved"):
        doing = "first look"
        if stage == "moved":
            if family == "b":
                s.rearrange(np.random.default_rng(seed + 1))
                doing = "bottles rearranged, "
            place = SECOND_PLACE[family]
            s.robot.move_to(place)
            doing = ("" if family != "b" else doing) + f"moved to {place}"
        s.robot.look()
        assert s.robot.last_view is not None
        below = ConstrainedLayoutEngine(rect=(0.0, 0.06, 1.0, 0.94))  # descriptions below
        fig, axs = plt.subplots(1, 2, figsize=(13.0, 6.4), width_ratios=[1.0, 1.15], layout=below)
        fig.suptitle(f"setup {family}, seed {seed}, {stage}: {doing}", fontsize=11)
        fig.text(0.5, 0.005, textwrap.fill(what, 180), ha="center", va="bottom", fontsize=8,
                 color="0.25")  # fmt: skip
        plot_view(s.robot.last_view, ax=axs[1], robot=s.robot)
        plot_map(s.world, s.robot, ax=axs[0], title="map: the robot's path, its camera's view")
        path = out / figure_name(family, seed, stage)
        save_figure(fig, path, dpi=90)
        plt.close(fig)
        paths.append(path)
    return paths


@dataclass
class TrackedLook:
    """One look of a Track setup, and what one store's Track made of it."""

    phase: str
    time: float
    percepts: tuple[Percept, ...]
    objects: tuple[str, ...]
    """The ground-truth object of each percept (for the picture only)."""
    prior: tuple[np.ndarray, np.ndarray] | None
    """The track's predicted position and covariance at the look, before its update."""
    gate: np.ndarray | None
    """The innovation covariance ``S = H P H^T + R`` of the percept nearest the prediction."""
    status: Status | None
    anchored: str | None
    """The ground-truth object the anchor is linked to after the look."""
    posterior: np.ndarray | None


@dataclass
class TrackRun:
    """A Track setup played once, with one store per Kalman model on the same looks."""

    scenario: Scenario
    looks: dict[str, list[TrackedLook]] = field(default_factory=dict)


def track_run(family: str, seed: int) -> TrackRun:
    """Play a Track setup's script once; Find, then Track, with a static and a cv store."""
    s = make_scenario(family, None, np.random.default_rng(seed))
    stores = {m: AnchorStore(track_factory=kalman_track_factory(m)) for m in MODELS}
    run = TrackRun(s, {m: [] for m in MODELS})
    for look in s.looks():
        objects = tuple(s.truth(p.id).name for p in look.percepts)
        for model, store in stores.items():
            prior = gate = None
            if s.symbol in store:
                track = store[s.symbol].track
                assert isinstance(track, KalmanTrack)
                prior = track.predict(look.time)
                gate = _innovation(track, look.percepts, look.time)
                outcome = store.track(s.symbol, look.percepts)
            else:
                outcome = store.find(s.symbol, s.description, look.percepts)
            anchored = post = None
            if outcome.ok and outcome.anchor is not None:
                anchored = s.truth(outcome.anchor.percept.id).name
            if s.symbol in store:
                at = store[s.symbol].position()
                post = None if at is None else at[0]
            run.looks[model].append(
                TrackedLook(
                    look.phase,
                    look.time,
                    look.percepts,
                    objects,
                    prior,
                    gate,
                    outcome.status,
                    anchored,
                    post,
                )
            )
    return run


def _innovation(track: KalmanTrack, percepts: Sequence[Percept], time: float) -> np.ndarray | None:
    """The innovation covariance of the percept nearest the track's prediction (Mahalanobis)."""
    placed = [
        (p.position, p.covariance)
        for p in percepts
        if p.position is not None and p.covariance is not None
    ]
    if not placed:
        return None
    z, r = min(placed, key=lambda zr: track.mahalanobis2(zr[0], zr[1], time))
    return track.innovation(z, r, time)[1]


def gate_ellipse(mean: np.ndarray, cov: np.ndarray, ax: Any, **style: Any) -> Any:
    """Draw the Mahalanobis gate ``(x - mean)^T cov^-1 (x - mean) <= gate_threshold(2)``."""
    from matplotlib.patches import Ellipse

    vals, vecs = np.linalg.eigh(np.asarray(cov, dtype=float)[:2, :2])
    k = float(np.sqrt(gate_threshold(2)))
    angle = float(np.degrees(np.arctan2(vecs[1, 1], vecs[0, 1])))
    width, height = 2 * k * np.sqrt(vals[1]), 2 * k * np.sqrt(vals[0])
    e = Ellipse((float(mean[0]), float(mean[1])), width, height, angle=angle, fill=False, **style)
    ax.add_patch(e)
    return e


def _verdict(look: TrackedLook) -> str:
    if look.status is Status.UPDATED:
        return f"took {look.anchored}"
    return "lost" if look.status is Status.LOST else str(look.status)


def plot_track_run(run: TrackRun, model: str, ax: Any, shown: Sequence[int]) -> Any:
    """One panel: the setup from above, true motion, percepts, track and gates at ``shown`` looks.

    ``shown`` indexes the looks whose prediction and gate are drawn (coloured by
    the time of the look, as the percepts are); a box lists what Track did at
    each of them. Returns ``ax``.
    """
    from matplotlib.patches import Circle

    s = run.scenario
    looks = run.looks[model]
    target = s.target.answer
    plot_map(s.world, ax=ax, declutter=False)  # zoomed in below, the names far apart
    for text in ax.texts:  # names of things outside the zoomed view stay outside
        text.set_clip_on(True)
        text.set_fontsize(7)
    t_end = max(look.time for look in looks)
    cmap = _time_colors()
    if s.family == "moved-cup":
        a, b = np.array(s.info["moved_from"]), np.array(s.info["moved_to"])
        r = s.world.object(str(target)).kind.radius
        ax.add_patch(Circle(tuple(a), r, fill=False, ls="--", color="0.3", zorder=3))
        arrow = {"arrowstyle": "->", "color": "0.2", "lw": 1.4}
        ax.annotate("", xy=tuple(b), xytext=tuple(a), zorder=4, arrowprops=arrow)
        ax.text(a[0] + 0.06, a[1] + 0.06, "cup_1 before the move", fontsize=7, color="0.3")
        keep = [i for i, look in enumerate(looks) if look.phase != "away"]
        centre = np.mean([a, b, s.world.object(str(s.info["distractor"])).xy], axis=0)
        half = 1.0
    else:
        v, p0 = np.array(s.info["velocity"]), np.array(s.info["start"])
        ts = np.array([look.time for look in looks])
        path = p0[None, :] + np.array([0.0, t_end])[:, None] * v[None, :]
        ax.plot(path[:, 0], path[:, 1], "-", color="0.35", lw=1.0, zorder=2)
        at = p0[None, :] + ts[:, None] * v[None, :]
        ax.plot(at[:, 0], at[:, 1], "o", ms=3, mfc="none", color="0.35", zorder=2)
        keep = list(range(len(looks)))
        centre, half = path.mean(axis=0), max(1.2, 0.6 * float(np.ptp(path, axis=0).max()))
    x0, x1, y0, y1 = centre[0] - half, centre[0] + half, centre[1] - half, centre[1] + half
    for i in keep:
        look = looks[i]
        col = cmap(look.time / t_end)
        for p, name in zip(look.percepts, look.objects, strict=True):
            if p.position is None:
                continue
            style = {"marker": "o", "ms": 3.5, "color": col} if name == target else {}
            ax.plot(
                p.position[0],
                p.position[1],
                ls="",
                zorder=7,
                **(style or {"marker": "x", "ms": 4, "color": "0.45"}),
            )
    est = np.array([look.posterior for look in looks if look.posterior is not None])
    if len(est):
        ax.plot(est[:, 0], est[:, 1], "-", color="tab:red", lw=1.0, zorder=8)
    lines = []
    for i in shown:
        look = looks[i]
        if look.prior is None or look.gate is None:
            continue
        col = cmap(look.time / t_end)
        mean = look.prior[0]
        radius = float(np.sqrt(gate_threshold(2) * np.linalg.eigvalsh(look.gate).max()))
        line = f"t = {look.time:.0f} s: {_verdict(look)}"
        if not (x0 <= mean[0] <= x1 and y0 <= mean[1] <= y1):
            line += f"\n  (predicted at ({mean[0]:.1f}, {mean[1]:.1f}), off this view;\n"
            line += f"  gate up to {radius:.0f} m)"
        lines.append((line, col))
        ax.plot(*mean, "+", color="tab:red", ms=9, mew=1.8, zorder=9)
        gate_ellipse(mean, look.gate, ax, color=col, lw=1.6, zorder=9)
    box = {"facecolor": "white", "alpha": 0.8, "edgecolor": "none", "pad": 1}
    y = 0.98
    for line, col in lines:  # what Track did at each drawn gate, in the gate's colour
        ax.text(
            0.02,
            y,
            line,
            transform=ax.transAxes,
            ha="left",
            va="top",
            fontsize=7.5,
            color=col,
            fontweight="bold",
            zorder=11,
            bbox=box,
        )
        y -= 0.055 + 0.04 * line.count("\n")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    tracked = [look for look in looks if look.prior is not None and look.phase != "away"]
    good = sum(look.status is Status.UPDATED and look.anchored == target for look in tracked)
    wrong = sum(look.status is Status.UPDATED and look.anchored != target for look in tracked)
    name = {"static": "static Kalman track", "cv": "constant-velocity Kalman track"}[model]
    where = " at the cups" if s.family == "moved-cup" else ""
    lost = len(tracked) - good - wrong
    ax.set_title(
        f"{s.family}, {name}\nTrack: {good} update{'s' * (good != 1)} on {target}, "
        f"{wrong} on another object, {lost} lost (of {len(tracked)} looks{where})",
        fontsize=9,
    )
    return ax


def tracks_figure(path: Path, seed: int = 1) -> Path:
    """Save ``tracks.png``: the Track setups (rows) with static and cv Kalman tracks (columns).

    Each setup is played once (seed ``seed``) and both stores see the same looks.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    from matplotlib.lines import Line2D

    fig, axs = plt.subplots(2, 2, figsize=(11.5, 11.5), layout="constrained")
    for row, family in enumerate(("moved-cup", "rolling-ball")):
        run = track_run(family, seed)
        looks = run.looks["static"]
        if family == "moved-cup":
            phases = [k.phase for k in looks]
            shown = [len(phases) - 1 - phases[::-1].index("find"), phases.index("back")]
        else:
            shown = list(range(1, len(looks), 3))
        for col, model in enumerate(MODELS):
            plot_track_run(run, model, axs[row, col], shown)
        t_end = max(k.time for k in looks)
        bar = ScalarMappable(Normalize(0.0, t_end), _time_colors())
        fig.colorbar(bar, ax=list(axs[row]), shrink=0.8, label="time of the look (s)")
    handles = [
        Line2D([], [], marker="o", ls="", color="tab:green", ms=4, label="percepts of the target"),
        Line2D([], [], marker="x", ls="", color="0.45", ms=4, label="other percepts"),
        Line2D([], [], color="tab:red", lw=1.0, label="track estimate after each look"),
        Line2D(
            [],
            [],
            marker="+",
            ls="",
            color="tab:red",
            ms=9,
            mew=1.8,
            label="predicted position at a look",
        ),
        Line2D(
            [],
            [],
            color="tab:cyan",
            lw=1.6,
            label="its 99% Mahalanobis gate (colour: time of the look)",
        ),
        Line2D(
            [],
            [],
            color="0.35",
            lw=1.0,
            marker="o",
            mfc="none",
            ms=3,
            label="true motion (ball: its position at each look)",
        ),
    ]
    fig.legend(handles=handles, loc="outside lower center", ncols=3, fontsize=8, frameon=False)
    fig.suptitle(
        "Track with filterpy Kalman tracks. Top: a cup moved 0.4-0.6 m while the robot (at r1_1,"
        " left of the view) looked elsewhere for a minute, a look-alike cup nearby.\nBottom: a"
        " ball rolling at constant velocity, one look a second. Static model (left), constant"
        " velocity (right), on the same looks.",
        fontsize=9.5,
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    save_figure(fig, path, dpi=90)
    plt.close(fig)
    return path


PROG = "python -m experiments.sensors_figures"


def _parser() -> argparse.ArgumentParser:
    p = cli.Parser(
        prog=PROG,
        description="Save pictures of the simulated setups: for each, the first look from r1_1 "
        "and a second look after moving (for b, after the bottles were rearranged), a map "
        "beside the camera view; with --tracks also the Track setups' Kalman tracks.",
        epilog=exit_codes_help(),
    )
    cli.add_out_option(p, Path("results/sensors_figures"))
    p.add_argument(
        "--seed", type=cli.seed, default=3, help="layout seed, a non-negative integer (default 3)"
    )
    p.add_argument(
        "--families",
        nargs="*",
        default=list(FAMILIES),
        choices=FAMILIES,
        metavar="FAMILY",
        help=f"the setups to draw, of {' '.join(FAMILIES)} (default: all; none with --tracks "
        "alone)",
    )
    p.add_argument(
        "--perfect", action="store_true", help="no sensor noise (default: the simulator's noise)"
    )
    p.add_argument(
        "--tracks",
        action="store_true",
        help="also write tracks.png, the Track setups with seed 1 (default: not)",
    )
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Save the pictures of the chosen setups (and the tracks figure with ``--tracks``)."""
    return cli.run_command(PROG, _parser(), argv, _main)


def _main(args: argparse.Namespace) -> int:
    out = cli.writable_dir(args.out)
    noise = SensorNoise.perfect() if args.perfect else None
    paths = [p for fam in args.families for p in save_figures(fam, out, args.seed, noise)]
    if args.tracks:
        paths.append(tracks_figure(out / "tracks.png"))
    print(cli.wrote(out, [p.name for p in paths]))
    return ExitCode.OK


if __name__ == "__main__":
    raise SystemExit(main())
