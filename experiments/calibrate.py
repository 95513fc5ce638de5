"""Calibrate the camera's sensor model on seeded scenes: ``python -m experiments calibrate``.

The belief's camera numbers (``belief/models/default.sensors``)
are set by hand; this command measures them. It generates ``--scenes`` seeded
scenes of Table 1's setups (``a b c1 c2 d`` in turn, the number of cups or
bottles drawn by the generator), drives the robot to every place of each and
looks once from there, and compares what perception reported with the
simulator's ground truth (the robot's ``last_view``, ``last_detections``, true
pose and world):

* ``presence``: of the objects a look could show (the rule of
  :func:`experiments.witness.shown`: enough pixels, 30% of the silhouette
  unoccluded from the place), the share reported;
* ``mark``: of the reported objects whose mark was really visible
  (:func:`sensors.camera.mark_geometrically_visible`), the share reported with a
  mark (detection); of the others, the share reported with one anyway (false alarm);
* ``shape`` and ``color``: the confusion of the true and the reported values;
* position: the measured range and bearing against the true ones from the
  robot's *true* pose, binned by true range (:data:`BIN_WIDTH`): the rms range
  error and the rms lateral error (range times the bearing error) per bin.

Every probability is add-one (Laplace) smoothed, ``(k + 1) / (n + 2)``, and kept
within [:data:`FLOOR`, 1 - :data:`FLOOR`], so that no likelihood of the belief is
0 or 1. ``--perception`` chooses the robot's perception (``cloud``, the point-cloud
pipeline, or ``ids``, the ground-truth segmentation); ``--fault KIND:RATE``
(repeatable) wraps the robot in a :class:`sensors.faults.FaultyRobot`, as the
fault runs do, to calibrate a robot in, say, a reflective environment: what is
tallied is what the robot (faults included) reported.

``--out`` gets the full sensor model (the hand-set model's observables, with
``mark``, ``presence``, ``shape`` and ``color`` measured), written atomically with
a header that says how it was made and every count; ``--position-out`` a JSON
file with all the tables (counts, confusions, position error by range). The
library ships one (``belief/models/calibrated.sensors``, read by
:meth:`belief.sensor_model.SensorModel.calibrated`), which ``reproduce`` and
``faults`` use by default (``--sensor-model``, see ``docs/sensors.md``).

Exit codes (those of every command, :mod:`planning.cli`): 0 written; 1 the
measurements make no sensor model (an observable without a sample, or a mark
reported as often where none is visible as where one is: the tables are still
written to ``--position-out``, the model is not); 2 usage error. A scene takes
about 0.1 s with ``--perception ids``.
"""

from __future__ import annotations

import argparse
import json
import math
import shlex
import sys
import time
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from experiments import cli
from experiments.runner import atomic_write_text
from planning.cli import ExitCode, FailuresFound, exit_codes_help

if TYPE_CHECKING:
    from belief.sensor_model import Likelihood, SensorModel

__all__ = [
    "BIN_WIDTH",
    "DEFAULT_PERCEPTION",
    "FLOOR",
    "CalibrationError",
    "Tally",
    "calibrate",
    "main",
    "model",
    "tables",
]

PROG = "python -m experiments calibrate"
DEFAULT_PERCEPTION = "cloud"
DEFAULT_SCENES = 400
MAX_SCENES = 100_000
BIN_WIDTH = 0.5
"""Metres of true range per bin of the position table."""

FULL_VIEW = 0.9
"""The position table counts the detections of objects seen whole (at least this share of the
silhouette): the pipeline adds the error of a cut segment itself
(:class:`sensors.pointcloud.PositionModel`), so the table is of whole views only."""
FLOOR = 1e-4
"""No calibrated probability is below this or above ``1 - FLOOR`` (nor 0 or 1)."""
DECIMALS = 4
MEASURED = ("mark", "presence", "shape", "color")
"""The observables the calibration measures; the others are the hand-set model's."""

