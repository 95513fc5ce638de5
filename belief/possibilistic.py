"""Possibilistic beliefs over the same hypotheses: possibility degrees, max-min.

Paper §4: the recovery planner (PTLplan) is possibilistic/probabilistic; a
belief state assigns each world (hypothesis) a degree, and the planner's
preconditions and goals are necessities such as ``(nec (anchor s = x))``.
Here the same worlds as :class:`~belief.dense.DenseBelief` carry a
possibility distribution ``pi`` (normalized: the most plausible world has
degree 1):

* ``Pi(phi) = max_{w |= phi} pi(w)`` (possibility of a formula) and
  ``N(phi) = 1 - Pi(not phi)`` (necessity);
* an observation with possibilistic likelihood ``Pi(z | w)`` combines by
  min: ``pi'(w) = min(pi(w), Pi(z | w))``, then renormalizes, either by
  the qualitative (min-based) conditioning of Dubois and Prade (worlds at the
  top degree ``Pi(z)`` rise to 1, the others keep their degree) or by the
  quantitative one (divide by ``Pi(z)``);
* two independent sources combine conjunctively by min (``combine``).

A probabilistic sensor model becomes possibilistic by scaling each world's
likelihoods so that its most likely outcome has degree 1:
``Pi(z | w) = P(z | w) / max_z' P(z' | w)``; a probability distribution over
worlds becomes a possibility distribution by ``p / max p``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np

from anchoring._markdown import markdown_table
from belief.dense import DenseBelief, Layout
from belief.errors import BeliefError, InconsistentEvidence
from belief.formula import Formula, neg
from belief.keys import Atom, atom_text
from belief.sensor_models import ObservationModel
from belief.weighted import WeightedWorld

__all__ = ["Conditioning", "PossibilisticBelief", "possibilistic_likelihood"]

Conditioning = Literal["min", "product"]


def possibilistic_likelihood(model: ObservationModel) -> np.ndarray:
    """``Pi(z | parents)``: each row of the model scaled to a maximum of 1."""
    t = model.table
    mx = t.max(axis=-1, keepdims=True)
    return np.asarray(np.where(mx > 0, t / np.where(mx > 0, mx, 1.0), 0.0))


class PossibilisticBelief:
    """A normalized possibility distribution over the worlds of a layout.

    Parameters
    ----------
    layout : Layout
        The fluents and their domains (the same as the dense belief's).
    pi : ndarray
        Degrees in [0, 1], shape ``layout.shape``; normalized so the max is 1.
    conditioning : {"min", "product"}
        How an observation renormalizes (see the module docstring).
    """

    def __init__(self, layout: Layout, pi: np.ndarray, conditioning: Conditioning = "min") -> None:
        q = np.asarray(pi, dtype=np.float64)
        if q.shape != layout.shape:
            raise BeliefError(f"possibility shape {q.shape} does not match {layout.shape}")
        if not np.all(np.isfinite(q)) or np.any(q < 0) or np.any(q > 1 + 1e-12):
            raise BeliefError("possibility degrees must be in [0, 1]")
        top = float(q.max()) if q.size else 0.0
        if top <= 0.0:
            raise InconsistentEvidence("no world is possible")
        if conditioning not in ("min", "product"):
            raise BeliefError(f"conditioning must be 'min' or 'product', not {conditioning!r}")
        self.layout = layout
        self.pi = q / top if conditioning == "product" else np.where(q >= top, 1.0, q)
        self.conditioning: Conditioning = conditioning

    @classmethod
    def from_probabilities(
        cls, dense: DenseBelief, conditioning: Conditioning = "min"
    ) -> PossibilisticBelief:
        """``pi = p / max p`` over the dense belief's worlds."""
        return cls(dense.layout, dense.p / dense.p.max(), conditioning)

    @classmethod
    def from_worlds(
        cls,
        worlds: Sequence[WeightedWorld],
        atoms: Sequence[Atom],
        domains: Sequence[Sequence[str]],
        conditioning: Conditioning = "min",
    ) -> PossibilisticBelief:
        """From weighted worlds (weights read as degrees after scaling to max 1)."""
        layout = Layout(tuple(tuple(a) for a in atoms), tuple(tuple(d) for d in domains))
        pi = np.zeros(layout.shape)
        for w in worlds:
            idx = tuple(
                d.index(w.facts[a]) for a, d in zip(layout.atoms, layout.values, strict=True)
            )
            pi[idx] = max(pi[idx], w.weight)
        top = pi.max()
        if top <= 0:
            raise InconsistentEvidence("no world is possible")
        return cls(layout, pi / top, conditioning)

    # ------------------------------------------------------------ queries
    def possibility(self, f: Formula) -> float:
        """``Pi(f)``: the degree of the most plausible world where ``f`` holds."""
        m = np.broadcast_to(self.layout.mask(f), self.pi.shape)
        return float(self.pi[m].max()) if m.any() else 0.0

    def necessity(self, f: Formula) -> float:
        """``N(f) = 1 - Pi(not f)``."""
        return 1.0 - self.possibility(neg(f))

    def marginal(self, atom: Sequence[str]) -> np.ndarray:
        """``Pi(fluent = v)`` for each value (max over the other fluents)."""
        ax = self.layout.axis(tuple(atom))
        others = tuple(i for i in range(self.pi.ndim) if i != ax)
        return np.asarray(self.pi.max(axis=others))

    def worlds(self, min_degree: float = 0.0) -> list[WeightedWorld]:
        """The worlds with degree above ``min_degree`` (weights are degrees)."""
        out = []
        flat = self.pi.ravel()
        for i in np.flatnonzero(flat > min_degree):
            idx = np.unravel_index(int(i), self.layout.shape)
            facts = {
                a: v[int(j)]
                for a, v, j in zip(self.layout.atoms, self.layout.values, idx, strict=True)
            }
            out.append(WeightedWorld(float(flat[i]), facts))
        return out

    # ------------------------------------------------------------ updates
    def _normalized(self, q: np.ndarray) -> np.ndarray:
        top = float(q.max())
        if top <= 0.0:
            raise InconsistentEvidence("the observation leaves no possible world")
        if self.conditioning == "product":
            return q / top
        return np.where(q >= top, 1.0, q)

    def update(self, atoms: Sequence[Atom], degrees: np.ndarray) -> float:
        """Combine with possibilistic evidence by min, in place; return ``Pi(evidence)``.

        Raises :class:`InconsistentEvidence` (belief unchanged) when no world
        stays possible.
        """
        d = np.asarray(degrees, dtype=np.float64)
        if np.any(d < 0) or np.any(d > 1 + 1e-12):
            raise BeliefError("possibility degrees must be in [0, 1]")
        q = np.minimum(self.pi, self.layout.expand(atoms, d))
        top = float(q.max())
        self.pi = self._normalized(q)
        return top

    def observe(self, model: ObservationModel, z: str | int) -> float:
        """Enter an observation through the model's possibilistic likelihood."""
        lik = possibilistic_likelihood(model)[..., model.outcome_index(z)]
        return self.update(model.parents, lik)

    def outcome_possibilities(self, model: ObservationModel) -> np.ndarray:
        """``Pi(z)`` of every outcome (max-min)."""
        lik = possibilistic_likelihood(model)
        out = []
        for z in range(len(model.outcomes)):
            out.append(
                float(np.minimum(self.pi, self.layout.expand(model.parents, lik[..., z])).max())
            )
        return np.array(out)

    def combine(self, other: PossibilisticBelief) -> PossibilisticBelief:
        """Conjunctive (min) combination of two beliefs over the same layout."""
        if other.layout != self.layout:
            raise BeliefError("can only combine beliefs over the same fluents")
        return PossibilisticBelief(self.layout, self._normalized(np.minimum(self.pi, other.pi)),
                                   self.conditioning)  # fmt: skip

    def copy(self) -> PossibilisticBelief:
        """An independent copy."""
        return PossibilisticBelief(self.layout, self.pi.copy(), self.conditioning)

    def _repr_markdown_(self) -> str:
        rows = []
        for a, vals in zip(self.layout.atoms, self.layout.values, strict=True):
            m = self.marginal(a)
            dist = ", ".join(f"{v}: {q:.3f}" for v, q in zip(vals, m, strict=True))
            rows.append([f"({atom_text(a)})", dist])
        table = markdown_table(["fluent", "possibility"], rows)
        return f"PossibilisticBelief ({self.conditioning} conditioning)\n\n{table}"

    def __repr__(self) -> str:
        n = int((self.pi > 0).sum())
        return f"PossibilisticBelief({len(self.layout.atoms)} fluents, {n} possible worlds)"
