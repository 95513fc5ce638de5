"""The gtsam record of a recovery's real observations (DESIGN.md: gtsam is the record).

The planner and the executor work on the compiled numpy belief (worlds and
weights), which is fast. The same observations also enter a gtsam
``DiscreteFactorGraph`` belief (:class:`belief.AnchorBelief`), built from the
same hypotheses, as likelihood factors whose tables come from the one sensor
model (:class:`belief.sensor_model.SensorModel`), whatever the observable: a
feature seen only from the place it faces (the mark), a property of an open
or closed domain (an odour, a colour, a weight class), a relation, or an
object looked for (``presence``). It is the evidence record a user can query
(marginals, the most probable hypothesis, the k best) and the cross-check of
the executor's belief: with the same model both give the same anchor
posterior (a test checks it).
"""

from __future__ import annotations

from collections.abc import Sequence

from belief.construct import belief_from_hypotheses
from belief.discrete import AnchorBelief
from belief.hypothesis_set import HypothesisSet, Viewpoints
from belief.observation import Observation
from belief.sensor_model import PRESENCE, Confusion, Detection, From, Likelihood, SensorModel
from belief.sensor_models import ObservationModel, mark_detector, object_detector

__all__ = ["BeliefRecord"]


class BeliefRecord:
    """Real observations of one recovery, entered into a gtsam belief.

    Parameters
    ----------
    hset : HypothesisSet
        The recovery's hypotheses (from :func:`belief.formulate`).
    viewpoints : sequence of str
        The places the hypotheses' ``*-visible-from`` / ``visible-from`` range over.
    model : SensorModel
        The sensors' likelihoods (the probabilistic mode's; ``model.perfect()``
        for the paper's).
    """

    def __init__(self, hset: HypothesisSet, viewpoints: Sequence[str], model: SensorModel) -> None:
        self.hset = hset
        self.model = model
        self.viewpoints = Viewpoints(tuple(viewpoints))
        self.belief: AnchorBelief = belief_from_hypotheses(hset)
        self.entered = 0
        self.stale: str | None = None
        """Why the record stopped: an action changed hidden state it holds as static."""

    def moved(self, action: str) -> None:
        """An action changed hidden fluents (``(rotate b1)``): the record stops here.

        Its variables are the hypotheses' hidden fluents at the start of the
        recovery; after an effect on them later observations concern another
        state, which this graph cannot hold, so they are no longer entered and
        :meth:`anchor_probability` is ``None`` (the executor's compiled belief,
        which progresses through effects, goes on deciding).
        """
        self.stale = self.stale or f"{action} changed hidden state"

    def factor(self, obs: Observation, place: str | None) -> tuple[ObservationModel, str] | None:
        """The observation model and outcome that ``obs`` (seen from ``place``) enters.

        ``None`` when the observation concerns no variable of this belief (a
        fluent every hypothesis agrees on), or no declared sensor reports it.
        """
        if not obs.args or place is None:
            return None
        registry = self.belief.registry
        if obs.name == "near!":
            return None  # a relation to a found object: entered by observe_relation
        o = self.model.by_observation(obs.name)
        if o is None:
            return None
        subject = obs.args
        d = o.likelihood
        if o.name == PRESENCE:
            if ("visible-from", subject[0]) not in registry:
                return None
            p_t = d.distribution("t", ())["t"]
            p_fa = d.distribution("f", ())["t"]
            return object_detector(
                subject[0], place, self.viewpoints.places, p_det=p_t, p_fa=p_fa
            ), obs.value
        if o.where is From.FACING:
            atom = (f"{o.name}-{self.viewpoints.fluent_name}", *subject)
            if atom not in registry:
                return None
            if len(subject) == 1:
                return mark_detector(
                    subject[0],
                    place,
                    self.viewpoints,
                    p_det=d.distribution("t", ())["t"],
                    p_fa=d.distribution("f", ())["t"],
                    prop=o.name,
                ), obs.value
            vals = self.viewpoints.hidden_values
            truths = ["t" if self.viewpoints.sees(place, v) else "f" for v in vals]
            return ObservationModel(
                f"{o.action} {' '.join(subject)} from {place}",
                (atom,),
                (vals,),
                ("t", "f"),
                o.table(truths, ("t", "f")),
            ), obs.value
        atom = (o.name, *subject)
        if atom not in registry:
            return None
        domain = self.hset.domain(atom)
        reports = _reports(o.likelihood, domain)
        z = obs.value if obs.value in reports else "other"
        if z not in reports:
            return None
        return ObservationModel(
            f"{o.action} {' '.join(subject)}", (atom,), (domain,), reports, o.table(domain, reports)
        ), z

    def observe(self, observations: Sequence[Observation], place: str | None) -> None:
        """Enter one action's observations (``(mark! pi2 = t)``...) seen from ``place``."""
        if self.stale is not None:
            return
        for obs in observations:
            if obs.name == "near!" and obs.args:
                # the found object is near candidate `value` (and, so, near no other one)
                target = obs.args[0]
                for atom in self.belief.registry.atoms():
                    if atom[0] == "near" and len(atom) == 3 and atom[2] == target:
                        degree = 1.0 if atom[1] == obs.value else 0.0
                        self.belief.observe_relation(
                            atom, degree, provenance=str(obs), strict=False
                        )
                self.entered += 1
                continue
            found = self.factor(obs, place)
            if found is None:
                continue
            model, z = found
            self.belief.observe(model, z, provenance=f"{obs} from {place}", strict=False)
            self.entered += 1

    def anchor_probability(self, symbol: str, x: str) -> float | None:
        """``P(anchor symbol = x)`` in the gtsam record (``None``: inconsistent or stale)."""
        if not self.belief.consistent or self.stale is not None:
            return None
        atom = ("anchor", symbol)
        if atom not in self.belief.registry:
            # every hypothesis gives the anchor the same value: no variable was needed
            values = {dict(w.facts).get(atom, "f") for w in self.hset.worlds()}
            return 1.0 if values == {x} else 0.0
        return float(self.belief.anchor_marginal(symbol).get(x, 0.0))


def _reports(likelihood: Likelihood, domain: tuple[str, ...]) -> tuple[str, ...]:
    """The reports a sensor gives about a fluent with this belief domain.

    A closed domain's classifier reports its values, a t/f feature ``t`` or
    ``f``, an open domain's classifier the belief's values (``other`` lumping
    the classes the hypotheses do not name), as the planner's outcomes do.
    """
    if isinstance(likelihood, Confusion):
        return likelihood.values
    if isinstance(likelihood, Detection):
        return ("t", "f")
    return domain