EXIT_NO_MODEL = ExitCode.FAILURES
"""The measurements make no sensor model (see the module docstring)."""


class CalibrationError(Exception):
    """The measurements make no sensor model (too few samples, or an uninformative report)."""


# --------------------------------------------------------------------- the tally
@dataclass
class Tally:
    """What the looks of a calibration counted (see the module docstring)."""

    scenes: int = 0
    looks: int = 0
    failed_looks: int = 0
    """Looks that raised a :class:`~anchoring.errors.RobotError` (a driver fault)."""
    shown: int = 0
    shown_reported: int = 0
    mark_visible: int = 0
    mark_hits: int = 0
    mark_hidden: int = 0
    mark_false: int = 0
    shape: Counter[tuple[str, str]] = field(default_factory=Counter)
    """(true, reported) -> detections."""
    color: Counter[tuple[str, str]] = field(default_factory=Counter)
    ghosts: int = 0
    """Percepts of no object (the point-cloud pipeline's fragments of walls or furniture)."""
    splits: int = 0
    """Percepts beyond the first of one object in one look (an object cut in two)."""
    position: dict[int, list[tuple[float, float]]] = field(default_factory=dict)
    """Bin (true range // :data:`BIN_WIDTH`) -> (range error, lateral error) per detection."""

    def look(self, robot: Any, percepts: Sequence[Any]) -> None:
        """Count one look: ``robot`` is the simulated robot, ``percepts`` what was reported.

        The percepts are the robot's detections in order (one each, whatever a
        fault changed in them) or none at all (a dropped image).
        """
        from experiments.witness import shown
        from sensors.camera import mark_geometrically_visible
        from sensors.robot import is_no_object

        view, detections = robot.last_view, list(robot.last_detections)
        if percepts and len(percepts) != len(detections):
            raise RuntimeError(
                f"{len(percepts)} percepts for {len(detections)} detections: "
                "the look's percepts are not its detections"
            )
        self.looks += 1
        world, noise = robot.world, robot.noise
        pairs = list(zip(detections, percepts, strict=False))
        reported = {d.name for d, _ in pairs}
        for name in shown(world, view, robot.at, noise) or ():
            self.shown += 1
            self.shown_reported += name in reported
        named: set[str] = set()
        for d, p in pairs:
            if is_no_object(d.name):  # a percept of no object (a fragment of a wall)
                self.ghosts += 1
                continue
            if d.name in named:  # the second part of an object cut in two
                self.splits += 1
                continue
            named.add(d.name)
            obj = world.object(d.name)
            if mark_geometrically_visible(world, view, view.names.index(d.name), noise):
                self.mark_visible += 1
                self.mark_hits += _said(p, "mark") == "t"
            else:
                self.mark_hidden += 1
                self.mark_false += _said(p, "mark") == "t"
            for name, confusion, true in (
                ("shape", self.shape, obj.kind.name),
                ("color", self.color, obj.color),
            ):
                value = _said(p, name)
                if value is not None:
                    confusion[(true, value)] += 1
            error = _position_error(robot, obj, p)
            if error is not None and d.visible_fraction >= FULL_VIEW:
                true_range, errors = error
                self.position.setdefault(int(true_range // BIN_WIDTH), []).append(errors)


def _said(percept: Any, name: str) -> str | None:
    """The value a percept reports for ``name`` (its likeliest), ``None`` if it reports none."""
    values: Mapping[str, float] = percept.properties.get(name) or {}
    return max(values, key=lambda v: values[v]) if values else None


def _position_error(robot: Any, obj: Any, percept: Any) -> tuple[float, tuple[float, float]] | None:
    """The true range, and the (range, lateral) error of what ``percept`` measured.

    The percept's bearing and range (its :attr:`~anchoring.percept.Percept.measurement`),
    or, without one (a fault moved its position), its position seen from the pose the
    robot believed it had; against the object's range and bearing from the true pose.
    """
    m = percept.measurement
    if m is not None:
        rho, beta = float(m.range), float(m.bearing)
    else:
        if percept.position is None or not np.all(np.isfinite(percept.position)):
            return None
        bx, by, bth = robot.believed_pose()
        dx, dy = float(percept.position[0]) - bx, float(percept.position[1]) - by
        rho, beta = math.hypot(dx, dy), math.atan2(dy, dx) - bth
    tx, ty, tth = robot.true_pose()
    dx, dy = float(obj.x) - tx, float(obj.y) - ty
    true_range, true_bearing = math.hypot(dx, dy), math.atan2(dy, dx) - tth
    lateral = true_range * math.remainder(beta - true_bearing, 2.0 * math.pi)
    return true_range, (rho - true_range, lateral)


# --------------------------------------------------------------------- the scenes
def calibrate(
    seed: int,
    scenes: int,
    perception: str = DEFAULT_PERCEPTION,
    faults: Sequence[Any] = (),
    progress: bool = False,
) -> Tally:
    """Look from every place of ``scenes`` seeded scenes and count what was reported.

    Scene ``i`` is setup ``FAMILIES[i % 5]`` drawn from
    ``SeedSequence(seed, spawn_key=(i,))``; its faults (if any) draw from
    ``spawn_key=(i, 2)``, a stream of their own as in the fault runs.
    """
    from tqdm.auto import tqdm

    from anchoring.errors import RobotError
    from sensors.faults import FaultyRobot
    from sensors.robot import PERCEPTIONS
    from sensors.scenarios import FAMILIES, make_scenario

    def scene(i: int) -> Any:
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(i,)))
        return make_scenario(FAMILIES[i % len(FAMILIES)], None, rng)

    if perception not in PERCEPTIONS:
        raise ValueError(f"unknown perception {perception!r}; expected one of {PERCEPTIONS}")
    tally = Tally()
    for i in tqdm(range(scenes), unit="scene", disable=not progress, smoothing=0.05):
        scenario = scene(i)
        robot = scenario.robot
        robot.perception = perception
        driven: Any = robot
        if faults:
            frng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(i, 2)))
            driven = FaultyRobot(robot, faults, frng, world=scenario.world)
        for place in robot.places:
            driven.move_to(place)
            try:
                percepts = driven.look()
            except RobotError:
                tally.failed_looks += 1
                continue
            tally.look(robot, percepts)
        tally.scenes += 1
    return tally


