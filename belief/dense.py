"""The compiled numpy form of a belief: a dense joint, updated elementwise.

The planner tries many hypothetical observations per step; copying and
re-solving a gtsam graph for each costs tens of microseconds to
milliseconds (engine notes §2.4), so the belief is compiled once per
planning problem into a dense array over every fluent (``(anchor s)`` and
the latent fluents) and updated by elementwise multiplication with the same
likelihood tables the gtsam record uses. Tests check that the two agree to
1e-9.

:class:`DenseBelief` is also the bridge to the planner's worlds:
:meth:`DenseBelief.worlds` lists the worlds with non-zero probability as
:class:`~belief.weighted.WeightedWorld` values, the same content as a
ptl-problem's ``:hypotheses``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from anchoring._markdown import markdown_table
from belief.errors import BeliefTooLarge, InconsistentEvidence, UnknownFluentError
from belief.formula import And, Const, Fact, Formula, Not, Or
from belief.keys import Atom, atom_text
from belief.sensor_models import ObservationModel
from belief.weighted import WeightedWorld

if TYPE_CHECKING:
    from belief.discrete import AnchorBelief

__all__ = ["CompiledObservation", "DenseBelief", "Layout"]


@dataclass(frozen=True)
class Layout:
    """The axes of a dense table: fluents and their domains, in order."""

    atoms: tuple[Atom, ...]
    values: tuple[tuple[str, ...], ...]

    @property
    def shape(self) -> tuple[int, ...]:
        """Cardinalities in axis order."""
        return tuple(len(v) for v in self.values)

    def axis(self, atom: Atom) -> int:
        """The axis of a fluent."""
        try:
            return self.atoms.index(tuple(atom))
        except ValueError:
            known = ", ".join(f"({atom_text(a)})" for a in self.atoms)
            raise UnknownFluentError(f"no fluent ({atom_text(atom)}); have {known}") from None

    def expand(self, atoms: Sequence[Atom], table: np.ndarray) -> np.ndarray:
        """``table`` (axes in the order of ``atoms``) broadcastable against the joint."""
        axes = [self.axis(a) for a in atoms]
        t = np.asarray(table, dtype=np.float64)
        order = np.argsort(axes)
        t = np.transpose(t, order) if t.ndim > 1 else t
        shape = [1] * len(self.atoms)
        for ax in sorted(axes):
            shape[ax] = self.shape[ax]
        return t.reshape(shape)

    def mask(self, f: Formula) -> np.ndarray:
        """The worlds (broadcastable boolean array) where ``f`` holds."""
        if isinstance(f, Fact):
            ax = self.axis(f.atom)
            vec = np.array([v in f.values for v in self.values[ax]])
            shape = [1] * len(self.atoms)
            shape[ax] = vec.size
            return vec.reshape(shape)
        if isinstance(f, Const):
            return np.full([1] * len(self.atoms), f.value)
        if isinstance(f, Not):
            return ~self.mask(f.part)
        parts = [self.mask(p) for p in f.parts]
        out = parts[0]
        for p in parts[1:]:
            out = (out & p) if isinstance(f, And) else (out | p)
        assert isinstance(f, And | Or)
        return out


@dataclass(frozen=True)
class CompiledObservation:
    """An observation model expanded against a layout: ``lik[z]`` is broadcastable."""

    model: ObservationModel
    lik: np.ndarray  # shape (n_outcomes, *layout.shape) (full, for speed)

    @property
    def outcomes(self) -> tuple[str, ...]:
        """The outcome names."""
        return self.model.outcomes


class DenseBelief:
    """A normalized dense joint over fluents.

    Parameters
    ----------
    layout : Layout
        The fluents and their domains.
    p : ndarray
        Non-negative, shape ``layout.shape``; normalized on construction.
    """

    def __init__(self, layout: Layout, p: np.ndarray) -> None:
        q = np.asarray(p, dtype=np.float64)
        if q.shape != layout.shape:
            raise ValueError(f"joint shape {q.shape} does not match the layout {layout.shape}")
        total = float(q.sum())
        if not np.isfinite(total) or total <= 0.0:
            raise InconsistentEvidence("no hypothesis is consistent with the evidence")
        self.layout = layout
        self.p = q / total

    @classmethod
    def from_belief(cls, belief: AnchorBelief, max_entries: int = 1 << 22) -> DenseBelief:
        """Compile the gtsam record's evidence into a dense joint."""
        variables = list(belief.registry)
        layout = Layout(tuple(v.atom for v in variables), tuple(v.values for v in variables))
        size = int(np.prod(layout.shape, dtype=np.float64)) if variables else 1
        if size > max_entries:
            raise BeliefTooLarge(
                f"the dense joint would have {size} entries (> {max_entries}); "
                "plan over fewer candidates or symbols"
            )
        joint = np.ones(layout.shape)
        for e in belief.evidence:
            joint = joint * layout.expand(e.atoms, e.table)
        return cls(layout, joint)

    # ------------------------------------------------------------ queries
    def marginal(self, atom: Sequence[str]) -> np.ndarray:
        """``P(fluent)``."""
        ax = self.layout.axis(tuple(atom))
        others = tuple(i for i in range(self.p.ndim) if i != ax)
        return np.asarray(self.p.sum(axis=others))

    def marginals(self) -> dict[Atom, np.ndarray]:
        """Every fluent's marginal."""
        return {a: self.marginal(a) for a in self.layout.atoms}

    def probability(self, f: Formula) -> float:
        """``P(f)``."""
        m = np.broadcast_to(self.layout.mask(f), self.p.shape)
        return float(self.p[m].sum())

    def mpe(self) -> dict[Atom, str]:
        """The most probable world."""
        return self._world(int(np.argmax(self.p)))

    def k_best(self, k: int) -> list[tuple[float, dict[Atom, str]]]:
        """The ``k`` most probable worlds (ties: C order)."""
        flat = self.p.ravel()
        idx = np.argsort(-flat, kind="stable")[:k]
        return [(float(flat[i]), self._world(int(i))) for i in idx if flat[i] > 0]

    def _world(self, flat_index: int) -> dict[Atom, str]:
        idx = np.unravel_index(flat_index, self.layout.shape)
        return {
            a: vals[int(i)]
            for a, vals, i in zip(self.layout.atoms, self.layout.values, idx, strict=True)
        }

    def worlds(
        self, min_weight: float = 0.0, order: Sequence[Atom] | None = None
    ) -> list[WeightedWorld]:
        """The worlds with probability above ``min_weight``, in C order.

        ``order`` gives the printing order of the facts (default: the layout's).
        """
        flat = self.p.ravel()
        atoms = tuple(order) if order is not None else self.layout.atoms
        out = []
        for i in np.flatnonzero(flat > min_weight):
            w = self._world(int(i))
            out.append(WeightedWorld(float(flat[i]), {a: w[a] for a in atoms}))
        return out

    def world_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """The support as ``(index, p)``: ``index[w, k]`` is fluent k's value index in world w.

        Worlds with zero probability are left out; ``p`` sums to 1. With
        :meth:`world_likelihoods` this is the "worlds x probabilities" form.
        """
        flat = self.p.ravel()
        nz = np.flatnonzero(flat > 0)
        index = np.stack(np.unravel_index(nz, self.layout.shape), axis=1)
        return index.astype(np.int64), flat[nz].copy()

    def world_likelihoods(self, model: ObservationModel, index: np.ndarray) -> np.ndarray:
        """``lik[z, w] = P(z | world w)`` for the worlds of :meth:`world_arrays`."""
        cols = [self.layout.axis(a) for a in model.parents]
        return np.ascontiguousarray(model.table[tuple(index[:, c] for c in cols)].T)

    # ------------------------------------------------------------ updates
    def compile(self, model: ObservationModel) -> CompiledObservation:
        """Expand an observation model once, for fast repeated use."""
        tabs = [
            np.broadcast_to(self.layout.expand(model.parents, model.table[..., z]), self.p.shape)
            for z in range(len(model.outcomes))
        ]
        return CompiledObservation(model, np.ascontiguousarray(np.stack(tabs)))

    def outcome_probabilities(self, obs: CompiledObservation | ObservationModel) -> np.ndarray:
        """``P(z)`` for every outcome of an observation."""
        c = obs if isinstance(obs, CompiledObservation) else self.compile(obs)
        return c.lik.reshape(c.lik.shape[0], -1) @ self.p.ravel()

    def posterior(self, obs: CompiledObservation, z: str | int) -> DenseBelief:
        """The belief after observing ``z`` (a new object; ``self`` is unchanged)."""
        zi = obs.model.outcome_index(z)
        q = self.p * obs.lik[zi]
        total = float(q.sum())
        if total <= 0.0:
            raise InconsistentEvidence(f"{obs.model.name} = {obs.outcomes[zi]}: nothing is left")
        out = DenseBelief.__new__(DenseBelief)
        out.layout = self.layout
        out.p = q / total
        return out

    def update(self, atoms: Sequence[Atom], table: np.ndarray) -> float:
        """Multiply by a likelihood table in place; return the evidence's probability.

        Raises :class:`InconsistentEvidence` (and leaves the belief unchanged)
        when the table rules out every world.
        """
        q = self.p * self.layout.expand(atoms, table)
        total = float(q.sum())
        if not np.isfinite(total) or total <= 0.0:
            raise InconsistentEvidence("the observation leaves no consistent hypothesis")
        self.p = q / total
        return total

    def observe(self, model: ObservationModel, z: str | int) -> float:
        """Enter a real observation (the same likelihood the gtsam record uses)."""
        return self.update(model.parents, model.likelihood(z))

    def copy(self) -> DenseBelief:
        """An independent copy."""
        return DenseBelief(self.layout, self.p.copy())

    # ----------------------------------------------------------- printing
    def _repr_markdown_(self) -> str:
        rows = []
        for a, vals in zip(self.layout.atoms, self.layout.values, strict=True):
            m = self.marginal(a)
            dist = ", ".join(f"{v}: {q:.3f}" for v, q in zip(vals, m, strict=True))
            rows.append([f"({atom_text(a)})", dist])
        table = markdown_table(["fluent", "distribution"], rows)
        return f"DenseBelief over {self.p.size} worlds\n\n{table}"

    def __repr__(self) -> str:
        return f"DenseBelief({len(self.layout.atoms)} fluents, {self.p.size} worlds)"
