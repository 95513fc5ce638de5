"""The paper's four experimental setups as seeded scenario generators (paper §5, Table 1).

* ``"a"`` :func:`cups` -- 2-5 green cups with different substances, find "the
  green cup that smells of ethanol" (complementary sensors);
* ``"b"`` :func:`gas_bottles` -- 2-4 identical gas bottles, ``gb-b`` marked on
  one side, rearranged while the robot is away (:meth:`Scenario.rearrange`);
* ``"c1"`` :func:`near_occluded` -- "the green garbage can near the red ball",
  the ball hidden behind one of two cans;
* ``"c2"`` :func:`near_mark` -- "... near the red ball with a mark", one can,
  the ball's mark turned away;
* ``"d"`` :func:`multiple` -- three known garbage cans to inspect, then home.

Beside Table 1's, the Track setups (:mod:`sensors.scenarios.tracking`,
:data:`TRACKING`), each with its script of looks (:meth:`Scenario.looks`):

* ``"moved-cup"`` :func:`moved_cup` -- a cup moved while the robot looks
  elsewhere, a look-alike cup nearby;
* ``"rolling-ball"`` :func:`rolling_ball` -- a ball rolling at constant velocity.

:func:`make_scenario` picks one by name. All take an explicit
:class:`numpy.random.Generator`: the same seed gives the same world, robot
noise and percepts.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sensors.errors import InvalidWorldError
from sensors.noise import SensorNoise
from sensors.robot import RobotConfig
from sensors.scenarios.base import Look, Scenario, Target
from sensors.scenarios.bottles import gas_bottles
from sensors.scenarios.cups import cups
from sensors.scenarios.multiple import multiple
from sensors.scenarios.relations import near_mark, near_occluded
from sensors.scenarios.tracking import TRACKING, moved_cup, rolling_ball

__all__ = [
    "FAMILIES",
    "TRACKING",
    "Look",
    "Scenario",
    "Target",
    "cups",
    "gas_bottles",
    "make_scenario",
    "moved_cup",
    "multiple",
    "near_mark",
    "near_occluded",
    "rolling_ball",
]

FAMILIES = ("a", "b", "c1", "c2", "d")
"""The names of Table 1's setups (:func:`make_scenario` also accepts :data:`TRACKING`)."""


def make_scenario(
    family: str,
    n: int | None,
    rng: np.random.Generator,
    noise: SensorNoise | None = None,
    config: RobotConfig | None = None,
    **options: Any,
) -> Scenario:
    """Generate one of the paper's setups, or a Track setup.

    Parameters
    ----------
    family : {"a", "b", "c1", "c2", "d", "moved-cup", "rolling-ball"}
        The setup (Table 1's rows, or :data:`TRACKING`).
    n : int or None
        Number of cups (a: 2-5) or gas bottles (b: 2-4); ``None`` draws it from
        ``rng``. Must be ``None`` for the others.
    rng : numpy.random.Generator
        Source of the layout and (through a spawned child) of the robot's noise.
    noise, config : optional
        Sensor noise and robot configuration.
    **options
        Passed to the generator (``target_odor=`` for a, ``color=`` for b,
        ``with_mark=`` / ``mark_visible_at_start=`` for c2, ``mark_hidden=`` /
        ``ball_hidden=`` for d, ``shift=`` / ``away=`` / ``away_looks=`` for
        moved-cup, ``speed=`` / ``looks=`` / ``period=`` for rolling-ball).
    """
    if not isinstance(rng, np.random.Generator):
        raise InvalidWorldError("make_scenario needs a numpy.random.Generator")
    if family == "a":
        return cups(n, rng, noise, config, **options)
    if family == "b":
        return gas_bottles(n, rng, noise, config, **options)
    fixed = {
        "c1": near_occluded,
        "c2": near_mark,
        "d": multiple,
        "moved-cup": moved_cup,
        "rolling-ball": rolling_ball,
    }
    if family in fixed:
        if n is not None:
            raise InvalidWorldError(f"setup {family!r} has a fixed number of objects; pass n=None")
        return fixed[family](rng, noise, config, **options)
    known = ", ".join((*FAMILIES, *TRACKING))
    raise InvalidWorldError(f"unknown setup {family!r}: choose one of {known}")
