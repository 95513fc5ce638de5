"""Simulated sensors declared as data: a sensor that reads one ground-truth property.

Issue: a property that exists only in a user's data (a weight scale reading a
mass class, a close-up colour camera with its own lamp) must be recoverable
with no code change. :class:`DataSensor` simulates such a sensor from its
declaration alone: which property it reads (an object's ``attributes`` entry,
or ``shape``/``color``/``odor``), from how close, and with what true
likelihood (by default the sensor model's own numbers, from
:class:`belief.sensor_model.SensorModel`; another likelihood simulates a
mis-specified model). ``SimulatedRobot.sense`` runs it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from belief.sensor_model import Accuracy, Confusion, Detection, From, Likelihood, SensorModel
from sensors.errors import InvalidWorldError
from sensors.objects import WorldObject

__all__ = ["DataSensor"]


@dataclass(frozen=True, slots=True)
class DataSensor:
    """A simulated sensor that reads property ``reads`` of an object.

    Parameters
    ----------
    name : str
        The sensor's name, as the sensor model calls it (``scale``).
    reads : str
        The property it reports.
    likelihood : Likelihood
        ``P(report | true value)`` of the simulated sensor (its *true* noise).
    reach : float or None
        Largest distance (m) from the robot's centre to the object's surface
        at which it reads (``None``: from anywhere).
    time : float
        Seconds one reading takes.
    """

    name: str
    reads: str
    likelihood: Likelihood
    reach: float | None = 0.4
    time: float = 2.0

    def __post_init__(self) -> None:
        if self.reach is not None and not (np.isfinite(self.reach) and self.reach > 0):
            raise InvalidWorldError(f"sensor {self.name!r}: reach must be > 0, got {self.reach}")
        if not (np.isfinite(self.time) and self.time >= 0):
            raise InvalidWorldError(f"sensor {self.name!r}: time must be >= 0, got {self.time}")

    @classmethod
    def from_model(
        cls, model: SensorModel, reads: str, *, reach: float | None = 0.4, time: float = 2.0
    ) -> DataSensor:
        """The simulated sensor the model declares for ``reads``, with the model's noise."""
        o = model[reads]
        return cls(o.sensor, reads, o.likelihood, reach if o.where is From.NEAR else None, time)

    def read(
        self, obj: WorldObject, distance: float, values: tuple[str, ...], rng: np.random.Generator
    ) -> str | None:
        """One reading of ``obj`` at ``distance`` (m to its surface); ``None`` out of reach.

        ``values`` are the values of the property that the world's objects
        have: an open-domain sensor's errors are drawn among them.
        """
        u = float(rng.random())  # one draw per reading, whatever happens
        if self.reach is not None and distance > self.reach:
            return None
        true = obj.attribute(self.reads)
        if true is None:
            raise InvalidWorldError(f"object {obj.name!r} has no {self.reads!r} to read")
        lik = self.likelihood
        if isinstance(lik, Confusion | Detection):
            dist = lik.distribution(true, values)
        elif isinstance(lik, Accuracy):
            others = [v for v in values if v != true]
            dist = {true: lik.accuracy if others else 1.0}
            for v in others:
                dist[v] = (1.0 - lik.accuracy) / len(others)
        keys = list(dist)
        cdf = np.cumsum([dist[k] for k in keys])
        return keys[min(int(np.searchsorted(cdf, u * cdf[-1], side="right")), len(keys) - 1)]