# --------------------------------------------------------------------- the tables
def _rate(k: int, n: int) -> float:
    """``(k + 1) / (n + 2)``, rounded and kept within [FLOOR, 1 - FLOOR]."""
    p = round((k + 1) / (n + 2), DECIMALS)
    return min(max(p, FLOOR), 1.0 - FLOOR)


def _confusion(counts: Counter[tuple[str, str]]) -> dict[str, Any]:
    values = sorted({v for pair in counts for v in pair})
    rows = [[counts[(t, r)] for r in values] for t in values]
    n = sum(counts.values())
    right = sum(counts[(v, v)] for v in values)
    return {"values": values, "counts": rows, "n": n, "right": right}


def tables(tally: Tally) -> dict[str, Any]:
    """Every table of a calibration as plain data (the ``--position-out`` JSON)."""
    position = []
    for b in sorted(tally.position):
        errs = np.array(tally.position[b])
        position.append(
            {
                "range_min": b * BIN_WIDTH,
                "range_max": (b + 1) * BIN_WIDTH,
                "count": len(errs),
                "rms_range": round(float(np.sqrt(np.mean(errs[:, 0] ** 2))), 6),
                "rms_lateral": round(float(np.sqrt(np.mean(errs[:, 1] ** 2))), 6),
                "mean_range": round(float(np.mean(errs[:, 0])), 6),
                "mean_lateral": round(float(np.mean(errs[:, 1])), 6),
            }
        )
    return {
        "scenes": tally.scenes,
        "looks": tally.looks,
        "failed_looks": tally.failed_looks,
        "presence": {
            "shown": tally.shown,
            "reported": tally.shown_reported,
            "detection": _rate(tally.shown_reported, tally.shown),
            "ghosts": tally.ghosts,
            "splits": tally.splits,
        },
        "mark": {
            "visible": tally.mark_visible,
            "reported_visible": tally.mark_hits,
            "hidden": tally.mark_hidden,
            "reported_hidden": tally.mark_false,
            "detection": _rate(tally.mark_hits, tally.mark_visible),
            "false_alarm": _rate(tally.mark_false, tally.mark_hidden),
        },
        "shape": _confusion(tally.shape),
        "color": _confusion(tally.color),
        "position": {
            "bin_width": BIN_WIDTH,
            "frame": "robot, from the true pose",
            "bins": position,
        },
    }


