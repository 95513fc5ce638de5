"""The simulated robot: the narrow interface the plan executor drives (paper §4-§5).

The paper's actions translate into "executable perceptive and movement tasks":
``(move r1_2)`` drives to a place, ``(look-at pi2)`` aims the camera at a
perceived object and runs the vision system, the e-nose samples an object.
:class:`SimulatedRobot` implements exactly these on a :class:`~sensors.world.World`:

* :meth:`SimulatedRobot.move_to` follows a collision-free path; with
  probability ``move_failure_prob`` it stops part-way; on arrival the robot's
  *believed* pose is the place's pose and its *true* pose is off by the
  self-localization error (``localization_sd``, occasionally a gross error);
* :meth:`SimulatedRobot.look` casts the camera from the true pose and reports
  percepts whose positions are computed from the believed pose;
* as a real robot does, it also reports what it measured relative to itself
  (:mod:`anchoring.measurement`): every vision percept carries its bearing and
  range in the robot frame (:attr:`Percept.measurement`), every motion an
  :class:`~anchoring.measurement.Odometry` step with noise proportional to the
  distance driven and the angle turned (``SensorNoise.odometry_sd*``), and a
  move that relocalizes a :class:`~anchoring.measurement.PoseFix` (the
  believed pose with the ``localization_sd`` covariance). The robot numbers
  its poses: :attr:`SimulatedRobot.pose_stamp` is the current one,
  :attr:`SimulatedRobot.odometry` lists every step (``odometry[k]`` goes
  from pose ``k`` to ``k + 1``) and :attr:`SimulatedRobot.fixes` every fix,
  which is how a :class:`belief.localization.PoseGraph` is fed (the recovery
  loop's :class:`belief.object_map.ObjectMap` reads these logs at every look);
* :meth:`SimulatedRobot.smell` samples a perceived object with the e-nose;
* :meth:`SimulatedRobot.turn_object` turns a perceived object within reach so
  that its mark faces the robot (the domain's ``(rotate ?y)``, whose
  executor task is ``turn-object``);
* everything advances :attr:`SimulatedRobot.clock` (seconds).

Percept ids are what a real detector gives: fresh ones every look (``"d1"``,
``"d2"``, ...), so which object a percept is must be inferred by the caller
(:class:`belief.association.TrackedMemory`). A task about a percept seen
before (aim, smell, sense, turn) acts on the object nearest to where that
percept was estimated to be, as a real robot's would. ``stable_ids=True`` is the
oracle of earlier versions, kept as an ablation: ids ``"s1"``, ``"s2"``, ...
are assigned to physical objects in the order they are first seen and kept
for the rest of the run. :meth:`SimulatedRobot.truth` maps an id back to the
ground-truth object that produced it, for scoring only.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from anchoring.measurement import FieldOfView, Odometry, PoseFix, RelativeMeasurement
from anchoring.percept import Percept
from belief.sensor_model import Detection as DetectionRates
from belief.sensor_model import SensorModel
from sensors.camera import CameraModel, Detection, View, cast, detect, world_estimate
from sensors.data_sensor import DataSensor
from sensors.enose import ElectronicNose
from sensors.errors import InvalidWorldError, UnknownPerceptIdError
from sensors.noise import SensorNoise
from sensors.objects import WorldObject
from sensors.pointcloud import CloudPercept, CloudPerception, PositionModel, robot_from_camera
from sensors.rgbd import RGBDNoise, capture
from sensors.world import World

__all__ = [
    "NO_OBJECT",
    "PERCEPTIONS",
    "MoveReport",
    "RobotConfig",
    "SimulatedRobot",
    "is_no_object",
]

PERCEPTIONS = ("cloud", "ids")
"""How a look becomes percepts (:attr:`SimulatedRobot.perception`): the point-cloud pipeline,
or the ray cast's ground-truth segmentation with drawn noise (the ablation)."""

NO_OBJECT = WorldObject("no-object", "box", 0.0, 0.0)
"""What :meth:`SimulatedRobot.truth` gives for a percept of no object (scoring only): it is
never the answer of a trial, so anchoring to it scores as wrong."""


def is_no_object(name: str) -> bool:
    """Whether a detection's ground-truth name is that of a percept of no object (a ghost)."""
    return name.startswith(NO_OBJECT.name + "-")


Pose = tuple[float, float, float]

_FLOOR_M, _FLOOR_RAD = 1e-4, 1e-4
"""Smallest odometry / fix sd reported (m, rad), so that covariances stay positive definite."""


