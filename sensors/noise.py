"""Noise parameters of the simulated sensors and robot, in one frozen value.

The rates a sensor model declares (mark detection and false marks, missed
objects, shape, colour and odour confusion) default to the library's sensor
model (``belief/models/default.sensors``), the numbers the planner and the
gtsam record use; any of them can be set apart from it to simulate a
mis-specified model. The geometry (pixels, facing angle, occlusion) comes on
top of them.

Paper §5: most of Pippi's failures came from the perceptual system delivering
wrong data (misclassified odours, vision problems, missed marks), a few from
bad self-localization. :class:`SensorNoise` holds every parameter that
produces one of these effects, with physical defaults; every random draw that
uses them goes through an explicit :class:`numpy.random.Generator`.
:meth:`SensorNoise.perfect` turns them all off (for tests and for pictures of
the ground truth).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any

from belief.sensor_model import Accuracy, Detection, SensorModel
from sensors.errors import InvalidWorldError

__all__ = ["SensorNoise"]


def _rates(name: str, model: SensorModel | None = None) -> Detection:
    lik = (model or SensorModel.default())[name].likelihood
    if not isinstance(lik, Detection):
        raise InvalidWorldError(f"the sensor model's {name} must be a t/f detection")
    return lik


def _accuracy(name: str, model: SensorModel | None = None) -> float:
    lik = (model or SensorModel.default())[name].likelihood
    if not isinstance(lik, Accuracy):
        raise InvalidWorldError(f"the sensor model's {name} must be given as an accuracy")
    return lik.accuracy


_PROBABILITIES = (
    "shape_confusion",
    "color_confusion",
    "occluded_confusion",
    "miss_rate",
    "mark_detect_prob",
    "false_mark_rate",
    "enose_accuracy",
    "move_failure_prob",
    "gross_localization_rate",
)


@dataclass(frozen=True, slots=True)
class SensorNoise:
    """Every noise parameter of the simulation (SI units: metres, radians, seconds).

    Three groups: vision (the camera, :mod:`sensors.camera`) from ``shape_confusion`` to
    ``max_range``; olfaction (the electronic nose, :mod:`sensors.enose`), ``enose_accuracy``
    and ``enose_range``; motion and self-localization (the robot, :mod:`sensors.robot`) from
    ``localization_sd`` on.

    Parameters
    ----------
    shape_confusion : float
        Probability that a detected object's shape is reported as another
        known shape (uniformly chosen). Default: 1 - the sensor model's shape accuracy (0.02).
    color_confusion : float
        Probability that the colour is reported as a neighbouring colour
        (green -> olive, red -> orange, ...). Default: 1 - the sensor model's colour
        accuracy (0.03).
    occluded_confusion : float
        Extra shape/colour confusion probability for a partially occluded
        object (visible fraction below ``partial_fraction``). Default 0.15.
    miss_rate : float
        Probability that an object big enough in the image is not detected at
        all (a missed detection). Default: 1 - the sensor model's presence
        detection (0.03).
    min_pixels : int
        Fewest pixels of an object's segment for a detection. Default 12.
    min_visible_fraction : float
        Fewest visible pixels as a fraction of the unoccluded silhouette
        (approximate, from the kind's projected area) for a detection; a
        mostly hidden object is not detected. Default 0.1.
    partial_fraction : float
        Below this visible fraction an object counts as partially occluded
        (more confusion, see ``occluded_confusion``). Default 0.5.
    mark_detect_prob : float
        Probability that a mark that is geometrically visible (facing the
        camera, in view, unoccluded, ``mark_min_pixels``) is recognized.
        Default: the sensor model's mark detection (0.92).
    mark_min_pixels : int
        Fewest mark pixels for it to be recognizable. Default 4.
    mark_min_facing : float
        Smallest cosine between the mark's normal and the direction to the
        camera (a patch seen edge-on is not recognizable). Default 0.3.
    false_mark_rate : float
        Probability per detected object without a visible mark of reporting a
        mark anyway (a reflection seen as a mark). Default: the sensor model's
        mark false-alarm rate (0.02).
    position_sd : float
        Range noise at zero range (m). Default 0.03.
    position_sd_per_m : float
        Growth of the range noise per metre of range. Default 0.03.
    bearing_sd : float
        Bearing noise (rad); the lateral noise is ``range * bearing_sd``.
        Default 0.01.
    max_range : float
        Objects farther than this are not detected (m). Default 8.
    enose_accuracy : float
        Diagonal of the e-nose confusion matrix: probability of reporting the
        true odour class; the rest is spread evenly over the other classes.
        Default: the sensor model's odour accuracy, 0.9 (Loutfi et al. report
        80-95 % for a handful of classes).
    enose_range : float
        Largest distance from the robot's centre to the object's surface at
        which a sample can be taken (m). Default 0.4.
    localization_sd : float
        Standard deviation of the believed-minus-true position after each
        move (m, per axis). Default 0.04.
    localization_sd_theta : float
        Same for the heading (rad). Default 0.02.
    gross_localization_rate : float
        Probability per move of a bad self-localization (an error drawn with
        ``gross_localization_sd``). Default 0.01.
    gross_localization_sd : float
        Standard deviation of a bad self-localization (m; heading sd is this
        divided by 2 m). Default 0.4.
    move_failure_prob : float
        Probability that a move stops part-way (blocked path, aborted
        behaviour). Default 0.02.
    odometry_sd : float
        Odometry noise on each of ``dx`` and ``dy`` per metre driven (m/m).
        Default 0.02 (2 % of the distance: a slow indoor base on a hard floor).
    odometry_sd_theta : float
        Odometry heading noise per radian turned on the spot (rad/rad).
        Default 0.03.
    odometry_sd_theta_per_m : float
        Odometry heading drift per metre driven (rad/m). Default 0.01 (about
        0.6 degrees per metre).
    """

    shape_confusion: float = field(default_factory=lambda: 1 - _accuracy("shape"))
    color_confusion: float = field(default_factory=lambda: 1 - _accuracy("color"))
    occluded_confusion: float = 0.15
    miss_rate: float = field(default_factory=lambda: 1 - _rates("presence").detection)
    min_pixels: int = 12
    min_visible_fraction: float = 0.1
    partial_fraction: float = 0.5
    mark_detect_prob: float = field(default_factory=lambda: _rates("mark").detection)
    mark_min_pixels: int = 4
    mark_min_facing: float = 0.3
    false_mark_rate: float = field(default_factory=lambda: _rates("mark").false_alarm)
    position_sd: float = 0.03
    position_sd_per_m: float = 0.03
    bearing_sd: float = 0.01
    max_range: float = 8.0
    enose_accuracy: float = field(default_factory=lambda: _accuracy("odor"))
    enose_range: float = 0.4
    localization_sd: float = 0.04
    localization_sd_theta: float = 0.02
    gross_localization_rate: float = 0.01
    gross_localization_sd: float = 0.4
    move_failure_prob: float = 0.02
    odometry_sd: float = 0.02
    odometry_sd_theta: float = 0.03
    odometry_sd_theta_per_m: float = 0.01

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not isinstance(v, int | float) or isinstance(v, bool) or not math.isfinite(v):
                raise InvalidWorldError(f"SensorNoise.{f.name} must be a finite number, got {v!r}")
            if v < 0:
                raise InvalidWorldError(f"SensorNoise.{f.name} must be >= 0, got {v!r}")
        for name in _PROBABILITIES:
            if getattr(self, name) > 1.0:
                raise InvalidWorldError(
                    f"SensorNoise.{name} is a probability, got {getattr(self, name)!r}"
                )
        for name in ("min_visible_fraction", "partial_fraction", "mark_min_facing"):
            if getattr(self, name) > 1.0:
                raise InvalidWorldError(f"SensorNoise.{name} must be in [0, 1]")
        if self.max_range <= 0 or self.enose_range <= 0:
            raise InvalidWorldError("SensorNoise.max_range and enose_range must be > 0")

    @classmethod
    def from_model(cls, model: SensorModel, **overrides: Any) -> SensorNoise:
        """The simulator's noise with a sensor model's rates (mark, presence, shape, colour, odour).

        ``SensorNoise()`` is ``SensorNoise.from_model(SensorModel.default())``; another
        model simulates sensors whose true noise differs from what the belief assumes.
        """
        mark, presence = _rates("mark", model), _rates("presence", model)
        rates: dict[str, Any] = {
            "shape_confusion": 1 - _accuracy("shape", model),
            "color_confusion": 1 - _accuracy("color", model),
            "miss_rate": 1 - presence.detection,
            "mark_detect_prob": mark.detection,
            "false_mark_rate": mark.false_alarm,
            "enose_accuracy": _accuracy("odor", model),
        }
        return cls(**{**rates, **overrides})

    @classmethod
    def perfect(cls, **overrides: Any) -> SensorNoise:
        """No noise at all: exact classes, positions, marks, odours, localization and odometry."""
        base = cls(
            shape_confusion=0.0,
            color_confusion=0.0,
            occluded_confusion=0.0,
            miss_rate=0.0,
            mark_detect_prob=1.0,
            false_mark_rate=0.0,
            position_sd=0.0,
            position_sd_per_m=0.0,
            bearing_sd=0.0,
            enose_accuracy=1.0,
            localization_sd=0.0,
            localization_sd_theta=0.0,
            gross_localization_rate=0.0,
            move_failure_prob=0.0,
            odometry_sd=0.0,
            odometry_sd_theta=0.0,
            odometry_sd_theta_per_m=0.0,
        )
        return replace(base, **overrides)

    def with_(self, **changes: Any) -> SensorNoise:
        """A copy with some parameters changed."""
        return replace(self, **changes)
