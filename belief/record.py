"""The gtsam record of a recovery's real observations (DESIGN.md: gtsam is the record).

The planner and the executor work on the compiled numpy belief (worlds and
weights), which is fast. The same observations also enter a gtsam
``DiscreteFactorGraph`` belief (:class:`belief.AnchorBelief`), built from the
same hypotheses, as likelihood factors of belief's sensor models: the mark
detector for ``(mark! pi = ...)``, the electronic nose's confusion matrix for
``(odor! pi = ...)``, the object detector for ``(seen! s = ...)``. It is the
evidence record a user can query (marginals, the most probable hypothesis, the
k best) and the cross-check of the executor's belief: with the same noise
parameters both give the same anchor posterior (a test checks it).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from belief.construct import belief_from_hypotheses
from belief.discrete import AnchorBelief
from belief.hypothesis_set import HypothesisSet, Viewpoints
from belief.noise import ObservationNoise
from belief.sensor_models import enose, mark_detector, object_detector

__all__ = ["BeliefRecord"]


class BeliefRecord:
    """Real observations of one recovery, entered into a gtsam belief.

    Parameters
    ----------
    hset : HypothesisSet
        The recovery's hypotheses (from :func:`belief.formulate`).
    viewpoints : sequence of str
        The places the hypotheses' ``mark-visible-from`` / ``visible-from`` range over.
    noise : ObservationNoise
        Sensor error rates (the probabilistic mode's; perfect sensors for the paper's).
    odor_classes : sequence of str
        The substances the e-nose reports.
    """

    def __init__(
        self,
        hset: HypothesisSet,
        viewpoints: Sequence[str],
        noise: ObservationNoise,
        odor_classes: Sequence[str] = ("ethanol", "water", "vinegar", "ammonia", "coffee"),
    ) -> None:
        self.hset = hset
        self.noise = noise
        self.viewpoints = Viewpoints(tuple(viewpoints))
        self.belief: AnchorBelief = belief_from_hypotheses(hset)
        classes = list(dict.fromkeys(odor_classes))
        while len(classes) < noise.odor_classes:  # as many classes as the noise model assumes
            classes.append(f"odor-{len(classes)}")
        self.enose = enose(classes[: max(noise.odor_classes, 2)], noise.odor_accuracy)
        self.entered = 0

    def observe(self, observed: Mapping[str, str], place: str | None) -> None:
        """Enter one action's observed literals (``{"mark! pi2": "t"}``) seen from ``place``."""
        for key, value in observed.items():
            name, *args = key.split()
            if not args or place is None:
                continue
            target = args[0]
            if name == "mark!" and ("mark-visible-from", target) in self.belief.registry:
                model = mark_detector(
                    target,
                    place,
                    self.viewpoints,
                    p_det=self.noise.mark_detection,
                    p_fa=self.noise.mark_false_alarm,
                )
                self.belief.observe(
                    model, value, provenance=f"{key} = {value} from {place}", strict=False
                )
            elif name == "odor!" and ("odor", target) in self.belief.registry:
                domain = self.hset.domain(("odor", target))
                model = self.enose.model_for(target, domain)
                z = value if value in model.outcomes else "other"
                if z in model.outcomes:
                    self.belief.observe(model, z, provenance=f"{key} = {value}", strict=False)
            elif name == "seen!" and ("visible-from", target) in self.belief.registry:
                model = object_detector(
                    target,
                    place,
                    self.viewpoints.places,
                    p_det=self.noise.object_detection,
                    p_fa=0.0,
                )
                self.belief.observe(
                    model, value, provenance=f"{key} = {value} from {place}", strict=False
                )
            elif name == "near!":
                # the found object is near candidate `value` (and, so, near no other one)
                for atom in self.belief.registry.atoms():
                    if atom[0] == "near" and len(atom) == 3 and atom[2] == target:
                        degree = 1.0 if atom[1] == value else 0.0
                        self.belief.observe_relation(
                            atom, degree, provenance=f"{key} = {value}", strict=False
                        )
            else:
                continue
            self.entered += 1

    def anchor_probability(self, symbol: str, x: str) -> float | None:
        """``P(anchor symbol = x)`` in the gtsam record (``None`` when it is inconsistent)."""
        if not self.belief.consistent:
            return None
        atom = ("anchor", symbol)
        if atom not in self.belief.registry:
            # every hypothesis gives the anchor the same value: no variable was needed
            values = {dict(w.facts).get(atom, "f") for w in self.hset.worlds()}
            return 1.0 if values == {x} else 0.0
        return float(self.belief.anchor_marginal(symbol).get(x, 0.0))
