"""The recovery domain: the shipped ``anchoring.ptl`` plus sensing actions from the sensor model.

Paper §4: "one and the same generic domain model was used to deal with all
these situations". The file ``planning/domains/anchoring.ptl`` writes out, in
the paper's syntax, moving, looking for a mark (``look-at``), smelling,
searching for an object not seen yet and the ``anchor`` decision. Every other
property or relation a sensor can observe (a colour, a weight class,
``touching``, ``near`` to a percept whose position is unknown) gets its
sensing action from the sensor model (:class:`belief.sensor_model.SensorModel`):
where it is observed from gives the precondition and the result clauses, the
sensor gives the ``:execute`` task ``(sense SENSOR NAME ARGS...)``. So a
property that exists only in a user's data is recovered with no code change.

The generated actions are written in the paper's syntax and read by the
domain parser once per sensor model and set of observables (domains are
immutable values, cached here), so they are checked exactly like the file;
:func:`domain_text` prints the whole domain for a reader.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace
from functools import cache
from importlib import resources

from belief.sensor_model import From, Observable, SensorModel
from planning.domain import Domain, Observe
from planning.domain_parser import parse_domain
from planning.errors import InvalidProblemError

__all__ = [
    "DOMAIN_RESOURCE",
    "anchoring_domain",
    "domain_text",
    "file_observations",
    "sensing_action",
]

DOMAIN_RESOURCE = "planning/domains/anchoring.ptl"
"""Where the shipped domain lives in the source tree (for messages and reports)."""


def _file_text() -> str:
    return (resources.files("planning") / "domains" / "anchoring.ptl").read_text(encoding="utf-8")


@cache
def _base() -> Domain:
    return parse_domain(_file_text(), DOMAIN_RESOURCE)


def file_observations() -> frozenset[tuple[str, int]]:
    """The observation fluents (and arities) the shipped file observes: ``("mark!", 1)``..."""
    return frozenset(
        (e.name, len(e.args))
        for a in _base().actions
        for c in a.results
        for alt in c.alternatives
        for e in alt.effects
        if isinstance(e, Observe)
    )


def sensing_action(o: Observable, arity: int) -> str:
    """The ``ptl-action`` text observing ``o`` on ``arity`` objects (1: property, 2: relation).

    ``From.ANY``: from wherever the robot is, aimed at the object; ``From.NEAR``:
    only from the object's ``near-place``; ``From.FACING``: the feature is seen
    only from the place in ``(NAME-visible-from ARGS)``, as the paper's look-at.
    """
    if arity not in (1, 2):
        raise InvalidProblemError(f"{o.name}: only properties and binary relations are observed")
    if o.where is From.VIEWPOINT:
        raise InvalidProblemError(f"{o.name}: 'viewpoint' is for presence (the search action)")
    args = ("?y",) if arity == 1 else ("?x", "?y")
    a = " ".join(args)
    first = args[0]
    precond = ["((?p) (robot-at = ?p))", *(f"(({v}) (perceived-object {v}))" for v in args)]
    if arity == 2:
        precond.append("(() (not (= ?x ?y)))")
    if o.where is From.NEAR:
        precond.append(f"(() (near-place {first} = ?p))")
    n, obs = o.name, o.observation
    if o.where is From.FACING:
        seen = f"(and ({n} {a} = t) ({n}-visible-from {a} = ?p))"
        results = f"({seen} (obs ({obs} {a} = t))) ((not {seen}) (obs ({obs} {a} = f)))"
    else:
        results = f"(((?v) ({n} {a} = ?v)) (obs ({obs} {a} = ?v)))"
    reach = "approach" if o.where is From.NEAR else "aiming-at"
    return (
        f"  (ptl-action\n"
        f"    :name ({o.action} {a})\n"
        f"    :precond ( {' '.join(precond)} )\n"
        f"    :results (cond {results})\n"
        f"    :cost {o.cost!r}\n"
        f"    :execute (({reach} me {first}) (sense {o.sensor} {n} {a})))\n"
    )


def _generated(model: SensorModel, needed: Iterable[tuple[str, int]]) -> str:
    have = file_observations()
    fluents: list[str] = []
    actions: list[str] = []
    for name, arity in sorted(set(needed)):
        o = model[name]
        if (o.observation, arity) in have:
            continue
        a = " ".join(("?y",) if arity == 1 else ("?x", "?y"))
        fluents.append(f"({name} {a})")
        if o.where is From.FACING:
            fluents.append(f"({name}-visible-from {a})")
        actions.append(sensing_action(o, arity))
    if not actions:
        return ""
    # the file's fluents are declared again so that the generated actions parse on their own
    base = [f"({n}{''.join(f' ?a{i}' for i in range(k))})" for n, k in _base().fluents]
    decl = " ".join([*base, *fluents])
    return f"(ptl-domain anchoring\n  (:fluents {decl})\n{''.join(actions)})\n"


@cache
def anchoring_domain(
    model: SensorModel | None = None, needed: frozenset[tuple[str, int]] = frozenset()
) -> Domain:
    """The recovery domain for problems whose hidden fluents include ``needed``.

    Parameters
    ----------
    model : SensorModel, optional
        The sensor model (default :meth:`SensorModel.default`).
    needed : frozenset of (str, int)
        Properties (arity 1) and relations (arity 2) to observe beyond what
        the shipped file observes; each gets its sensing action. Names the
        file's fluents already cover are ignored.
    """
    base = _base()
    extra = _generated(model or SensorModel.default(), needed)
    if not extra:
        return base
    gen = parse_domain(extra, "<sensing actions generated from the sensor model>")
    declared = dict(base.fluents)
    fluents = (*base.fluents, *(f for f in gen.fluents if f[0] not in declared))
    start = len(base.actions)
    actions = (*base.actions, *(replace(a, index=start + i) for i, a in enumerate(gen.actions)))
    return Domain(base.name, fluents, actions, base.controls, base.source)


def domain_text(
    model: SensorModel | None = None, needed: frozenset[tuple[str, int]] = frozenset()
) -> str:
    """The domain's text: the shipped file, then the generated sensing actions (if any)."""
    extra = _generated(model or SensorModel.default(), needed)
    return _file_text() + ("\n; generated from the sensor model:\n" + extra if extra else "")
