"""The simulated world of the paper's experiments (Broxvall et al., §5 "Experimental Evaluation").

Pippi, the paper's robot, had a colour camera and a commercial electronic
nose; its failures came mostly from wrong perception and sometimes from bad
self-localization. This package simulates all of it, each effect controlled by
a documented parameter (:class:`SensorNoise`) and an explicit
:class:`numpy.random.Generator`:

* :class:`World` (:mod:`sensors.world`, :mod:`sensors.objects`): rooms with
  named places (``r1_1``, ``r1_2``...), obstacles, and objects (garbage cans,
  gas bottles, cups, balls, boxes, user-defined kinds) with pose, colour, an
  optional mark on one side (its own thin mesh) and an odour; ground truth for
  scoring, and the visibility tables a planner's domain needs
  (:meth:`World.mark_visible_from`, :meth:`World.side_visible_from`,
  :meth:`World.visible_from`, :meth:`World.smellable_from`);
* the camera (:mod:`sensors.camera`): a pinhole camera by ray casting with
  open3d, turning each visible object into an :class:`anchoring.Percept`;
* the e-nose (:mod:`sensors.enose`): a short-range confusion-matrix odour
  classifier that takes time;
* :class:`SimulatedRobot` (:mod:`sensors.robot`): ``move_to``, ``look``,
  ``smell``, ``believed_pose``: the narrow interface the plan executor drives;
* the four setups, and the Track setups with moving objects (:mod:`sensors.scenarios`):
  :func:`make_scenario`;
* pictures (:mod:`sensors.plotting`): :func:`~sensors.plotting.plot_map`,
  :func:`~sensors.plotting.plot_view` and :func:`~sensors.plotting.plot_cloud`.

Importing :mod:`sensors` does not import open3d (about 1.4 s) or matplotlib:
they are imported where rays are cast and pictures drawn. It sets
``OPEN3D_DISABLE_WEB_VISUALIZER=true`` unless it is set already: open3d starts its
WebRTC visualizer, and prints that it does, when it is imported in a Jupyter kernel,
and the pictures here are drawn with matplotlib.
"""

import os

from sensors.camera import CameraModel, Detection, View
from sensors.enose import ElectronicNose, Sniff
from sensors.errors import (
    EmptyViewError,
    InvalidWorldError,
    ObjectOverlapError,
    PlaceInsideObjectError,
    SensorError,
    UnknownKindError,
    UnknownObjectError,
    UnknownPerceptIdError,
    UnknownPlaceError,
)
from sensors.noise import SensorNoise
from sensors.objects import (
    KINDS,
    Mark,
    ObjectKind,
    Obstacle,
    Place,
    Room,
    WorldObject,
    register_kind,
)
from sensors.plotting import plot_cloud, plot_map, plot_view
from sensors.robot import MoveReport, RobotConfig, SimulatedRobot
from sensors.scenarios import FAMILIES, TRACKING, Scenario, Target, make_scenario
from sensors.world import World

os.environ.setdefault("OPEN3D_DISABLE_WEB_VISUALIZER", "true")  # read when open3d is imported

__all__ = [
    "FAMILIES",
    "KINDS",
    "TRACKING",
    "CameraModel",
    "Detection",
    "ElectronicNose",
    "EmptyViewError",
    "InvalidWorldError",
    "Mark",
    "MoveReport",
    "ObjectKind",
    "ObjectOverlapError",
    "Obstacle",
    "Place",
    "PlaceInsideObjectError",
    "RobotConfig",
    "Room",
    "Scenario",
    "SensorError",
    "SensorNoise",
    "SimulatedRobot",
    "Sniff",
    "Target",
    "UnknownKindError",
    "UnknownObjectError",
    "UnknownPerceptIdError",
    "UnknownPlaceError",
    "View",
    "World",
    "WorldObject",
    "make_scenario",
    "plot_cloud",
    "plot_map",
    "plot_view",
    "register_kind",
]