def model(tally: Tally, base: SensorModel | None = None, name: str = "calibrated") -> SensorModel:
    """The sensor model a tally measures, ``base``'s with four observables replaced.

    ``base`` (default: the hand-set model) keeps its other observables; ``mark``,
    ``presence``, ``shape`` and ``color`` get the measured likelihoods.

    ``shape`` and ``color`` are open domains (``anchoring/vocabulary.py``): a
    belief gives them the value ``other``, which a closed ``Confusion`` does not
    hold (its rows are the values seen), so they are an ``Accuracy``: the share
    of right reports over the values seen (``classes``).

    Raises
    ------
    CalibrationError
        An observable without a sample, or a mark report that tells nothing
        (reported at least as often where no mark is visible as where one is).
    """
    from belief.errors import InvalidNoiseError
    from belief.sensor_model import Accuracy, Detection
    from belief.sensor_model import SensorModel as Model

    base = base if base is not None else Model.default()
    t = tables(tally)
    for what, n in (
        ("objects shown (presence)", t["presence"]["shown"]),
        ("visible marks", t["mark"]["visible"]),
        ("detections without a visible mark", t["mark"]["hidden"]),
        ("shapes reported", t["shape"]["n"]),
        ("colours reported", t["color"]["n"]),
    ):
        if n == 0:
            raise CalibrationError(f"no sample of {what}: calibrate over more --scenes")
    mark = t["mark"]
    try:
        mark_lik = Detection(mark["detection"], mark["false_alarm"])
    except InvalidNoiseError:
        raise CalibrationError(
            f"a mark is reported on {mark['detection']:.3f} of the visible marks and on "
            f"{mark['false_alarm']:.3f} of the detections without one: the report tells "
            "nothing, which a sensor model cannot hold"
        ) from None
    presence = base["presence"].likelihood
    if not isinstance(presence, Detection):
        raise CalibrationError(f"the base model's presence is not a detection: {presence}")
    likelihoods: dict[str, Likelihood] = {
        "mark": mark_lik,
        "presence": Detection(t["presence"]["detection"], presence.false_alarm),
        **{
            k: Accuracy(_rate(t[k]["right"], t[k]["n"]), max(len(t[k]["values"]), 2))
            for k in ("shape", "color")
        },
    }
    return Model(name, base.with_(**likelihoods).observables)