@dataclass(frozen=True, slots=True)
class RobotConfig:
    """Speeds, durations and sensors of the robot (Pippi: a slow indoor base).

    Parameters
    ----------
    speed : float
        Driving speed (m/s).
    turn_rate : float
        Turning speed (rad/s).
    look_time : float
        Seconds to grab and process one image.
    camera : CameraModel
        The camera.
    depth : RGBDNoise
        The RGB-D camera's depth, dropout and colour noise (:mod:`sensors.rgbd`).
    enose : ElectronicNose
        The e-nose (its ``sample_time`` is the cost of a sniff).
    handle_time : float
        Seconds to grasp and turn an object (:meth:`SimulatedRobot.turn_object`).
    """

    speed: float = 0.3
    turn_rate: float = 0.6
    look_time: float = 1.0
    camera: CameraModel = field(default_factory=CameraModel)
    depth: RGBDNoise = field(default_factory=RGBDNoise)
    enose: ElectronicNose = field(default_factory=ElectronicNose)
    handle_time: float = 15.0

    def __post_init__(self) -> None:
        if not (self.speed > 0 and self.turn_rate > 0 and self.look_time >= 0):
            raise InvalidWorldError("robot speed and turn_rate must be > 0, look_time >= 0")
        if not (math.isfinite(self.handle_time) and self.handle_time >= 0):
            raise InvalidWorldError(
                f"robot handle_time must be finite and >= 0, got {self.handle_time}"
            )


@dataclass(frozen=True, slots=True)
class MoveReport:
    """What a move did.

    Attributes
    ----------
    target : str
        The place asked for.
    reached : str or None
        The place the robot (believes it) ended at; ``None`` when the move
        stopped part-way (the robot is then at no place).
    cost : float
        Path length actually driven, in metres (the time is on the clock).
    ok : bool
        ``reached == target``.
    reason : str
        ``"arrived"``, ``"already there"``, ``"stopped part-way"`` or ``"no path"``.
    duration : float
        Seconds the move took (driving and turning).
    odometry : Odometry or None
        The motion the wheels measured (``None`` when the robot did not move:
        ``"no path"``).
    fix : PoseFix or None
        The self-localization fix the robot got at the end of the move (the
        believed pose), ``None`` when it did not relocalize (``"already
        there"``, ``"no path"``).
    """

    target: str
    reached: str | None
    cost: float
    ok: bool
    reason: str
    duration: float = 0.0
    odometry: Odometry | None = None
    fix: PoseFix | None = None


def _wrap(a: float) -> float:
    return math.remainder(a, 2.0 * math.pi)


