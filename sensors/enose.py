"""The electronic nose (paper §5: a commercial Cyranose on Pippi).

The e-nose samples the air at the robot's inlet, so it senses an object only
when the robot is close to it (``SensorNoise.enose_range`` from the robot's
centre to the object's surface). It classifies the sample into one of a fixed
set of odour classes with a confusion matrix whose diagonal is
``SensorNoise.enose_accuracy`` (the rest spread evenly over the other
classes); an odourless object smells of ``"none"`` (clean air). Sampling takes
time: :attr:`ElectronicNose.sample_time` seconds (inhale, hold, purge), the
action's cost.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from sensors.errors import InvalidWorldError
from sensors.noise import SensorNoise

__all__ = ["DEFAULT_ODORS", "NO_ODOR", "ElectronicNose", "Sniff"]

NO_ODOR = "none"
"""The class an odourless object (or clean air) is reported as."""

DEFAULT_ODORS = ("ethanol", "water", "vinegar", "ammonia", "coffee", NO_ODOR)
"""The substances of setup (a), plus clean air."""


@dataclass(frozen=True, slots=True)
class Sniff:
    """One e-nose sample: the reported class, or nothing when out of range."""

    in_range: bool
    reported: str | None
    distance: float


@dataclass(frozen=True, slots=True)
class ElectronicNose:
    """A confusion-matrix odour classifier with a short range.

    Parameters
    ----------
    classes : sequence of str
        The odour classes it distinguishes (``"none"`` is added if missing).
    sample_time : float
        Seconds one sample takes (Cyranose: about 10 s of sampling plus purge).
    """

    classes: tuple[str, ...] = DEFAULT_ODORS
    sample_time: float = 20.0
    _index: dict[str, int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        cl = tuple(dict.fromkeys(self.classes))
        if NO_ODOR not in cl:
            cl = (*cl, NO_ODOR)
        if len(cl) < 2:
            raise InvalidWorldError("an e-nose needs at least one odour class besides 'none'")
        if not self.sample_time >= 0:
            raise InvalidWorldError(f"e-nose sample_time must be >= 0, got {self.sample_time}")
        object.__setattr__(self, "classes", cl)
        object.__setattr__(self, "_index", {c: i for i, c in enumerate(cl)})

    def confusion(self, accuracy: float) -> np.ndarray:
        """The confusion matrix ``P(reported = j | true = i)``, shape (K, K)."""
        k = len(self.classes)
        off = (1.0 - accuracy) / (k - 1)
        m = np.full((k, k), off)
        np.fill_diagonal(m, accuracy)
        return m

    def likelihood(self, reported: str, accuracy: float) -> dict[str, float]:
        """``P(reported | true = c)`` for every class ``c`` (for the belief layer)."""
        j = self._class(reported)
        col = self.confusion(accuracy)[:, j]
        return {c: float(col[i]) for i, c in enumerate(self.classes)}

    def _class(self, odor: str | None) -> int:
        key = NO_ODOR if odor is None else odor
        try:
            return self._index[key]
        except KeyError:
            raise InvalidWorldError(
                f"odour {key!r} is not one of the e-nose's classes {', '.join(self.classes)}"
            ) from None

    def sample(
        self, true_odor: str | None, distance: float, noise: SensorNoise, rng: np.random.Generator
    ) -> Sniff:
        """Sample an object whose surface is ``distance`` metres from the robot.

        Always draws one uniform number from ``rng`` (in range or not), so the
        random stream does not depend on the geometry.
        """
        u = float(rng.random())
        if distance > noise.enose_range:
            return Sniff(False, None, float(distance))
        row = self.confusion(noise.enose_accuracy)[self._class(true_odor)]
        j = int(np.searchsorted(np.cumsum(row), u * row.sum(), side="right"))
        return Sniff(True, self.classes[min(j, len(self.classes) - 1)], float(distance))

    def check_odors(self, odors: Sequence[str | None]) -> None:
        """Raise :class:`InvalidWorldError` if any odour is not a class of this nose."""
        for o in odors:
            self._class(o)
