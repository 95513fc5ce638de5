"""The gtsam record of a recovery's real observations: the belief that decides (DESIGN.md).

Every real observation of a recovery enters a gtsam ``DiscreteFactorGraph``
belief (:class:`belief.AnchorBelief`), built from the recovery's hypotheses, as
a likelihood factor whose table comes from the one sensor model
(:class:`belief.sensor_model.SensorModel`), whatever the observable: a feature
seen only from the place it faces (the mark), a property of an open or closed
domain (an odour, a colour, a weight class), a relation, or an object looked
for (``presence``).

The record is what the recovery decides from (issue 12): its posterior over
the hypotheses' worlds is the product of the graph's factors evaluated by gtsam
at each world (:meth:`BeliefRecord.world_masses`), normalized. The recovery
loop reads from it the anchor's probability against the confidence
(:meth:`BeliefRecord.anchor_probability`) and the belief every replan starts
from, over the compiled planning problem's worlds
(:meth:`BeliefRecord.world_weights`). Only evaluation at assignments is used,
never elimination, so the hard zeros of the paper's perfect sensor model are
fine: a world they rule out has mass 0.

The planner's search keeps its numpy arrays for imagined observations
(:mod:`planning.progression`); the numpy progression of the same real
observations gives the same weights to 1e-9 (tests cross-check the two).

The record is probabilistic. It stops (:attr:`BeliefRecord.stale`) when an
action changes hidden state it holds as static (``(rotate ?y)``), or when an
observation it has no factor for tells worlds apart: from then on the
executor's numpy progression decides.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from belief.construct import belief_from_hypotheses, chain_values
from belief.discrete import AnchorBelief
from belief.errors import BeliefError, InconsistentEvidence
from belief.hypothesis_set import HypothesisSet, Viewpoints
from belief.keys import Atom
from belief.observation import Observation
from belief.sensor_model import PRESENCE, Confusion, Detection, From, Likelihood, SensorModel
from belief.sensor_models import ObservationModel, mark_detector, object_detector
from belief.weighted import WeightedWorld
from belief.worlds import FloatArray, FluentKey, WorldTable

__all__ = ["BeliefRecord", "WorldFacts", "same_names"]

WorldFacts = Callable[[Mapping[Atom, str]], Mapping[FluentKey, str]]
"""How a world of the hypotheses reads in a compiled problem's terms (its table's fluents)."""


def same_names(world: Mapping[Atom, str]) -> dict[FluentKey, str]:
    """The default :data:`WorldFacts`: ``("mark", "pi2")`` is the table's ``("mark", ("pi2",))``."""
    return {(a[0], tuple(a[1:])): v for a, v in world.items()}