def header(tally: Tally, command: str, perception: str, faults: Sequence[str]) -> str:
    """The ``;`` comment that opens a calibrated ``.sensors`` file: how and from what."""
    t = tables(tally)
    mark, pres = t["mark"], t["presence"]
    lines = [
        'Written by experiments/calibrate.py (docs/sensors.md, "Calibration"):',
        f"  {command}",
        f"{t['scenes']} seeded scenes of Table 1's setups (a b c1 c2 d in turn), one look from",
        f"every place: {t['looks']} looks ({t['failed_looks']} failed), perception {perception}, "
        f"faults {' '.join(faults) or 'none'}.",
        "Measured against the simulator's ground truth; every rate add-one smoothed",
        f"((k + 1) / (n + 2)), rounded to {DECIMALS} decimals, within [{FLOOR:g}, {1 - FLOOR:g}]:",
        f"  mark      reported on {mark['reported_visible']} of {mark['visible']} visible marks "
        f"(:detection), on {mark['reported_hidden']} of {mark['hidden']}",
        "            detections without a visible mark (:false-alarm)",
        f"  presence  {pres['reported']} of {pres['shown']} objects shown were reported "
        "(:detection); its :false-alarm is",
        "            the hand-set model's (not measured: every detection here is an object)",
    ]
    for k in ("shape", "color"):
        c = t[k]
        lines.append(
            f"  {k:<9} {c['right']} of {c['n']} reports right (:accuracy), over the "
            f"{len(c['values'])} values seen (:classes)"
        )
    lines += [
        "shape and color are open domains (anchoring/vocabulary.py): the belief gives them the",
        "value `other`, which a closed :confusion cannot hold, so they are written as an",
        ":accuracy; their measured confusions (counts, row = true value, column = report):",
    ]
    for k in ("shape", "color"):
        c = t[k]
        width = max(len(v) for v in c["values"])
        lines.append(f"  {k:<{width}}  " + " ".join(f"{v:>{len(v)}}" for v in c["values"]))
        for v, row in zip(c["values"], c["counts"], strict=True):
            cells = " ".join(f"{x:>{len(c['values'][j])}}" for j, x in enumerate(row))
            lines.append(f"  {v:<{width}}  {cells}")
    lines.append(
        "Position error by true range, robot frame, from the true pose, objects seen whole (m;"
    )
    lines.append("the point-cloud pipeline's covariances, sensors.pointcloud.PositionModel):")
    lines.append(
        f"{t['presence'].get('ghosts', 0)} percepts of no object, "
        f"{t['presence'].get('splits', 0)} second parts of an object seen as two"
    )
    lines.append("  range       n   rms range  rms lateral")
    for b in t["position"]["bins"]:
        lines.append(
            f"  {b['range_min']:.1f}-{b['range_max']:.1f}  {b['count']:>6}  "
            f"{b['rms_range']:>9.4f}  {b['rms_lateral']:>11.4f}"
        )
    lines.append(
        "odor, near and touching are the hand-set model's (belief/models/default.sensors)."
    )
    return "".join(f"; {line}".rstrip() + "\n" for line in lines) + "\n"


# --------------------------------------------------------------------- the command
def fault_option(text: str) -> Any:
    """``--fault KIND:RATE``: a :class:`sensors.faults.Fault` of that kind and rate."""
    from sensors.faults import FAULT_KINDS, Fault, FaultConfigError

    kind, sep, rate = text.partition(":")
    if not sep:
        raise argparse.ArgumentTypeError(f"expected KIND:RATE (e.g. reflection:0.2), got {text!r}")
    if kind not in FAULT_KINDS:
        raise argparse.ArgumentTypeError(
            f"unknown fault kind {kind!r}; known kinds: {', '.join(FAULT_KINDS)}"
        )
    try:
        return Fault(kind, cli.probability(rate))
    except FaultConfigError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def _scenes(text: str) -> int:
    """``--scenes``: an integer from 1 to :data:`MAX_SCENES`."""
    return cli.bounded_count(text, MAX_SCENES)


