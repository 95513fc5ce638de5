"""The belief over anchoring hypotheses, recorded as a gtsam discrete factor graph.

Paper §4: the recovery planner's belief state is a set of hypotheses about
which perceived object is the requested one and about the unobserved
properties of the perceived objects. Here that belief is a product of
factors over discrete fluents:

* one variable per symbol, ``(anchor s)``, over its candidate percepts and
  ``f`` (no perceived object is s: the paper's ``(anchor s = f)``);
* latent variables per percept for unobserved properties (``(mark pi2)``,
  ``(mark-visible-from pi2)``, ``(odor pi3)``) and for relations that could
  not be established;
* structure factors tying ``(anchor s)`` to the hypotheses' formulas, priors
  from the matching degrees and position gating, pairwise mutual exclusion
  between symbols anchored at the same time;
* one likelihood factor per real observation, ``P(z | fluents)``: repeated
  looks at the same object multiply likelihoods on the same latent fluent,
  so they are not double counted as independent votes on the anchor.

The evidence is kept as plain data, :class:`Evidence` records ``(atoms,
table, provenance)``, so a belief can be copied, pickled and rebuilt in
another process; :meth:`AnchorBelief.graph` makes the gtsam graph from them
(gtsam graphs cannot be copied or pickled, engine notes §2.5). Tables are
scaled to a maximum of 1 (the posterior is unchanged, and products do not
underflow), and likelihoods on the same fluents are multiplied into one record.

Contradictory evidence never gives NaN: a strict observation that leaves no
consistent hypothesis raises :class:`~belief.errors.InconsistentEvidence`
and leaves the belief unchanged; a non-strict one records it, and the belief
then reports ``consistent == False`` ("no hypothesis is consistent") and
raises the same error from every query.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from anchoring._markdown import markdown_table
from belief.errors import BeliefError, InconsistentEvidence
from belief.keys import Atom, KeyRegistry, Variable, atom_text
from belief.sensor_models import ObservationModel

__all__ = ["AnchorBelief", "Evidence"]

NONE = "f"


@dataclass(frozen=True)
class Evidence:
    """One factor of the belief, as plain data.

    Attributes
    ----------
    atoms : tuple of atom
        The fluents, in the table's axis order.
    table : ndarray
        Non-negative values, shape = the fluents' cardinalities, max 1.
    provenance : tuple of str
        Where it came from (one entry per merged observation).
    kind : str
        ``"prior"``, ``"structure"``, ``"coupling"``, ``"exclusion"`` or
        ``"observation"``.
    """

    atoms: tuple[Atom, ...]
    table: np.ndarray
    provenance: tuple[str, ...]
    kind: str = "factor"


def _gtsam() -> Any:
    import gtsam

    return gtsam


class AnchorBelief:
    """A belief over anchoring hypotheses: the record of evidence, queried with gtsam.

    Parameters
    ----------
    registry : KeyRegistry, optional
        Shared variable registry (a fresh one by default).

    Examples
    --------
    >>> b = AnchorBelief()
    >>> _ = b.add_symbol("g1", ["pi1", "pi3"], prior=[1.0, 1.0], p_none=0.1)
    >>> [round(float(x), 3) for x in b.marginal(("anchor", "g1"))]
    [0.45, 0.45, 0.1]
    """

    def __init__(self, registry: KeyRegistry | None = None) -> None:
        self.registry = registry if registry is not None else KeyRegistry()
        self._evidence: list[Evidence] = []
        self._symbols: dict[str, Atom] = {}
        self._inconsistent: tuple[str, ...] | None = None
        self._marg: dict[Atom, np.ndarray] | None = None
        self._solver: Any = None

    # ------------------------------------------------------------- building
    @property
    def evidence(self) -> tuple[Evidence, ...]:
        """Every factor, in the order added."""
        return tuple(self._evidence)

    @property
    def symbols(self) -> tuple[str, ...]:
        """The symbols with an anchor variable."""
        return tuple(self._symbols)

    def declare(self, atom: Sequence[str], values: Sequence[str]) -> Variable:
        """Declare a fluent with its domain (idempotent)."""
        return self.registry.declare(atom, values)

    def add_symbol(
        self,
        symbol: str,
        candidates: Sequence[str],
        prior: Sequence[float] | np.ndarray | None = None,
        p_none: float = 0.1,
    ) -> Variable:
        """Add ``(anchor symbol)`` over ``candidates`` and ``f``, with a prior.

        ``prior`` gives weights of the candidates (matching degrees, gated
        position likelihoods); they are scaled to ``1 - p_none``, and ``f``
        keeps ``p_none`` > 0, so ruling out every candidate is never a
        contradiction.
        """
        if not 0.0 < p_none < 1.0:
            raise BeliefError(f"p_none must be in (0, 1), got {p_none}")
        w = np.ones(len(candidates)) if prior is None else np.asarray(prior, dtype=np.float64)
        if w.shape != (len(candidates),) or np.any(w < 0) or not np.all(np.isfinite(w)):
            raise BeliefError(f"prior of {symbol!r} must be {len(candidates)} weights >= 0")
        var = self.declare(("anchor", symbol), (*candidates, NONE))
        self._symbols[symbol] = var.atom
        tab = np.append(w / w.sum() * (1 - p_none) if w.sum() > 0 else w, p_none)
        self.add_factor([var.atom], tab, f"prior of {symbol}", kind="prior")
        return var

    def declare_symbol(self, symbol: str, candidates: Sequence[str]) -> Variable:
        """Declare ``(anchor symbol)`` over ``candidates`` and ``f`` without a prior factor."""
        var = self.declare(("anchor", symbol), (*candidates, NONE))
        self._symbols[symbol] = var.atom
        return var

    def add_anchor_likelihood(
        self, symbol: str, likelihood: Mapping[str, float], provenance: str
    ) -> Evidence:
        """Multiply ``P(anchor s = x)`` by per-value weights (e.g. position gating).

        ``likelihood`` maps candidate percept ids and ``f`` to non-negative
        weights; candidates it omits get 0 (gated out); ``f`` is required.
        """
        var = self.registry[self.anchor_atom(symbol)]
        if NONE not in likelihood:
            raise BeliefError(f"{provenance}: the likelihood of {symbol!r} needs an 'f' entry")
        unknown = set(likelihood) - set(var.values)
        if unknown:
            raise BeliefError(f"{provenance}: {sorted(unknown)} are not candidates of {symbol!r}")
        t = np.array([float(likelihood.get(v, 0.0)) for v in var.values])
        return self.add_factor([var.atom], t, provenance, kind="prior")

    def decided(self, symbol: str, threshold: float = 0.99) -> str | None:
        """The value of ``(anchor s)`` whose probability reaches ``threshold``, if any.

        The probabilistic reading of the paper's ``(nec (anchor s = x))``,
        the precondition of the ``(anchor s x)`` action.
        """
        for v, p in self.anchor_marginal(symbol).items():
            if p >= threshold:
                return v
        return None

    def anchor_atom(self, symbol: str) -> Atom:
        """``("anchor", symbol)``."""
        if symbol not in self._symbols:
            raise BeliefError(f"symbol {symbol!r} has no anchor variable")
        return self._symbols[symbol]

    def add_factor(
        self,
        atoms: Sequence[Atom],
        table: np.ndarray | Sequence[float],
        provenance: str,
        *,
        kind: str = "factor",
        strict: bool = False,
    ) -> Evidence:
        """Add a factor over declared fluents (axes in the order of ``atoms``)."""
        ats = tuple(tuple(a) for a in atoms)
        shape = tuple(self.registry[a].cardinality for a in ats)
        t = np.asarray(table, dtype=np.float64)
        if t.size != int(np.prod(shape, dtype=np.int64)):
            raise BeliefError(
                f"{provenance}: table has {t.size} entries, the fluents {ats} need {shape}"
            )
        t = t.reshape(shape)
        if len(set(ats)) != len(ats):
            raise BeliefError(f"{provenance}: a factor lists a fluent twice: {ats}")
        if not np.all(np.isfinite(t)) or np.any(t < 0):
            raise BeliefError(f"{provenance}: factor entries must be finite and >= 0")
        old = list(self._evidence)
        mx = float(t.max()) if t.size else 0.0
        if mx <= 0.0:
            ev = Evidence(ats, t.copy(), (provenance,), kind)
            self._evidence.append(ev)
            return self._contradiction(old, strict, (provenance,), "it rules out every value")
        t = t / mx
        ev = Evidence(ats, t, (provenance,), kind)
        if kind == "observation":
            for i, e in enumerate(self._evidence):
                if e.kind == "observation" and e.atoms == ats:
                    merged = e.table * t
                    m2 = float(merged.max())
                    ev = Evidence(
                        ats, merged / m2 if m2 > 0 else merged, (*e.provenance, provenance), kind
                    )
                    self._evidence[i] = ev
                    break
            else:
                self._evidence.append(ev)
        else:
            self._evidence.append(ev)
        self._marg = None
        if strict:
            try:
                self._compute_marginals()
            except InconsistentEvidence:
                return self._contradiction(old, strict, ev.provenance, "no hypothesis is left")
        return ev

    def _contradiction(
        self, old: list[Evidence], strict: bool, prov: tuple[str, ...], why: str
    ) -> Evidence:
        msg = f"inconsistent evidence ({'; '.join(prov)}): {why}"
        if strict:
            self._evidence = old
            self._marg = None
            raise InconsistentEvidence(msg, prov)
        self._inconsistent = prov
        self._marg = None
        return self._evidence[-1]

    def add_exclusion(self, a: str, b: str) -> None:
        """Two symbols are not anchored to the same percept (``f`` is shared)."""
        va, vb = self.registry[self.anchor_atom(a)], self.registry[self.anchor_atom(b)]
        t = np.ones((va.cardinality, vb.cardinality))
        for i, x in enumerate(va.values):
            if x != NONE and x in vb.values:
                t[i, vb.values.index(x)] = 0.0
        self.add_factor([va.atom, vb.atom], t, f"exclusion {a} / {b}", kind="exclusion")

    def exclude_all(self) -> None:
        """Mutual exclusion between every pair of symbols."""
        for a, b in itertools.combinations(self._symbols, 2):
            self.add_exclusion(a, b)

    def observe(
        self,
        model: ObservationModel,
        z: str | int,
        *,
        provenance: str | None = None,
        strict: bool = True,
    ) -> Evidence:
        """Enter a real observation as the likelihood factor ``P(z | parents)``.

        The factor is the model's gtsam ``DiscreteConditional``'s
        ``likelihood(z)``: a factor on the parents only, so repeated
        observations of the same fluent multiply on that fluent.

        Raises
        ------
        InconsistentEvidence
            (``strict``) nothing is consistent with it; the belief is unchanged.
        """
        model.check(self.registry)
        zi = model.outcome_index(z)
        prov = provenance or f"{model.name}: {model.outcomes[zi]}"
        lik = model.gtsam_likelihood(self.registry, zi)
        return self.add_factor(model.parents, lik, prov, kind="observation", strict=strict)

    def observe_relation(
        self,
        atom: Sequence[str],
        degree: float,
        *,
        provenance: str | None = None,
        strict: bool = True,
    ) -> Evidence:
        """Enter the measured degree of a relation fluent, e.g. ``(near pi1 b1)``.

        The degree (for ``near``, :func:`belief.landmarks.near_degree` from the
        positions and their covariances) is read as the likelihood of ``t``,
        its complement as that of ``f``: ``[degree, 1 - degree]``.
        """
        a = tuple(atom)
        var = self.registry[a]
        if var.values != ("t", "f"):
            raise BeliefError(f"({atom_text(a)}) is not a t/f relation fluent")
        d = float(degree)
        if not 0.0 <= d <= 1.0:
            raise BeliefError(f"relation degree {d} is not in [0, 1]")
        prov = provenance or f"({atom_text(a)}) measured {d:.3g}"
        return self.add_factor([a], [d, 1.0 - d], prov, kind="observation", strict=strict)

    def copy(self) -> AnchorBelief:
        """An independent copy (records are immutable and shared)."""
        out = AnchorBelief(self.registry.copy())
        out._evidence = list(self._evidence)
        out._symbols = dict(self._symbols)
        out._inconsistent = self._inconsistent
        out._marg = None if self._marg is None else dict(self._marg)
        out._solver = self._solver
        return out

    def __getstate__(self) -> dict[str, object]:
        return {"registry": self.registry, "evidence": self._evidence,
                "symbols": self._symbols, "inconsistent": self._inconsistent}  # fmt: skip

    def __setstate__(self, state: Mapping[str, Any]) -> None:
        self.registry = state["registry"]
        self._evidence = list(state["evidence"])
        self._symbols = dict(state["symbols"])
        self._inconsistent = state["inconsistent"]
        self._marg = None
        self._solver = None

    # ------------------------------------------------------------ queries
    @property
    def consistent(self) -> bool:
        """False when no hypothesis is consistent with the evidence (checked with gtsam)."""
        if self._inconsistent is None:
            try:
                self._compute_marginals()
            except InconsistentEvidence as err:
                self._inconsistent = err.provenance or ("evidence",)
        return self._inconsistent is None

    def graph(self) -> Any:
        """A new ``gtsam.DiscreteFactorGraph`` with every factor."""
        gtsam = _gtsam()
        g = gtsam.DiscreteFactorGraph()
        for e in self._evidence:
            keys = [self.registry[a].dkey for a in e.atoms]
            g.push_back(gtsam.DecisionTreeFactor(keys, e.table.ravel().tolist()))
        return g

    def _raise_if_inconsistent(self) -> None:
        if self._inconsistent is not None:
            raise InconsistentEvidence(
                f"no hypothesis is consistent with the evidence ({'; '.join(self._inconsistent)})",
                self._inconsistent,
            )

    def _compute_marginals(self) -> dict[Atom, np.ndarray]:
        """Solve once (``DiscreteMarginals``) and check consistency; marginals come lazily."""
        if self._marg is not None:
            return self._marg
        gtsam = _gtsam()
        atoms = [v.atom for v in self.registry if self._mentioned(v.atom)]
        try:
            solver = gtsam.DiscreteMarginals(self.graph())
        except RuntimeError as err:
            raise InconsistentEvidence(
                f"no hypothesis is consistent: {err}", self._provenances()
            ) from None
        self._solver = solver
        self._marg = {}
        if atoms:
            self._marginal_of(atoms[0])
        return self._marg

    def _marginal_of(self, a: Atom) -> np.ndarray:
        assert self._marg is not None
        if a not in self._marg:
            try:
                p = np.asarray(self._solver.marginalProbabilities(self.registry[a].dkey)).ravel()
            except RuntimeError as err:
                self._marg = None
                raise InconsistentEvidence(
                    f"no hypothesis is consistent: {err}", self._provenances()
                ) from None
            if not np.all(np.isfinite(p)) or p.sum() <= 0:
                self._marg = None
                raise InconsistentEvidence(
                    f"no hypothesis is consistent (marginal of ({atom_text(a)}))",
                    self._provenances(),
                )
            self._marg[a] = p
        return self._marg[a]

    def _provenances(self) -> tuple[str, ...]:
        return tuple(p for e in self._evidence if e.kind == "observation" for p in e.provenance)

    def _mentioned(self, atom: Atom) -> bool:
        return any(atom in e.atoms for e in self._evidence)

    def marginal(self, atom: Sequence[str]) -> np.ndarray:
        """``P(fluent)`` over its domain (a copy)."""
        if not self.consistent:
            self._raise_if_inconsistent()
        a = tuple(atom)
        var = self.registry[a]
        self._compute_marginals()
        if not self._mentioned(a):
            return np.full(var.cardinality, 1.0 / var.cardinality)
        return self._marginal_of(a).copy()

    def marginal_dict(self, atom: Sequence[str]) -> dict[str, float]:
        """``{value: probability}`` of one fluent."""
        var = self.registry[tuple(atom)]
        return dict(zip(var.values, (float(x) for x in self.marginal(atom)), strict=True))

    def marginals(self) -> dict[Atom, np.ndarray]:
        """Every fluent's marginal."""
        return {v.atom: self.marginal(v.atom) for v in self.registry}

    def anchor_marginal(self, symbol: str) -> dict[str, float]:
        """``P(anchor s = x)`` for each candidate and ``f``."""
        return self.marginal_dict(self.anchor_atom(symbol))

    def _assignment(self, values: Any) -> dict[Atom, str]:
        return {v.atom: v.values[int(values[v.key])] for v in self.registry}

    def mpe(self) -> dict[Atom, str]:
        """The most probable world (max-product)."""
        if not self.consistent:
            self._raise_if_inconsistent()
        try:
            x = self.graph().optimize()
        except RuntimeError as err:
            raise InconsistentEvidence(f"no hypothesis is consistent: {err}") from None
        return self._assignment(x)

    def k_best(self, k: int) -> list[tuple[float, dict[Atom, str]]]:
        """The ``k`` most probable worlds with their probabilities, best first.

        Lawler-Murty partitioning over ``optimize()`` calls (gtsam 4.3's
        ``DiscreteSearch`` crashed the interpreter on such graphs here, so it
        is not used). Costs about ``k * n_fluents`` MPE solves.
        """
        if not self.consistent:
            self._raise_if_inconsistent()
        if k < 1:
            return []
        from belief.kbest import k_best_assignments

        found = k_best_assignments(self.graph(), list(self.registry), k)
        if not found:
            raise InconsistentEvidence("no hypothesis is consistent", self._provenances())
        return [(p, self._assignment(x)) for p, x in found]

    def to_dense(self, max_entries: int = 1 << 22) -> Any:
        """The dense numpy joint (:class:`belief.dense.DenseBelief`)."""
        from belief.dense import DenseBelief

        return DenseBelief.from_belief(self, max_entries=max_entries)

    def probability(self, formula: Any) -> float:
        """``P(formula)``; exact, through the dense joint (small beliefs only)."""
        if not self.consistent:
            self._raise_if_inconsistent()
        return float(self.to_dense().probability(formula))

    # ----------------------------------------------------------- printing
    def table(self) -> str:
        """A markdown table of every fluent's marginal."""
        if not self.consistent:
            return "**no hypothesis is consistent** with the evidence"
        rows = []
        for v in self.registry:
            p = self.marginal(v.atom)
            dist = ", ".join(f"{x}: {q:.3f}" for x, q in zip(v.values, p, strict=True))
            rows.append([f"({atom_text(v.atom)})", dist])
        return markdown_table(["fluent", "distribution"], rows)

    def _repr_markdown_(self) -> str:
        n = len(self._evidence)
        return f"AnchorBelief: {len(self.registry)} fluents, {n} factors\n\n" + self.table()

    def __repr__(self) -> str:
        state = "consistent" if self.consistent else "INCONSISTENT"
        return f"AnchorBelief({len(self.registry)} fluents, {len(self._evidence)} factors, {state})"