class BeliefRecord:
    """Real observations of one recovery, entered into a gtsam belief that decides.

    Parameters
    ----------
    hset : HypothesisSet
        The recovery's hypotheses (from :func:`belief.formulate`).
    viewpoints : sequence of str
        The places the hypotheses' ``*-visible-from`` / ``visible-from`` range over.
    model : SensorModel
        The sensors' likelihoods (the probabilistic mode's; ``model.perfect()``
        for the paper's).
    facts : callable, optional
        How a world of ``hset`` reads in the compiled problem's terms, for
        :meth:`world_weights` (default :func:`same_names`; the recovery domain
        writes a missing object's relation as ``seen-near``, see
        :func:`planning.recovery.formulation.world_facts`).
    """

    def __init__(
        self,
        hset: HypothesisSet,
        viewpoints: Sequence[str],
        model: SensorModel,
        facts: WorldFacts | None = None,
    ) -> None:
        self.hset = hset
        self.model = model
        self.viewpoints = Viewpoints(tuple(viewpoints))
        self.belief: AnchorBelief = belief_from_hypotheses(hset)
        self.entered = 0
        self.stale: str | None = None
        """Why the record stopped deciding (``None`` while it decides)."""
        self.facts: WorldFacts = facts or same_names
        self.worlds: tuple[WeightedWorld, ...] = tuple(hset.worlds())
        """The hypotheses' worlds: the support of the record's joint (and of its prior)."""
        self._values: list[Any] | None = None
        self._masses: FloatArray | None = None
        self._split: tuple[WorldTable, FloatArray] | None = None

    def stop(self, reason: str) -> None:
        """The record stops deciding: the executor's numpy progression goes on from its posterior.

        Observations are no longer entered, :meth:`anchor_probability` is
        ``None`` and :meth:`world_weights` raises :class:`BeliefError`.
        """
        self.stale = self.stale or reason

    def moved(self, action: str) -> None:
        """An action changed hidden fluents (``(rotate b1)``): the record stops here.

        Its variables are the hypotheses' hidden fluents at the start of the
        recovery; after an effect on them later observations concern another
        state, which this graph cannot hold, so it stops (:meth:`stop`) and the
        executor's compiled belief, which progresses through effects, decides
        from then on.
        """
        self.stop(f"{action} changed hidden state")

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

    def unheld(self, observations: Sequence[Observation], place: str | None) -> list[Observation]:
        """The observations that :meth:`observe` would not enter (no variable, no sensor)."""
        registry = self.belief.registry
        out = []
        for obs in observations:
            if obs.name == "near!" and obs.args:
                held = any(a[0] == "near" and a[2:] == obs.args[:1] for a in registry.atoms())
            else:
                held = self.factor(obs, place) is not None
            if not held:
                out.append(obs)
        return out

    def observe(self, observations: Sequence[Observation], place: str | None) -> None:
        """Enter one action's observations (``(mark! pi2 = t)``...) seen from ``place``.

        Nothing happens once the record is :attr:`stale`.

        Raises
        ------
        InconsistentEvidence
            The observations leave no world of the hypotheses with a positive
            mass; the record is left as it was before them.
        """
        if self.stale is not None:
            return
        before, entered = self.belief.copy(), self.entered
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
        if self.entered == entered:
            return
        self._masses = None
        if not self.world_masses().sum() > 0.0:
            self.belief, self.entered, self._masses = before, entered, None
            seen = " ".join(map(str, observations))
            raise InconsistentEvidence(
                f"{seen} from {place} rules out every hypothesis of the record",
                tuple(map(str, observations)),
            )

    def world_masses(self) -> FloatArray:
        """The graph's unnormalized product at each world of :attr:`worlds` (gtsam's evaluation).

        Each world assigns every fluent of the hypotheses; the chain fluents of
        a missing object's many candidates (:func:`belief.construct.chain_values`)
        are functions of them. gtsam evaluates the product of every factor at
        that assignment (``DiscreteFactorGraph(values)``): no elimination, so a
        likelihood of 0 (the perfect sensor model) gives a world mass 0.
        Computed once per observation.
        """
        if self._masses is None:
            graph = self.belief.graph()
            self._masses = np.array([graph(v) for v in self._assignments()], dtype=np.float64)
        return self._masses

    def _assignments(self) -> list[Any]:
        """One ``gtsam.DiscreteValues`` per world of :attr:`worlds` (built once)."""
        if self._values is None:
            import gtsam

            out = []
            for w in self.worlds:
                full = {**w.facts, **chain_values(self.belief, self.hset, w.facts)}
                values = gtsam.DiscreteValues()
                for var in self.belief.registry:
                    if var.atom not in full:
                        raise BeliefError(
                            f"the world {w.to_ptl()} gives no value to the record's fluent "
                            f"({' '.join(var.atom)})"
                        )
                    values[var.key] = var.index(full[var.atom])
                out.append(values)
            self._values = out
        return self._values

    def _posterior(self) -> FloatArray:
        """:meth:`world_masses` normalized (raises when the record stopped or holds no world)."""
        if self.stale is not None:
            raise BeliefError(f"the record no longer decides: {self.stale}")
        m = self.world_masses()
        total = float(m.sum())
        if not total > 0.0:
            raise InconsistentEvidence(
                "no hypothesis of the record is consistent with the observations"
            )
        out: FloatArray = m / total
        return out

    def world_weights(self, table: WorldTable) -> FloatArray:
        """The record's posterior over the worlds of a compiled problem's table.

        Each world of :attr:`worlds` is written in the table's terms
        (:attr:`facts`) and its normalized mass goes to the table's worlds that
        agree with it on those fluents. A table can hold fluents the record has
        no variable for (an instance a hidden effect assigns, hidden in every
        world with its initial value; the worlds such effects reach, which have
        prior 0): the record says nothing about them, so its mass is shared
        among those agreeing worlds as the table's prior shares it (the prior's
        conditional of the rest given the record's fluents). That is exact while
        no observation the record does not hold tells those worlds apart: until
        an effect on hidden state, after which the record is :attr:`stale`.

        Returns
        -------
        ndarray, shape (table.n_worlds,)
            Probabilities summing to 1.

        Raises
        ------
        BeliefError
            The record is stale, or a world of the hypotheses is not in the
            table (a table of another problem).
        InconsistentEvidence
            No world of the record has a positive mass.
        """
        post = self._posterior()
        out: FloatArray = post @ self._split_over(table)
        return out

    def _split_over(self, table: WorldTable) -> FloatArray:
        """``S[r, i]``: the part of record world ``r``'s mass that goes to table world ``i``."""
        if self._split is not None and self._split[0] is table:
            return self._split[1]
        written = [self.facts(w.facts) for w in self.worlds]
        held = list(dict.fromkeys(k for f in written for k in f))
        missing = [k for k in held if not table.is_hidden(k)]
        if missing:
            raise BeliefError(
                f"the table has no fluent {missing[0]}: it is not a table of these hypotheses"
            )
        sub = table.matrix[:, [table.columns[k] for k in held]]
        code = {v: i for i, v in enumerate(table.values)}
        prior = np.asarray(table.prior, dtype=np.float64)
        split = np.zeros((len(self.worlds), table.n_worlds))
        for r, (w, f) in enumerate(zip(self.worlds, written, strict=True)):
            row = np.array([code.get(f.get(k, table.values[0]), -1) for k in held])
            rows = np.flatnonzero((sub == row).all(axis=1))
            share = prior[rows]
            if not share.sum() > 0.0:
                raise BeliefError(
                    f"the hypothesis world {w.to_ptl()} is not a world of the table "
                    "(with a positive prior): it is not a table of these hypotheses"
                )
            split[r, rows] = share / share.sum()
        self._split = (table, split)
        return split

    def anchor_probability(self, symbol: str, x: str) -> float | None:
        """``P(anchor symbol = x)`` in the record (``None`` once it is stale).

        The mass of the worlds where ``symbol`` is anchored to ``x`` (a world
        with no ``(anchor symbol)`` fluent gives it ``f``).

        Raises
        ------
        InconsistentEvidence
            No world of the record has a positive mass.
        """
        if self.stale is not None:
            return None
        post = self._posterior()
        atom = ("anchor", symbol)
        mask = np.array([w.facts.get(atom, "f") == x for w in self.worlds])
        return float(post[mask].sum())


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