def _parser() -> argparse.ArgumentParser:
    from sensors.robot import PERCEPTIONS

    p = cli.Parser(
        prog=PROG,
        description="Measure the camera's sensor model: drive the simulated robot through "
        "seeded scenes of Table 1's setups, look from every place, compare what perception "
        "reported with the ground truth, and write the sensor model with the measured mark, "
        "presence, shape and colour rates (the other sensors' are the hand-set model's). About "
        "0.1 s a scene with --perception ids, more with the point cloud.",
        epilog=exit_codes_help(failures="the measurements make no sensor model (an observable "
        "without a sample, or a mark reported as often where none is visible as where one is); "
        "--position-out is still written, --out is not"),
    )  # fmt: skip
    p.add_argument(
        "--seed",
        type=cli.seed,
        default=2005,
        help="root seed, a non-negative integer (default 2005)",
    )
    p.add_argument(
        "--scenes",
        type=_scenes,
        default=DEFAULT_SCENES,
        help=f"seeded scenes (default {DEFAULT_SCENES}; at most {MAX_SCENES})",
    )
    p.add_argument(
        "--perception",
        choices=list(PERCEPTIONS),
        default=DEFAULT_PERCEPTION,
        help="the robot's perception: the point-cloud pipeline (cloud, default) or the "
        "ground-truth segmentation (ids)",
    )
    p.add_argument(
        "--fault",
        type=fault_option,
        action="append",
        default=[],
        metavar="KIND:RATE",
        help="wrap the robot in this fault (repeatable; e.g. reflection:0.2; default: none)",
    )
    p.add_argument(
        "--out",
        type=Path,
        required=True,
        metavar="FILE",
        help="the .sensors file to write (atomically; required)",
    )
    p.add_argument(
        "--position-out",
        type=Path,
        default=None,
        metavar="FILE",
        help="also write every table (counts, confusions, position error by range) as JSON "
        "(default: not written)",
    )
    cli.add_progress_option(p)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the calibration; returns the exit code."""
    words = list(sys.argv[2:] if argv is None else argv)  # argv: python -m experiments calibrate
    return cli.run_command(PROG, _parser(), words, lambda a: _main(a, words))


def _target(path: Path, flag: str) -> Path:
    """A file to write: not a directory, in a directory that can be written."""
    if path.is_dir():
        raise cli.UsageError(f"{flag} {path}: is a directory")
    cli.writable_dir(path.parent, flag)
    return path


def _command(argv: Iterable[str]) -> str:
    return " ".join([PROG, *(shlex.quote(w) for w in argv)])


def _main(args: argparse.Namespace, argv: Sequence[str]) -> int:
    out = _target(args.out, "--out")
    tables_out = _target(args.position_out, "--position-out") if args.position_out else None
    if tables_out is not None and tables_out.resolve() == out.resolve():
        raise cli.UsageError("--out and --position-out name the same file")
    faults = [f"{f.name}:{f.rate:g}" for f in args.fault]
    t0 = time.perf_counter()
    try:
        tally = calibrate(args.seed, args.scenes, args.perception, args.fault, not args.no_progress)
    except CalibrationError as e:
        raise cli.UsageError(str(e)) from None
    seconds = time.perf_counter() - t0
    t = tables(tally)
    if tables_out is not None:
        made = {"command": _command(argv), "seed": args.seed, "perception": args.perception}
        text = json.dumps({**made, "faults": faults, **t}, indent=2, sort_keys=True)
        atomic_write_text(tables_out, text + "\n")
    print(_summary(t, seconds))
    try:
        calibrated = model(tally)
    except CalibrationError as e:
        kept = f" ({cli.wrote(tables_out)})" if tables_out else ""
        raise FailuresFound(f"{e}; {out} not written{kept}") from None
    atomic_write_text(
        out, header(tally, _command(argv), args.perception, faults) + calibrated.text()
    )
    print(cli.wrote(out) + (f" and {tables_out}" if tables_out else ""))
    return ExitCode.OK


def _summary(t: Mapping[str, Any], seconds: float) -> str:
    mark, pres = t["mark"], t["presence"]
    rows = [
        f"{t['scenes']} scenes, {t['looks']} looks in {seconds:.1f} s "
        f"({seconds / max(t['scenes'], 1):.3f} s per scene)",
        f"mark       detection {mark['detection']:.4f} "
        f"({mark['reported_visible']}/{mark['visible']})"
        f"  false alarm {mark['false_alarm']:.4f} ({mark['reported_hidden']}/{mark['hidden']})",
        f"presence   detection {pres['detection']:.4f} ({pres['reported']}/{pres['shown']})",
    ]
    for k in ("shape", "color"):
        c = t[k]
        rows.append(f"{k:<10} accuracy  {_rate(c['right'], c['n']):.4f} ({c['right']}/{c['n']})")
    return "\n".join(rows)