class SimulatedRobot:
    """A robot with a camera and an e-nose in a simulated world.

    Parameters
    ----------
    world : World
        The world (shared: rearranging it is seen by the robot).
    rng : numpy.random.Generator
        The only source of randomness (same seed, same percepts).
    noise : SensorNoise, optional
        Noise parameters; defaults to :class:`SensorNoise()`.
    start : str, optional
        The place it starts at (default: the world's first place); the start
        pose is known exactly.
    config : RobotConfig, optional
        Speeds, durations and sensors.
    stable_ids : bool
        The stable-id oracle (an ablation): every look gives an object the id
        it got when first seen. Default ``False``: fresh ids every look.
    perception : {"cloud", "ids"}
        How a look becomes percepts. ``"cloud"`` (default): the RGB-D camera's
        point cloud (:mod:`sensors.rgbd`) through the perception pipeline
        (:mod:`sensors.pointcloud`), which reads no ground truth, with the
        errors it makes (two touching objects seen as one, an object cut in two
        by an occluder, shapes misjudged when partly hidden). ``"ids"``: the
        ray cast's ground-truth segmentation with drawn noise
        (:func:`sensors.camera.detect`), the earlier path, kept as an ablation.
    position_model : PositionModel, optional
        The pipeline's position error by range (default: the committed calibration).
    """

    def __init__(
        self,
        world: World,
        rng: np.random.Generator,
        noise: SensorNoise | None = None,
        start: str | None = None,
        config: RobotConfig | None = None,
        *,
        stable_ids: bool = False,
        perception: str = "cloud",
        position_model: PositionModel | None = None,
    ) -> None:
        if not isinstance(rng, np.random.Generator):
            raise InvalidWorldError("SimulatedRobot needs a numpy.random.Generator")
        if not world.places:
            raise InvalidWorldError("the world has no places for the robot to be at")
        self.world = world
        self.rng = rng
        self.noise = noise or SensorNoise()
        self.config = config or RobotConfig()
        home = start if start is not None else world.places[0]
        x, y, th = world.place_pose(home)
        self._true: Pose = (x, y, th)
        self._err = np.zeros(3)  # believed - true
        self._at: str | None = home
        self._clock = 0.0
        self.stable_ids = bool(stable_ids)
        self.perception = perception  # checked by the property
        self._position_model = position_model
        self._pipeline: CloudPerception | None = None
        self.last_frame: Any = None
        """The newest look's RGB-D frame (``perception="cloud"``), for pictures and scoring."""
        self.last_cloud_percepts: list[CloudPercept] = []
        """What the pipeline made of it (in the order of :attr:`last_detections`)."""
        self._ids: dict[str, str] = {}  # object name -> its newest percept id
        self._names: dict[str, str] = {}  # percept id -> object name
        self._last: dict[str, np.ndarray] = {}  # percept id -> last believed position
        self._distances: dict[tuple[str, str], float] = {}
        self._ghosts = 0
        self.path: list[Pose] = [self._true]
        self.last_view: View | None = None
        self._fov: FieldOfView | None = None
        self.last_detections: list[Detection] = []
        self.data_sensors: dict[str, DataSensor] = {}
        """Sensors declared as data, by name (:meth:`add_sensor`)."""
        self.contact_rates: DetectionRates = _contact_rates()
        """How the camera sees an observed relation (``touching``) that its view shows."""
        # odometry noise from a child stream: the draws of ``rng`` (and so every
        # percept of a seed) are those of a robot without odometry
        self._odometry_rng = rng.spawn(1)[0]
        self._odometry: list[Odometry] = []
        self._fixes: list[PoseFix] = []
        self.start_fix = PoseFix(0, self._true, np.diag([_FLOOR_M**2, _FLOOR_M**2, _FLOOR_RAD**2]))
        """The start pose (pose stamp 0), known exactly (to 0.1 mm and 0.1 mrad)."""

    # ---------------------------------------------------------------- state
    @property
    def perception(self) -> str:
        """How a look becomes percepts: ``"cloud"`` or ``"ids"`` (see the class); settable."""
        return self._perception

    @perception.setter
    def perception(self, value: str) -> None:
        if value not in PERCEPTIONS:
            raise InvalidWorldError(
                f"robot perception must be one of {', '.join(PERCEPTIONS)}, got {value!r}"
            )
        self._perception = value

    @property
    def places(self) -> tuple[str, ...]:
        """Names of the world's places."""
        return self.world.places

    @property
    def at(self) -> str | None:
        """The place the robot believes it is at (``None`` after a failed move)."""
        return self._at

    @property
    def clock(self) -> float:
        """Seconds since the start (moves, turns, looks and sniffs take time)."""
        return self._clock

    def true_pose(self) -> Pose:
        """The robot's actual pose (x, y, theta), for scoring."""
        return self._true

    def believed_pose(self) -> Pose:
        """The pose the robot believes it has: the true pose plus the localization error."""
        x, y, th = self._true
        return (x + float(self._err[0]), y + float(self._err[1]), _wrap(th + float(self._err[2])))

    @property
    def pose_stamp(self) -> int:
        """The number of the current pose: 0 at the start, one more after every motion."""
        return len(self._odometry)

    @property
    def odometry(self) -> tuple[Odometry, ...]:
        """Every odometry step so far, in order: ``odometry[k]`` goes from pose ``k`` to ``k + 1``.

        Moves report theirs (:attr:`MoveReport.odometry`); a look at a target
        turns the robot first, and that turn is a step too.
        """
        return tuple(self._odometry)

    @property
    def fixes(self) -> tuple[PoseFix, ...]:
        """Every self-localization fix so far, in order (each move's :attr:`MoveReport.fix`).

        :attr:`start_fix` (pose 0) is not among them. A pose graph fed from
        these logs (:attr:`odometry`, :attr:`fixes`) misses nothing, whoever
        drove the robot.
        """
        return tuple(self._fixes)

    def truth(self, percept_id: str) -> WorldObject:
        """The ground-truth object behind a percept id (scoring only).

        :data:`NO_OBJECT` for a percept the point-cloud pipeline made of no
        object's points (a wall's or furniture's fragment).
        """
        try:
            name = self._names[percept_id]
            if is_no_object(name):
                return NO_OBJECT
            return self.world.object(name)
        except KeyError:
            raise UnknownPerceptIdError(
                f"percept id {percept_id!r} was never assigned (seen so far: "
                f"{', '.join(self._names) or 'nothing'})"
            ) from None

    def percept_id(self, object_name: str) -> str | None:
        """The newest percept id given to a ground-truth object, or ``None`` if never seen."""
        return self._ids.get(object_name)

    @property
    def percept_ids(self) -> dict[str, str]:
        """Percept id -> ground-truth object name, for everything seen so far."""
        return dict(self._names)

    # --------------------------------------------------------------- motion
    def _turn_to(self, believed_heading: float) -> float:
        bel = self.believed_pose()
        dth = _wrap(believed_heading - bel[2])
        x, y, th = self._true
        self._true = (x, y, _wrap(th + dth))
        dt = abs(dth) / self.config.turn_rate
        self._clock += dt
        return dt

    def idle(self, seconds: float) -> None:
        """Let time pass while the robot does other tasks (setup b: the bottles are moved)."""
        if not np.isfinite(seconds) or seconds < 0:
            raise ValueError(f"idle time must be finite and >= 0, got {seconds}")
        self._clock += float(seconds)

    def distance(self, a: str, b: str) -> float:
        """Length of the collision-free path between two places, in metres (cached).

        This is the robot's map knowledge: the planner's move costs.
        """
        key = (a, b) if a <= b else (b, a)
        d = self._distances.get(key)
        if d is None:
            pa, pb = self.world.place(a).xy, self.world.place(b).xy
            path = self.world.path(pa, pb) or self.world.path(pa, pb, radius=0.0)
            if path is None:
                d = float(np.linalg.norm(pb - pa))
            else:
                d = float(sum(np.linalg.norm(q - p) for p, q in itertools.pairwise(path)))
            self._distances[key] = d
        return d

    def place_position(self, name: str) -> tuple[float, float]:
        """``(x, y)`` of a place."""
        p = self.world.place(name)
        return (float(p.x), float(p.y))

    def move_to(self, place: str) -> MoveReport:
        """Drive to a place (paper action ``(move r1_2)``).

        The cost is the path length in metres; the clock advances by the driving
        and turning time. On failure (probability ``move_failure_prob``) the
        robot stops at a random point 20-80 % along the path and is at no place.
        """
        goal = self.world.place(place)
        u = self.rng.random(2)
        z_odo = self._odometry_rng.standard_normal(3)
        start = self._true
        gx, gy, gth = self.world.place_pose(place)
        if self._at == place:
            dt = self._turn_to(gth)
            odo = self._step(start, 0.0, dt * self.config.turn_rate, z_odo)
            return MoveReport(place, place, 0.0, True, "already there", dt, odo)
        bel = self.believed_pose()
        path = self.world.path(self._true[:2], goal.xy)
        if path is None:
            path = self.world.path(self._true[:2], goal.xy, radius=0.0)
        if path is None:
            return MoveReport(place, self._at, 0.0, False, "no path", 0.0)
        seg = [float(np.linalg.norm(b - a)) for a, b in itertools.pairwise(path)]
        length = float(sum(seg))
        t0 = self._clock
        first = path[1] if len(path) > 1 else path[0]
        turned = self.config.turn_rate * self._turn_to(
            math.atan2(first[1] - bel[1], first[0] - bel[0]) if length > 0 else bel[2]
        )
        if u[0] < self.noise.move_failure_prob and length > 0:
            stop = (0.2 + 0.6 * u[1]) * length
            travelled, pos = 0.0, path[0]
            for a, b, s in zip(path[:-1], path[1:], seg, strict=True):
                if travelled + s >= stop:
                    pos = a + (b - a) * (stop - travelled) / s
                    break
                travelled += s
            heading = math.atan2(pos[1] - path[0][1], pos[0] - path[0][0])
            turned += abs(_wrap(heading - self._true[2]))
            self._true = (float(pos[0]), float(pos[1]), heading)
            self._relocalize()
            self._at = None
            self._clock += stop / self.config.speed
            self.path.append(self._true)
            odo = self._step(start, stop, turned, z_odo)
            return MoveReport(
                place, None, stop, False, "stopped part-way", self._clock - t0, odo, self._fix()
            )
        self._clock += length / self.config.speed
        # arrival: believed pose = the place's pose; truth = place minus the new error
        self._relocalize()
        tx, ty = gx - float(self._err[0]), gy - float(self._err[1])
        for _ in range(8):  # never end up inside an object or outside the rooms
            if self.world.clearances(np.array([[tx, ty]]))[0] >= 0.5 * self.world.robot_radius:
                break
            self._err[:2] *= 0.5
            tx, ty = gx - float(self._err[0]), gy - float(self._err[1])
        else:
            self._err[:2] = 0.0
            tx, ty = gx, gy
        self._true = (tx, ty, self._true[2])
        turned += self.config.turn_rate * self._turn_to(gth)
        self._at = place
        self.path.append(self._true)
        odo = self._step(start, length, turned, z_odo)
        return MoveReport(place, place, length, True, "arrived", self._clock - t0, odo, self._fix())

    def _step(self, start: Pose, driven: float, turned: float, z: np.ndarray) -> Odometry:
        """Log the odometry of the motion from ``start`` to the true pose now.

        The noise is proportional to the distance driven and the angle turned on
        the spot (``SensorNoise.odometry_sd*``), independent per axis; the
        covariance reported is the one drawn from (floored at 0.1 mm / 0.1 mrad
        so that it stays positive definite without noise).
        """
        n = self.noise
        # Pose2.between by hand: sensors does not depend on gtsam
        x0, y0, th0 = start
        x1, y1, th1 = self._true
        c, s = math.cos(th0), math.sin(th0)
        dx, dy = x1 - x0, y1 - y0
        true = np.array([c * dx + s * dy, -s * dx + c * dy, _wrap(th1 - th0)])
        sd_xy = n.odometry_sd * driven
        sd = np.array(
            [
                sd_xy,
                sd_xy,
                math.hypot(n.odometry_sd_theta * turned, n.odometry_sd_theta_per_m * driven),
            ]
        )
        floor = np.array([_FLOOR_M, _FLOOR_M, _FLOOR_RAD])
        step = Odometry(len(self._odometry), true + sd * z, np.diag(np.maximum(sd, floor) ** 2))
        self._odometry.append(step)
        return step

    def _fix(self) -> PoseFix:
        """The self-localization fix of the current pose (what :meth:`_relocalize` gave).

        Its covariance is the ``localization_sd`` one even after a gross error:
        the robot does not know when its localization failed.
        """
        n = self.noise
        sd = np.array([n.localization_sd, n.localization_sd, n.localization_sd_theta])
        sd = np.maximum(sd, [_FLOOR_M, _FLOOR_M, _FLOOR_RAD])
        fix = PoseFix(self.pose_stamp, self.believed_pose(), np.diag(sd**2))
        self._fixes.append(fix)
        return fix

    def _relocalize(self) -> None:
        n = self.noise
        z = self.rng.standard_normal(3)
        gross = self.rng.random() < n.gross_localization_rate
        sd = n.gross_localization_sd if gross else n.localization_sd
        sd_th = n.gross_localization_sd / 2.0 if gross else n.localization_sd_theta
        self._err = np.array([sd * z[0], sd * z[1], sd_th * z[2]])

    # --------------------------------------------------------------- sensing
    def _percept_id(self, name: str, taken: set[str] | None = None) -> str:
        pid = self._ids.get(name) if self.stable_ids else None
        if pid is not None and taken is not None and pid in taken:
            # the pipeline cut this object in two: the oracle's id goes to one part only
            pid = f"s{len(self._names) + 1}"
            self._names[pid] = name
            return pid
        if pid is None:
            pid = f"s{len(self._ids) + 1}" if self.stable_ids else f"d{len(self._names) + 1}"
            self._ids[name] = pid
            self._names[pid] = name
        return pid

    def look(self, target: str | None = None) -> list[Percept]:
        """Run the camera from the current pose (paper ``(look-at pi2)`` with a target).

        With ``target`` (a percept id seen before) the robot first turns to
        face that percept's last estimated position. Returns one vision percept
        per detected object: ``shape`` and ``color`` (certain values, possibly
        confused), ``mark = t`` when a mark is seen (absent otherwise: a mark
        not seen is unobserved, since it depends on the viewpoint), a 2-D
        position with covariance in the world frame of the believed pose,
        ``viewpoint`` = the current place (or ``None``), ``time`` = the clock,
        and ``measurement`` = the bearing and range the detector measured from
        the robot (stamped :attr:`pose_stamp`; the turn to a target is an
        odometry step of its own, so its percepts carry the new stamp).
        Moving objects are first advanced to the clock (:meth:`World.advance`).
        """
        if target is not None:
            if target not in self._last:
                raise UnknownPerceptIdError(
                    f"cannot aim at {target!r}: not a percept seen before "
                    f"({', '.join(self._last) or 'nothing seen yet'})"
                )
            bel = self.believed_pose()
            p = self._last[target]
            z_odo = self._odometry_rng.standard_normal(3)
            start = self._true
            dt = self._turn_to(math.atan2(p[1] - bel[1], p[0] - bel[0]))
            self._step(start, 0.0, dt * self.config.turn_rate, z_odo)
        self._clock += self.config.look_time
        self.world.advance(self._clock)  # moving objects are where they are at the image's time
        view = cast(self.world, self._true, self.config.camera)
        believed = self.believed_pose()
        self._fov = self._field_of_view(believed)
        if self.perception == "cloud":
            dets = self._cloud_detections(view, believed)
        else:
            dets = detect(self.world, view, self.noise, self.rng, believed)
        self.last_view, self.last_detections = view, dets
        out = []
        taken: set[str] = set()
        for d in dets:
            pid = self._percept_id(d.name, taken)
            taken.add(pid)
            self._last[pid] = d.position
            props: dict[str, dict[str, float]] = {"shape": {d.shape: 1.0}, "color": {d.color: 1.0}}
            if d.mark_seen:
                props["mark"] = {"t": 1.0}
            meas = None
            if d.bearing_range_covariance is not None and d.range > 0:
                meas = RelativeMeasurement(
                    d.bearing, d.range, d.bearing_range_covariance, self.pose_stamp
                )
            out.append(
                Percept(
                    pid,
                    "vision",
                    props,
                    d.position,
                    d.covariance,
                    frozenset() if d.mark_seen else frozenset({"mark"}),
                    self._at,
                    self._clock,
                    measurement=meas,
                )
            )
        return out

    def _cloud_detections(self, view: View, believed: Pose) -> list[Detection]:
        """One look through the RGB-D camera and the point-cloud pipeline.

        The pipeline sees the cloud and the robot's map (the furniture discs of
        the field of view and the rooms' walls, in the believed robot frame) and
        nothing else. Each percept is
        then scored against the ground truth: the object most of its points came
        from is its :attr:`Detection.name`, and a percept of no object's points
        (a fragment of a wall or of furniture) is named ``no-object-<k>``
        (:meth:`truth` gives :data:`NO_OBJECT` for it).
        """
        cam = self.config.camera
        if self._pipeline is None:
            n = self.noise
            self._pipeline = CloudPerception(
                cam.focal,
                robot_from_camera(cam.mount_height, cam.tilt),
                position=self._position_model or PositionModel.default(),
                min_visible_fraction=n.min_visible_fraction,
                mark_min_facing=n.mark_min_facing,
                max_range=n.max_range,
                depth_sd=(self.config.depth.sd0, self.config.depth.sd2),
            )
        marks = {i: o.mark.color for i, o in enumerate(self.world.objects) if o.mark is not None}
        frame = capture(view, self.rng, self.config.depth, marks)
        self.last_frame = frame
        c, s_ = math.cos(believed[2]), math.sin(believed[2])

        def local(x: float, y: float) -> tuple[float, float]:  # world -> believed robot frame
            dx, dy = x - believed[0], y - believed[1]
            return (c * dx + s_ * dy, -s_ * dx + c * dy)

        assert self._fov is not None
        furniture = [(*local(x, y), r) for x, y, r in self._fov.occluders]
        walls = []
        for room in self.world.rooms:
            if room.walls:
                corners = [(room.xmin, room.ymin), (room.xmax, room.ymin),
                           (room.xmax, room.ymax), (room.xmin, room.ymax)]  # fmt: skip
                for k in range(4):
                    walls.append((*local(*corners[k]), *local(*corners[(k + 1) % 4])))
        objects = view.objects.reshape(-1)[frame.pixels]
        loc_var = self.noise.localization_sd**2
        out = []
        map_sd = (self.noise.localization_sd, self.noise.localization_sd_theta)
        self.last_cloud_percepts = self._pipeline.percepts(frame.cloud, furniture, walls, map_sd)
        for p in self.last_cloud_percepts:
            own = objects[p.indices]
            own = own[own >= 0]
            if own.size:
                name = view.names[int(np.bincount(own).argmax())]
            else:
                self._ghosts += 1
                name = f"{NO_OBJECT.name}-{self._ghosts}"
            sr, sl = self._pipeline.position.sd(p.range)
            pos, cov = world_estimate(believed, p.range, p.bearing, sr, sl, loc_var)
            out.append(
                Detection(
                    name,
                    p.points,
                    p.mark_points,
                    p.visible_fraction,
                    p.shape,
                    p.color,
                    p.mark_seen,
                    p.range,
                    p.bearing,
                    pos,
                    cov,
                    p.covariance,
                )
            )
        return out

    def field_of_view(self) -> FieldOfView | None:
        """What the latest look could show (``None`` before the first look).

        The camera's cone from the pose the robot believed it had, out to the
        detector's ``max_range``, cut by what the robot's map knows: the walls of
        the room it believes it is in and the obstacles (as discs around their
        footprints). Nothing of the objects' ground truth goes into it.
        """
        return self._fov

    def _field_of_view(self, believed: Pose) -> FieldOfView:
        room = self.world.room_of(np.array(believed[:2]))
        region = (
            (room.xmin, room.ymin, room.xmax, room.ymax)
            if room is not None and room.walls
            else None
        )
        discs = tuple(
            (ob.x, ob.y, 0.5 * math.hypot(ob.size[0], ob.size[1])) for ob in self.world.obstacles
        )
        return FieldOfView(
            believed,
            math.radians(self.config.camera.hfov_deg),
            self.noise.max_range,
            region,
            discs,
        )

    def add_sensor(self, sensor: DataSensor) -> None:
        """Mount a sensor declared as data (``robot.sense(sensor.name, ...)`` runs it)."""
        self.data_sensors[sensor.name] = sensor

    def sense(self, sensor: str, name: str, targets: tuple[str, ...]) -> Percept | None:
        """Observe ``name`` of ``targets`` with ``sensor`` (the executor's ``sense`` task).

        * a mounted :class:`DataSensor` reads the first target's property when
          it is within reach (``None`` otherwise);
        * ``e-nose`` with ``odor`` is :meth:`smell`;
        * ``camera`` aims at the first target and looks: for a property, the
          target's percept (a property it does not show stays unobserved); for
          ``touching``, whether the two objects' contact is seen, which needs a
          view of the contact from the side (within 60 degrees of perpendicular
          to the line between the objects, both objects in the image); for a
          relation measured on positions (``near``), the second target's percept
          with its new position.
        """
        for t in targets:
            if t not in self._names:
                raise UnknownPerceptIdError(
                    f"cannot sense {name} of {t!r}: not a percept seen before"
                )
        data = self.data_sensors.get(sensor)
        if data is not None and data.reads == name:
            obj = self._seen(targets[0], f"sense {name} of")
            dist = float(np.linalg.norm(obj.xy - np.array(self._true[:2])))
            dist = max(dist - obj.kind.footprint_radius, 0.0)
            values = tuple(
                sorted({v for o in self.world.objects if (v := o.attribute(name)) is not None})
            )
            value = data.read(obj, dist, values, self.rng)
            self._clock += data.time
            if value is None:
                return None
            return Percept(
                targets[0], sensor, {name: {value: 1.0}}, viewpoint=self._at, time=self._clock
            )
        if sensor == "e-nose" and name == "odor":
            return self.smell(targets[0])
        if sensor != "camera":
            return None
        objs = [self._seen(t, f"sense {name} of") for t in targets]
        view = {self._names[p.id]: p for p in self.look(target=targets[0])}
        if len(targets) == 1:
            return view.get(objs[0].name)
        a, b = targets[0], targets[1]
        oa, ob = objs[0], objs[1]
        if name != "touching":
            return view.get(ob.name)
        u = float(self.rng.random())
        if oa.name not in view:
            return None
        if ob.name not in view:  # the image does not show the two together: no contact seen
            return Percept(a, "vision", {}, viewpoint=self._at, time=self._clock)
        gap = (
            float(np.linalg.norm(oa.xy - ob.xy))
            - oa.kind.footprint_radius
            - ob.kind.footprint_radius
        )
        contact = 0.5 * (oa.xy + ob.xy)
        line = (ob.xy - oa.xy) / max(float(np.linalg.norm(ob.xy - oa.xy)), 1e-9)
        sight = contact - np.array(self._true[:2])
        side_on = abs(float(line @ sight)) <= 0.5 * float(np.linalg.norm(sight))
        shown = "t" if gap <= 0.03 and side_on else "f"
        rates = self.contact_rates
        seen = u < rates.distribution(shown, ())["t"]
        return Percept(
            a,
            "vision",
            {},
            relations={("touching", b): 1.0} if seen else {},
            viewpoint=self._at,
            time=self._clock,
        )

    def smell(self, target: str) -> Percept:
        """Sample a perceived object with the e-nose (it must have been seen before).

        Returns a percept with the SAME id, modality ``"olfaction"``: with
        ``odor`` = the reported class (a certain value; the confusion matrix is
        :meth:`ElectronicNose.likelihood`) when the object's surface is within
        ``enose_range`` of the robot, and with ``odor`` unobserved otherwise.
        The clock advances by the e-nose's ``sample_time`` either way.
        """
        if target not in self._names:
            raise UnknownPerceptIdError(
                f"cannot smell {target!r}: not a percept seen before "
                f"({', '.join(self._names) or 'nothing seen yet'})"
            )
        obj = self._seen(target, "smell")
        dist = float(np.linalg.norm(obj.xy - np.array(self._true[:2]))) - obj.kind.footprint_radius
        enose = self.config.enose
        s = enose.sample(obj.odor, max(dist, 0.0), self.noise, self.rng)
        self._clock += enose.sample_time
        if not s.in_range or s.reported is None:
            return Percept(
                target,
                "olfaction",
                {},
                unobserved=frozenset({"odor"}),
                viewpoint=self._at,
                time=self._clock,
            )
        return Percept(
            target, "olfaction", {"odor": {s.reported: 1.0}}, viewpoint=self._at, time=self._clock
        )

    def within_reach(self, target: str) -> bool:
        """Whether a perceived object's surface is within ``enose_range`` of the robot.

        The e-nose's rule (:meth:`smell`), measured from the robot's true pose;
        it is also the reach of :meth:`turn_object`.
        """
        obj = self._seen(target, "reach")
        dist = float(np.linalg.norm(obj.xy - np.array(self._true[:2]))) - obj.kind.footprint_radius
        return max(dist, 0.0) <= self.noise.enose_range

    def turn_object(self, target: str) -> bool:
        """Turn a perceived object about its centre so that its mark faces the robot.

        The domain's ``(rotate ?y)``: within reach (:meth:`within_reach`, the
        rule of :meth:`smell`) the object's yaw is set (:meth:`World.set_pose`)
        so that its mark's outward normal points at the robot's true position;
        a look from here then sees the mark if there is one. An object without
        a mark keeps its pose. Handling takes ``RobotConfig.handle_time``
        seconds; out of reach nothing happens and no time passes.

        Parameters
        ----------
        target : str
            A percept id seen before.

        Returns
        -------
        bool
            True when the object was within reach (and handled), False otherwise.

        Raises
        ------
        UnknownPerceptIdError
            ``target`` was never seen.
        """
        if not self.within_reach(target):
            return False
        obj = self._seen(target, "turn")
        self._clock += self.config.handle_time
        if obj.mark is not None:
            rx, ry, _ = self._true
            facing = math.atan2(ry - float(obj.y), rx - float(obj.x))
            self.world.set_pose(
                obj.name, float(obj.x), float(obj.y), _wrap(facing - obj.mark.angle)
            )
        return True

    def _seen(self, target: str, what: str) -> WorldObject:
        """The object a task about percept ``target`` acts on.

        With fresh ids, the object nearest to where ``target`` was estimated to
        be (a real robot drives its e-nose or gripper to that estimate); with
        the stable-id oracle, the object that produced it.
        """
        if target not in self._names:
            raise UnknownPerceptIdError(
                f"cannot {what} {target!r}: not a percept seen before "
                f"({', '.join(self._names) or 'nothing seen yet'})"
            )
        if self.stable_ids and self.truth(target) is not NO_OBJECT:
            return self.truth(target)
        if target not in self._last or not self.world.objects:
            return self.truth(target)
        at = self._last[target][:2]
        return min(self.world.objects, key=lambda o: float(np.linalg.norm(o.xy - at)))


def _contact_rates() -> DetectionRates:
    """The camera's contact detection: the sensor model's ``touching`` numbers."""
    model = SensorModel.default()
    lik = model["touching"].likelihood if "touching" in model else DetectionRates(0.9, 0.02)
    if not isinstance(lik, DetectionRates):
        raise InvalidWorldError("the sensor model's touching must be a t/f detection")
    return lik
