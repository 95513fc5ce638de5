"""The recovery with fresh percept ids per look (issue 12.5): percepts pile up, nothing crashes.

:class:`FreshIds` wraps the simulated robot so that every look renames every
percept ``{id}-{k}`` (``k`` counts the looks), as a real detector gives fresh
ids each frame, and maps the renamed ids back to the simulator's for aiming,
smelling, sensing, turning and scoring. On setup c1 (the ball hidden behind a
can) the accumulated percepts used to make the missing ball's ``visible-from``
conditional a dense table over ``2**n`` candidates: ``ValueError: maximum
supported dimension for an ndarray is currently 64``. Anchoring the right
object with fresh ids needs association (issue 12's other points). A whole c1
recovery with fresh ids is still too slow in the plan search over the piled-up
candidates to be a test (the belief no longer crashes: ``tests/belief/test_scale.py``);
the wrapper is shared with issue 12's Track tests (``tests/belief/test_track_scenarios.py``).
"""

from __future__ import annotations

import numpy as np

from sensors.scenarios import make_scenario

from ..fresh_ids import FreshIds


def test_fresh_ids_rename_every_look() -> None:
    sc = make_scenario("c1", None, np.random.default_rng(0))
    robot = FreshIds(sc.robot)
    first, second = robot.look(), robot.look()
    assert first and {p.id for p in first}.isdisjoint(p.id for p in second)
    assert all(robot.truth(p.id).name == sc.robot.truth(p.id.rsplit("-", 1)[0]).name
               for p in first)  # fmt: skip
