"""Sensor noise in the planner's observation model (the library's probabilistic mode).

The paper's domain is logical: ``(look-at pi2)`` observes ``(mark! pi2 = t)``
exactly when the mark is there and visible from the robot's place. Its
failures came from wrong perceptual data (§5): marks missed or reflections
seen as marks, odors misclassified by the e-nose, objects not detected. The
probabilistic mode keeps the same domain and spreads each noise-free outcome
over what a real sensor reports, with the probabilities of an
:class:`ObservationNoise`. The planner then knows that one look can be wrong
and that repeating it helps, and it anchors only when the anchor's
probability reaches the confidence threshold.

The transformation is applied to each ground action's outcome table when the
problem is compiled (:class:`planning.grounding.CompiledProblem` with
``noise=``): an outcome with literals ``L`` and weight ``w(world)`` becomes the
outcomes ``L'`` with weight ``w(world) * P(L' | L)``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from anchoring.sexpr import SList, parse_one
from belief.errors import InvalidNoiseError

__all__ = ["ObservationNoise", "noisy_outcomes"]


@dataclass(frozen=True, slots=True)
class ObservationNoise:
    """How often each observation of the anchoring domain is wrong.

    Defaults come from the simulated sensors' physics (``sensors.noise``):
    a mark that faces the camera is detected 90% of the time (small, far or
    partly occluded marks are missed), a reflection is taken for a mark 2%
    of the time, an object in view is detected 95% of the time, and the
    e-nose names the right one of its 5 substances 90% of the time.

    Attributes
    ----------
    mark_detection, mark_false_alarm : float
        ``P(mark! = t | mark visible)`` and ``P(mark! = t | no visible mark)``.
    object_detection : float
        ``P(seen! = t | object visible)`` (no false alarms for whole objects).
    odor_accuracy : float
        ``P(odor! = o | odor o)``.
    odor_classes : int
        Number of substances the e-nose distinguishes (errors spread evenly).
    """

    mark_detection: float = 0.9
    mark_false_alarm: float = 0.02
    object_detection: float = 0.95
    odor_accuracy: float = 0.9
    odor_classes: int = 5

    def __post_init__(self) -> None:
        for name in ("mark_detection", "mark_false_alarm", "object_detection", "odor_accuracy"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float | np.integer | np.floating):
                raise InvalidNoiseError(f"ObservationNoise.{name} = {v!r} is not a number")
            if not 0.0 <= v <= 1.0:
                raise InvalidNoiseError(f"ObservationNoise.{name} = {v} is not a probability")
        if self.mark_detection <= self.mark_false_alarm:
            raise InvalidNoiseError(
                "ObservationNoise.mark_detection must exceed mark_false_alarm,"
                " or looks tell nothing"
            )
        k = self.odor_classes
        if isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 2:
            raise InvalidNoiseError(
                f"ObservationNoise.odor_classes = {k!r} must be an integer of at least 2"
            )

    @classmethod
    def perfect(cls) -> ObservationNoise:
        """No noise: every observation is right (the paper's model)."""
        return cls(1.0, 0.0, 1.0, 1.0, 5)


def _parse(lit: str) -> tuple[str, str, str]:
    node = parse_one(lit, "<observation>")
    assert isinstance(node, SList)
    texts = [str(x) for x in node.items]
    eq = texts.index("=")
    return texts[0], " ".join(texts[1:eq]), " ".join(texts[eq + 1 :])


def _text(name: str, args: str, value: str) -> str:
    return f"({name} {args} = {value})" if args else f"({name} = {value})"


def noisy_outcomes(
    literals: tuple[str, ...], values: Mapping[str, Sequence[str]], noise: ObservationNoise
) -> list[tuple[tuple[str, ...], float]]:
    """What a noisy sensor may report for a noise-free outcome, with probabilities.

    Parameters
    ----------
    literals : tuple of str
        The noise-free outcome, e.g. ``("(mark! pi2 = f)",)`` or
        ``("(seen! b1 = t)", "(near! b1 = pi1)")``.
    values : dict of str to sequence of str
        For each observed fluent instance (``"odor! pi3"``), the values its
        outcomes take in this action (``("ethanol", "other")``).
    noise : ObservationNoise
        The error rates.

    Returns
    -------
    list of (tuple of str, float)
        Reported outcomes and their probabilities (summing to 1).
    """
    if not literals:
        return [((), 1.0)]
    name, args, value = _parse(literals[0])
    rest = literals[1:]
    if name == "mark!":
        p_t = noise.mark_detection if value == "t" else noise.mark_false_alarm
        out = [((_text(name, args, "t"), *rest), p_t), ((_text(name, args, "f"), *rest), 1 - p_t)]
    elif name == "seen!":
        if value != "t":
            return [(literals, 1.0)]
        # a miss reports only (seen! s = f): where the object is near is not observed then
        out = [
            (literals, noise.object_detection),
            ((_text(name, args, "f"),), 1 - noise.object_detection),
        ]
    elif name == "odor!":
        vals = list(values.get(f"{name} {args}", (value,)))
        if value not in vals:
            vals.append(value)
        out = []
        k = noise.odor_classes
        for r in vals:
            # "other" lumps the k-1 substances that are not the described one
            if r == value:
                p = (
                    noise.odor_accuracy
                    if value != "other"
                    else 1 - (1 - noise.odor_accuracy) / (k - 1)
                )
            elif value == "other":
                p = (1 - noise.odor_accuracy) / (k - 1)
            elif r == "other":
                p = 1 - noise.odor_accuracy
            else:
                p = (1 - noise.odor_accuracy) / (k - 1)
            out.append(((_text(name, args, r), *rest), p))
        total = sum(p for _, p in out)
        out = [(lits, p / total) for lits, p in out]
    else:
        return [(literals, 1.0)]
    return [(lits, p) for lits, p in out if p > 0.0]
