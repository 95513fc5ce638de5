"""One registry of discrete variables (fluents) and their gtsam keys.

gtsam accepts the same key with two different cardinalities in two factors
without complaint and then computes garbage (engine notes §2.5), so every
variable of a belief is allocated here, once, with its domain. A variable is
named by its *atom*, the paper's fluent written as a tuple: ``("anchor",
"g1")`` for (anchor g1 = ...), ``("mark", "pi2")``, ``("mark-visible-from",
"pi2")``, ``("near", "pi1", "b1")``.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

from belief.errors import BeliefError, UnknownFluentError

__all__ = ["Atom", "KeyRegistry", "Variable", "atom_text"]

Atom = tuple[str, ...]
"""A fluent: its name followed by its arguments, e.g. ``("mark", "pi2")``."""


def atom_text(atom: Atom) -> str:
    """The fluent in the paper's syntax without its value: ``mark pi2``."""
    return " ".join(atom)


@dataclass(frozen=True, slots=True)
class Variable:
    """A discrete variable: a fluent with its finite domain and gtsam key."""

    atom: Atom
    key: int
    values: tuple[str, ...]

    @property
    def cardinality(self) -> int:
        """The number of values."""
        return len(self.values)

    @property
    def dkey(self) -> tuple[int, int]:
        """The gtsam ``DiscreteKey`` tuple ``(key, cardinality)``."""
        return (self.key, len(self.values))

    def index(self, value: str) -> int:
        """Position of ``value`` in the domain."""
        try:
            return self.values.index(value)
        except ValueError:
            raise BeliefError(
                f"value {value!r} is not in the domain of ({atom_text(self.atom)}): "
                f"{' '.join(self.values)}"
            ) from None


class KeyRegistry:
    """Allocates gtsam keys 0, 1, 2, ... to fluents, in order of declaration.

    Declaring an atom again with the same domain returns the existing
    variable; with another domain it raises :class:`BeliefError`.
    """

    def __init__(self) -> None:
        self._vars: dict[Atom, Variable] = {}

    def declare(self, atom: Sequence[str], values: Sequence[str]) -> Variable:
        """The variable of ``atom`` over ``values`` (allocated on first use)."""
        a = tuple(str(x) for x in atom)
        vals = tuple(str(v) for v in values)
        if len(vals) < 1 or len(set(vals)) != len(vals):
            raise BeliefError(f"({atom_text(a)}): the domain {vals} must be non-empty, no repeats")
        old = self._vars.get(a)
        if old is not None:
            if old.values != vals:
                raise BeliefError(
                    f"({atom_text(a)}) is already declared over {' '.join(old.values)}, "
                    f"not {' '.join(vals)}"
                )
            return old
        var = Variable(a, len(self._vars), vals)
        self._vars[a] = var
        return var

    def __getitem__(self, atom: Sequence[str]) -> Variable:
        a = tuple(atom)
        try:
            return self._vars[a]
        except KeyError:
            known = ", ".join(f"({atom_text(x)})" for x in self._vars) or "none"
            raise UnknownFluentError(
                f"the belief has no fluent ({atom_text(a)}); it has {known}"
            ) from None

    def __contains__(self, atom: object) -> bool:
        return atom in self._vars

    def __iter__(self) -> Iterator[Variable]:
        return iter(self._vars.values())

    def __len__(self) -> int:
        return len(self._vars)

    def atoms(self) -> tuple[Atom, ...]:
        """Every atom, in key order."""
        return tuple(self._vars)

    def copy(self) -> KeyRegistry:
        """An independent registry with the same variables."""
        out = KeyRegistry()
        out._vars = dict(self._vars)
        return out
