"""Anchors, the anchor store, and the Find / Track / Reacquire functionalities.

Paper §2, "Perceptual Anchoring": an *anchor* links a symbol to the percept
of the object it denotes, with a set of properties useful to re-identify the
object (its color, its position, ...). *Find* links a symbol to a percept
that matches its description; *Track* updates the anchor's position from new
percepts while the object is in view; *Reacquire* finds the object again
after it has been out of view, with a description that is always definite and
includes the anchor's remembered properties and predicted position.

Each functionality returns an :class:`Outcome` that carries the classified
:class:`~anchoring.relational.Situation` (case, result, recovery action,
candidates), so that a recovery module can take over when the result is
"fail" (§3: search or observe) or can report a "conflict" (case 5: the
description is insufficient).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from anchoring._markdown import markdown_table
from anchoring._typing import FloatArray
from anchoring.cases import RecoveryAction, Result
from anchoring.description import Definiteness, ObjectDescription
from anchoring.errors import (
    DescriptionError,
    DescriptionInsufficient,
    InvalidParameterError,
    InvalidPerceptError,
    UnknownSymbolError,
)
from anchoring.matching import MatchKind, RelationDegree, match, relation_degree
from anchoring.percept import Percept
from anchoring.relational import Situation, check_report, find_situation, merge_percepts
from anchoring.syntax import parse_description
from anchoring.tracks import PositionTrack, StaticTrack, TrackFactory, gate_threshold
from anchoring.vocabulary import DEFAULT_VOCABULARY, Vocabulary

__all__ = ["Anchor", "AnchorStore", "Functionality", "Outcome", "Status"]


class Functionality(Enum):
    """The anchoring functionalities of the paper (plus the planner's decision)."""

    FIND = "find"
    TRACK = "track"
    REACQUIRE = "reacquire"
    ANCHOR = "anchor"
    """The recovery plan's ``(anchor s x)`` action deciding the percept."""


class Status(Enum):
    """What a functionality achieved."""

    ANCHORED = "anchored"
    """The symbol is (re)linked to a percept."""
    UPDATED = "updated"
    """Track: the anchor's position was updated."""
    AMBIGUOUS = "ambiguous"
    """Fail, observe (cases 2 and cautious 4): a recovery plan should observe."""
    NOT_FOUND = "not-found"
    """Fail, search (case 1): a recovery plan should search."""
    CONFLICT = "conflict"
    """Case 5 with a definite description: the description is insufficient."""
    LOST = "lost"
    """Track: no percept fell inside the anchor's gate."""


@dataclass
class Anchor:
    """The link between a symbol and the percept of its object.

    Attributes
    ----------
    symbol : str
        The symbol, e.g. ``"g1"``.
    description : ObjectDescription
        The description it was found with.
    percept : Percept
        The percept it is linked to (the latest one).
    properties : dict of str to tuple of str
        Remembered properties for re-identification: the description's
        constraints, narrowed by what was observed.
    track : PositionTrack or None
        The position estimator, when the percept had a position.
    time : float
        Time of the last link or update.
    history : list of (float, str)
        ``(time, percept id)`` of every link and update.
    """

    symbol: str
    description: ObjectDescription
    percept: Percept
    properties: dict[str, tuple[str, ...]]
    track: PositionTrack | None
    time: float
    history: list[tuple[float, str]] = field(default_factory=list)

    def position(self, time: float | None = None) -> tuple[FloatArray, FloatArray] | None:
        """Predicted position mean and covariance (at ``time``, default the last update)."""
        if self.track is None:
            return None
        return self.track.predict(self.time if time is None else time)

    def reacquire_description(
        self, vocabulary: Vocabulary = DEFAULT_VOCABULARY
    ) -> ObjectDescription:
        """The definite description Reacquire matches: the original plus remembered properties."""
        d = self.description.with_definiteness(Definiteness.DEFINITE)
        for name, values in self.properties.items():
            if name not in vocabulary.properties:
                continue
            current = d.property(name)
            if current is None:
                d = d.has(name, *values)
            else:
                common = tuple(v for v in current.values if v in values)
                if common:
                    d = d.has(name, *common)
        return d

    def __str__(self) -> str:
        props = " ".join(f"{k}={'|'.join(v)}" for k, v in self.properties.items())
        pos = self.position()
        at = "" if pos is None else f" at {np.round(pos[0], 3).tolist()}"
        return f"anchor {self.symbol} -> {self.percept.id}{at} ({props})"


@dataclass(frozen=True, slots=True)
class Outcome:
    """What one call of Find, Track, Reacquire or anchor achieved."""

    functionality: Functionality
    symbol: str
    status: Status
    situation: Situation | None = None
    anchor: Anchor | None = None
    reason: str = ""

    @property
    def ok(self) -> bool:
        """True when the symbol is anchored (or its anchor updated)."""
        return self.status in (Status.ANCHORED, Status.UPDATED)

    @property
    def needs_recovery(self) -> bool:
        """True for the recoverable failures (search or observe)."""
        return self.status in (Status.AMBIGUOUS, Status.NOT_FOUND)

    def raise_if_conflict(self) -> Outcome:
        """Raise :class:`DescriptionInsufficient` for a case-5 conflict; else return self."""
        if self.status is Status.CONFLICT:
            raise DescriptionInsufficient(self.reason, self.situation)
        return self

    def __str__(self) -> str:
        s = f"{self.functionality.value} {self.symbol}: {self.status.value}"
        if self.anchor is not None and self.ok:
            s += f" -> {self.anchor.percept.id}"
        if self.reason:
            s += f" ({self.reason})"
        return s


def _status_of(situation: Situation) -> Status:
    if situation.result is Result.OK:
        return Status.ANCHORED
    if situation.result is Result.CONFLICT:
        return Status.CONFLICT
    if situation.outcome.action is RecoveryAction.SEARCH:
        return Status.NOT_FOUND
    return Status.AMBIGUOUS


def _reason(situation: Situation) -> str:
    if situation.result is Result.CONFLICT:
        return (
            f"{situation.outcome}: several percepts fully match a definite description; "
            "observing cannot help, the description must be made more precise"
        )
    if situation.result is Result.FAIL:
        n_c, n_p = len(situation.complete), len(situation.partial)
        return f"{situation.outcome}: {n_c} complete and {n_p} partial candidates"
    return str(situation.outcome)


class AnchorStore:
    """The anchors of a robot's symbols, and the functionalities that make them.

    Parameters
    ----------
    vocabulary : Vocabulary
        The properties and relations descriptions may use.
    track_factory : callable, optional
        Makes a :class:`PositionTrack` from a percept; default
        :meth:`StaticTrack.from_percept`. ``belief/`` provides Kalman tracks.
    cautious : bool
        Treat case 4 (one complete and some partial candidates, definite)
        cautiously: fail and observe instead of anchoring the complete one.
    gate : dict of int to float, optional
        Squared-Mahalanobis gates by dimension (default: chi-square 99%).
    relocation_rate : float
        How often (per second) someone moves an object while it is out of
        view; default once an hour. Reacquire keeps a percept outside the
        position gate as a *partial* candidate, weighted by the probability
        that the object was moved meanwhile (paper §5, setup b); 0 makes the
        gate a hard filter.

    Examples
    --------
    >>> store = AnchorStore()
    >>> cup = Percept("pi1", properties={"shape": "cup", "color": "green"}, position=[1.0, 2.0])
    >>> str(store.find("c1", "(and (shape c1 = cup) (color c1 = green))", [cup]))
    'find c1: anchored -> pi1 (case 3: ok, -)'
    """

    def __init__(
        self,
        vocabulary: Vocabulary = DEFAULT_VOCABULARY,
        *,
        track_factory: TrackFactory | None = None,
        cautious: bool = False,
        gate: Mapping[int, float] | None = None,
        relocation_rate: float = 1.0 / 3600.0,
    ) -> None:
        if (
            isinstance(relocation_rate, bool)
            or not isinstance(relocation_rate, int | float | np.integer | np.floating)
            or not np.isfinite(relocation_rate)
            or relocation_rate < 0
        ):
            raise InvalidParameterError(
                "AnchorStore: relocation_rate must be a finite number >= 0, "
                f"got {relocation_rate!r}"
            )
        self.relocation_rate = float(relocation_rate)
        self.vocabulary = vocabulary
        self.track_factory: TrackFactory = track_factory or StaticTrack.from_percept
        self.cautious = cautious
        self.gate = dict(gate) if gate is not None else None
        self._anchors: dict[str, Anchor] = {}

    # ------------------------------------------------------------ container
    def __getitem__(self, symbol: str) -> Anchor:
        try:
            return self._anchors[symbol]
        except KeyError:
            known = ", ".join(sorted(self._anchors)) or "none"
            raise UnknownSymbolError(
                f"symbol {symbol!r} has no anchor (anchored: {known})"
            ) from None

    def __contains__(self, symbol: object) -> bool:
        return symbol in self._anchors

    def __iter__(self) -> Iterator[Anchor]:
        return iter(list(self._anchors.values()))

    def __len__(self) -> int:
        return len(self._anchors)

    def remove(self, symbol: str) -> Anchor:
        """Forget the anchor of ``symbol`` and return it."""
        anchor = self[symbol]
        del self._anchors[symbol]
        return anchor

    # -------------------------------------------------------------- helpers
    def _description(self, symbol: str, description: ObjectDescription | str) -> ObjectDescription:
        if isinstance(description, str):
            return parse_description(description, self.vocabulary, primary=symbol)
        if not isinstance(description, ObjectDescription):
            raise DescriptionError(
                f"description of {symbol!r} must be an ObjectDescription or text, got "
                f"{type(description).__name__}"
            )
        if description.symbol != symbol:
            raise DescriptionError(
                f"the description is of symbol {description.symbol!r}, not {symbol!r}"
            )
        return description.check(self.vocabulary)

    def _remembered(
        self, description: ObjectDescription, percept: Percept
    ) -> dict[str, tuple[str, ...]]:
        props = {p.name: p.values for p in description.properties}
        for name, dist in percept.properties.items():
            if name not in self.vocabulary.properties:
                continue
            value = percept.most_likely(name)
            if value is None or dist[value] < 0.5:
                continue
            wanted = props.get(name)
            if wanted is None or value in wanted:
                props[name] = (value,)
        return props

    def _link(
        self, symbol: str, description: ObjectDescription, percept: Percept, time: float
    ) -> Anchor:
        old = self._anchors.get(symbol)
        track: PositionTrack | None = None
        if percept.position is not None and percept.covariance is not None:
            if old is not None and old.track is not None:
                track = old.track
                track.update(percept.position, percept.covariance, time)
            else:
                track = self.track_factory(percept)
        remembered = self._remembered(description, percept)
        if old is not None:
            merged = dict(old.properties)
            merged.update(remembered)
            remembered = merged
        anchor = Anchor(symbol, description, percept, remembered, track, time)
        if old is not None:
            anchor.history = [*old.history]
        anchor.history.append((time, percept.id))
        self._anchors[symbol] = anchor
        return anchor

    @staticmethod
    def _time(percepts: list[Percept], time: float | None) -> float:
        if time is not None:
            t = float(time)
            if not np.isfinite(t):
                raise InvalidPerceptError(f"time {time!r} is not finite")
            return t
        return max((p.time for p in percepts), default=0.0)

    # ------------------------------------------------------- functionalities
    def find(
        self,
        symbol: str,
        description: ObjectDescription | str,
        percepts: Iterable[Percept],
        *,
        time: float | None = None,
        relate: RelationDegree = relation_degree,
    ) -> Outcome:
        """Find: link ``symbol`` to the percept that matches its description.

        Returns an outcome with status ``ANCHORED`` (case 3, case 4 when not
        cautious, case 5 indefinite), ``AMBIGUOUS`` (observe), ``NOT_FOUND``
        (search) or ``CONFLICT`` (case 5 definite); the situation is attached.
        ``relate`` gives the degree of a relation between two percepts
        (:func:`~anchoring.matching.relation_degree` by default).
        """
        desc = self._description(symbol, description)
        ps = merge_percepts(check_report(percepts))
        t = self._time(ps, time)
        situation = find_situation(desc, ps, self.vocabulary, cautious=self.cautious, relate=relate)
        chosen = situation.selected
        if chosen is None:
            return Outcome(
                Functionality.FIND,
                symbol,
                _status_of(situation),
                situation,
                None,
                _reason(situation),
            )
        anchor = self._link(symbol, desc, chosen.percept, t)
        return Outcome(
            Functionality.FIND, symbol, Status.ANCHORED, situation, anchor, str(situation.outcome)
        )

    def anchor(
        self,
        symbol: str,
        percept: Percept | None,
        *,
        description: ObjectDescription | str | None = None,
        time: float | None = None,
    ) -> Outcome:
        """The recovery plan's decision ``(anchor s x)``: link ``symbol`` to ``percept``.

        ``percept=None`` is ``(anchor s f)``: no perceived object is the
        symbol's; an existing anchor is left as it is and the outcome says so.
        """
        if percept is None:
            return Outcome(Functionality.ANCHOR, symbol, Status.NOT_FOUND, None, None,
                           "the recovery decided that no perceived object matches")  # fmt: skip
        if description is None:
            if symbol not in self._anchors:
                raise UnknownSymbolError(
                    f"anchor({symbol!r}): the symbol has no anchor yet, so give its description"
                )
            desc = self._anchors[symbol].description
        else:
            desc = self._description(symbol, description)
        t = self._time([percept], time)
        anchor = self._link(symbol, desc, percept, t)
        return Outcome(
            Functionality.ANCHOR, symbol, Status.ANCHORED, None, anchor, "decided by recovery"
        )

    def _gated(
        self, anchor: Anchor, percepts: list[Percept], t: float
    ) -> list[tuple[float, Percept]]:
        out: list[tuple[float, Percept]] = []
        if anchor.track is None:
            return out
        for p in percepts:
            if p.position is None or p.covariance is None:
                continue
            d2 = anchor.track.mahalanobis2(p.position, p.covariance, t)
            if d2 <= gate_threshold(
                min(p.position.size, anchor.track.predict(t)[0].size), self.gate
            ):
                out.append((d2, p))
        return out

    def track(
        self, symbol: str, percepts: Iterable[Percept], *, time: float | None = None
    ) -> Outcome:
        """Track: update the anchor of ``symbol`` from the percept inside its gate.

        Percepts that contradict the anchor's remembered properties are
        ignored; among those inside the position gate the nearest (in
        Mahalanobis distance) updates the anchor. No percept in the gate
        gives ``LOST`` (call :meth:`reacquire` when the object is in view again).
        """
        anchor = self[symbol]
        ps = merge_percepts(check_report(percepts))
        t = self._time(ps, time)
        desc = anchor.reacquire_description(self.vocabulary).own()
        usable = [p for p in ps if match(desc, p, self.vocabulary).kind is not MatchKind.NONE]
        gated = self._gated(anchor, usable, t)
        if not gated:
            return Outcome(Functionality.TRACK, symbol, Status.LOST, None, anchor,
                           f"no matching percept inside the gate of {symbol}")  # fmt: skip
        d2, best = min(gated, key=lambda g: g[0])
        updated = self._link(symbol, anchor.description, best, t)
        return Outcome(Functionality.TRACK, symbol, Status.UPDATED, None, updated,
                       f"nearest in gate: d2={d2:.3g} of {len(gated)} gated")  # fmt: skip

    def reacquire(
        self,
        symbol: str,
        percepts: Iterable[Percept],
        *,
        time: float | None = None,
        relate: RelationDegree = relation_degree,
    ) -> Outcome:
        """Reacquire: find the anchored object again after it was out of view.

        The description is definite and adds the remembered properties; the
        predicted position gates the candidates (a percept outside the gate
        is not the object; one without a position cannot be gated and counts
        as partial). The situation is classified by the table of cases like
        Find's: several gated candidates that the remembered properties cannot
        tell apart are the paper's displaced gas bottles (fail, observe).
        ``relate`` is as in :meth:`find`.
        """
        anchor = self[symbol]
        ps = merge_percepts(check_report(percepts))
        t = self._time(ps, time)
        desc = anchor.reacquire_description(self.vocabulary)

        def gate(p: Percept) -> tuple[MatchKind, float]:
            if anchor.track is None or p.position is None or p.covariance is None:
                return MatchKind.PARTIAL, 1.0
            d2 = anchor.track.mahalanobis2(p.position, p.covariance, t)
            dim = min(p.position.size, anchor.track.predict(t)[0].size)
            if d2 <= gate_threshold(dim, self.gate):
                return MatchKind.FULL, float(np.exp(-0.5 * d2))
            # outside the gate: not where the object was left, but it may have been moved
            moved = 1.0 - float(np.exp(-self.relocation_rate * max(0.0, t - anchor.time)))
            if moved <= 1e-6:
                return MatchKind.NONE, 0.0
            return MatchKind.PARTIAL, moved

        situation = find_situation(
            desc, ps, self.vocabulary, cautious=self.cautious, gate=gate, relate=relate
        )
        displaced = ""
        if not situation.candidates and anchor.track is not None:
            # Nothing inside the gate: if percepts still match the remembered
            # properties, the object was moved (paper §5, setup b) and its old
            # position says nothing; the properties alone must decide.
            loose = find_situation(desc, ps, self.vocabulary, cautious=self.cautious, relate=relate)
            if loose.candidates:
                situation = loose
                displaced = "displaced: no candidate inside the position gate; "
        chosen = situation.selected
        if chosen is None:
            status = _status_of(situation)
            reason = displaced + _reason(situation)
            return Outcome(Functionality.REACQUIRE, symbol, status, situation, anchor, reason)
        updated = self._link(symbol, anchor.description, chosen.percept, t)
        reason = displaced + str(situation.outcome)
        return Outcome(Functionality.REACQUIRE, symbol, Status.ANCHORED, situation, updated, reason)

    def _repr_markdown_(self) -> str:
        rows = []
        for a in self._anchors.values():
            pos = a.position()
            at = "-" if pos is None else str(np.round(pos[0], 3).tolist())
            props = ", ".join(f"{k}={'|'.join(v)}" for k, v in a.properties.items())
            rows.append([a.symbol, a.percept.id, at, props])
        return markdown_table(["symbol", "percept", "position", "remembered"], rows)
