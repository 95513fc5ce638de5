"""An observation as a typed value: ``(mark! pi2 = t)``.

Paper §4: an action's ``(obs (mark! ?y = t))`` effect is what the agent
observes. Grounding builds these values from the effects (the outcome labels
of :class:`planning.grounding.GroundAction`), the sensor model spreads them
over what a noisy sensor may report, a plan's branches carry them, the
executor's tasks return them and the executor selects the plan's branch by
comparing them, and the gtsam record (:mod:`belief.record`) and the reports
keep them; nothing prints and re-reads them on the way. Text is for plans
and reports only (``str()``; :meth:`Observation.parse` reads it back).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from anchoring.sexpr import is_atom
from belief.errors import BeliefError

__all__ = ["Observation"]


@dataclass(frozen=True, slots=True)
class Observation:
    """An observed literal: the observation fluent, its arguments and the value seen.

    Attributes
    ----------
    name : str
        The observation fluent, ``mark!``, ``odor!``, ``seen!``, ``near!``.
    args : tuple of str
        Its arguments (``("pi2",)``; a relation has two).
    value : str
        The value observed (``t``, ``f``, ``ethanol``, a percept id).

    Notes
    -----
    Observations label the planner's outcomes and the states of the online
    baselines, which hash them often: the hash is computed once, when the
    value is made (it is not pickled: each process computes its own).
    """

    name: str
    args: tuple[str, ...]
    value: str
    _hash: int = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "args", tuple(self.args))
        for part in (self.name, *self.args, self.value):
            if not isinstance(part, str) or not is_atom(part):
                raise BeliefError(f"observation part {part!r} is not an atom")
        object.__setattr__(self, "_hash", hash((self.name, self.args, self.value)))

    def __hash__(self) -> int:
        return self._hash

    def __reduce__(self) -> tuple[type[Observation], tuple[str, tuple[str, ...], str]]:
        return (Observation, (self.name, self.args, self.value))

    @property
    def key(self) -> tuple[str, tuple[str, ...]]:
        """The observed fluent instance ``(name, args)``."""
        return (self.name, self.args)

    def __str__(self) -> str:
        return "(" + " ".join((self.name, *self.args)) + f" = {self.value})"

    @classmethod
    def parse(cls, text: str) -> Observation:
        """Read the printed form ``(mark! pi2 = t)`` (plans and reports print it so).

        For text from outside (a report, a hand-written log); the library's own
        pipeline passes the values and never reads its labels back.
        """
        inner = text.strip()
        if not (inner.startswith("(") and inner.endswith(")")) or " = " not in inner:
            raise BeliefError(f"{text!r} is not an observed literal such as (mark! pi2 = t)")
        head, _, value = inner[1:-1].partition(" = ")
        name, *args = head.split()
        return cls(name, tuple(args), value.strip())
