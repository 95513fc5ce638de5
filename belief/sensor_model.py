"""The one sensor model: what each sensor observes, from where, at what cost, how reliably.

Paper §4-§5: the recovery plan's observation actions look for a mark, smell
with the electronic nose, and look around for a missing object; the paper's
failures came from sensors that were wrong. A :class:`SensorModel` declares,
for every property and relation a sensor can observe (and for ``presence``,
an object not seen yet), an :class:`Observable`: the sensor, where it can be
observed from (:class:`From`), the cost of the sensing action and the
likelihood of each report given the true value (:class:`Detection`,
:class:`Accuracy`, :class:`Confusion`).

It is data, in the project's s-expression style (``belief/models/default.sensors``
is the library's own; :meth:`SensorModel.load` reads a user's), and it is the
only place these numbers live:

* the planner's outcome weights in the noisy modes (:meth:`SensorModel.reports`,
  applied by :class:`planning.grounding.CompiledProblem`);
* the gtsam record's factors (:mod:`belief.record`, through
  :meth:`Observable.table`);
* the simulator's default noise (``sensors.noise.SensorNoise``);
* the sensing actions of the recovery domain that its file does not write out
  (``planning.recovery.domain``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from enum import Enum
from functools import cache
from importlib import resources
from pathlib import Path
from types import MappingProxyType

import numpy as np

from anchoring.errors import ParseError
from anchoring.sexpr import Atom, Node, SList, is_atom, read, read_file
from belief.errors import BeliefError, InvalidNoiseError
from belief.observation import Observation

__all__ = [
    "PRESENCE",
    "Accuracy",
    "Confusion",
    "Detection",
    "From",
    "Likelihood",
    "Observable",
    "SensorModel",
    "SensorModelParseError",
]

PRESENCE = "presence"
"""The observable "an object not seen yet is in view" (observed as ``(seen! s = t)``)."""

_TOLERANCE = 1e-9


class SensorModelParseError(ParseError, BeliefError):
    """A sensor-model text that is not well formed (names the source, line and column)."""


class From(Enum):
    """Where an observable can be observed from."""

    ANY = "any"
    """Any place: the sensor is aimed at the object (a camera's colour)."""
    NEAR = "near"
    """Only the place next to the object (the e-nose, a weight scale)."""
    FACING = "facing"
    """Only the place a viewpoint-dependent feature faces (the paper's mark)."""
    VIEWPOINT = "viewpoint"
    """``presence``: only a place from which the object is visible."""


def _probability(value: object, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise InvalidNoiseError(f"{what} = {value!r} is not a number")
    v = float(value)
    if not 0.0 <= v <= 1.0 or not np.isfinite(v):
        raise InvalidNoiseError(f"{what} = {value} is not a probability")
    return v


@dataclass(frozen=True, slots=True)
class Detection:
    """A t/f feature: ``P(report t | t) = detection``, ``P(report t | f) = false_alarm``."""

    detection: float
    false_alarm: float

    def __post_init__(self) -> None:
        d = _probability(self.detection, "detection")
        fa = _probability(self.false_alarm, "false-alarm")
        if d <= fa:
            raise InvalidNoiseError(
                f"detection {d} must exceed the false-alarm rate {fa}, or a report tells nothing"
            )
        object.__setattr__(self, "detection", d)
        object.__setattr__(self, "false_alarm", fa)

    def distribution(self, true: str, reported: Sequence[str]) -> dict[str, float]:
        """``P(report | true)`` over ``t`` and ``f``."""
        p_t = self.detection if true == "t" else self.false_alarm
        return {"t": p_t, "f": 1.0 - p_t}

    def perfect(self) -> Detection:
        """The same feature seen without error."""
        return Detection(1.0, 0.0)

    def text(self) -> str:
        """The likelihood in the file's syntax."""
        return f":detection {self.detection!r} :false-alarm {self.false_alarm!r}"


@dataclass(frozen=True, slots=True)
class Accuracy:
    """An open domain: the true value is reported with ``accuracy``, errors spread evenly.

    ``classes`` is how many values the sensor tells apart. A problem's value
    ``other`` stands for the classes its hypotheses do not name (the odours
    that are not the described one).
    """

    accuracy: float
    classes: int = 5

    def __post_init__(self) -> None:
        object.__setattr__(self, "accuracy", _probability(self.accuracy, "accuracy"))
        k = self.classes
        if isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 2:
            raise InvalidNoiseError(f"classes = {k!r} must be an integer of at least 2")

    def distribution(self, true: str, reported: Sequence[str]) -> dict[str, float]:
        """``P(report | true)`` over ``reported`` (and ``true``), ``other`` lumping the rest."""
        vals = list(dict.fromkeys([*reported, true]))
        a, k = self.accuracy, self.classes
        wrong = (1.0 - a) / (k - 1)
        out: dict[str, float] = {}
        for r in vals:
            if r == true:
                out[r] = a if true != "other" else 1.0 - wrong
            elif true == "other":
                out[r] = wrong
            elif r == "other":
                out[r] = 1.0 - a
            else:
                out[r] = wrong
        total = sum(out.values())
        return {r: p / total for r, p in out.items()}

    def perfect(self) -> Accuracy:
        """The same sensor without error."""
        return Accuracy(1.0, self.classes)

    def text(self) -> str:
        """The likelihood in the file's syntax."""
        return f":accuracy {self.accuracy!r} :classes {self.classes}"


@dataclass(frozen=True, slots=True)
class Confusion:
    """A closed domain: ``matrix[i, j] = P(report values[j] | true values[i])``."""

    values: tuple[str, ...]
    matrix: tuple[tuple[float, ...], ...]

    def __post_init__(self) -> None:
        vals = tuple(self.values)
        if len(vals) < 2 or len(set(vals)) != len(vals) or not all(is_atom(v) for v in vals):
            raise InvalidNoiseError(f"confusion values must be 2 or more distinct atoms: {vals}")
        try:
            m = np.asarray(self.matrix, dtype=np.float64)
        except (TypeError, ValueError):
            raise InvalidNoiseError(f"confusion matrix {self.matrix!r} is not numbers") from None
        if m.shape != (len(vals), len(vals)):
            raise InvalidNoiseError(
                f"a confusion matrix over {len(vals)} values must be {len(vals)}x{len(vals)}, "
                f"got shape {m.shape}"
            )
        if not np.all(np.isfinite(m)) or np.any(m < 0) or np.any(m > 1):
            # > 1 first: a row of huge entries would overflow its sum
            raise InvalidNoiseError("confusion matrix entries must be probabilities in [0, 1]")
        bad = np.nonzero(np.abs(m.sum(axis=1) - 1.0) > 1e-6)[0]
        if bad.size:
            raise InvalidNoiseError(
                f"confusion matrix row {vals[int(bad[0])]} sums to {m[bad[0]].sum():.6g}, not 1"
            )
        m = m / m.sum(axis=1, keepdims=True)  # rows within the tolerance: exact distributions
        object.__setattr__(self, "values", vals)
        object.__setattr__(self, "matrix", tuple(tuple(float(x) for x in row) for row in m))

    def distribution(self, true: str, reported: Sequence[str]) -> dict[str, float]:
        """``P(report | true)`` over every value of the domain."""
        if true not in self.values:
            raise BeliefError(f"value {true!r} is not one of {' '.join(self.values)}")
        row = self.matrix[self.values.index(true)]
        return dict(zip(self.values, row, strict=True))

    def perfect(self) -> Confusion:
        """The identity confusion."""
        n = len(self.values)
        return Confusion(
            self.values, tuple(tuple(float(i == j) for j in range(n)) for i in range(n))
        )

    def text(self) -> str:
        """The likelihood in the file's syntax."""
        rows = " ".join("(" + " ".join(repr(x) for x in r) + ")" for r in self.matrix)
        return f":values ({' '.join(self.values)}) :confusion ({rows})"


Likelihood = Detection | Accuracy | Confusion


@dataclass(frozen=True, slots=True)
class Observable:
    """One property, relation or ``presence`` that a sensor observes.

    Attributes
    ----------
    name : str
        The property or relation (as in the vocabulary), or :data:`PRESENCE`.
    sensor : str
        The sensor that observes it (``camera``, ``e-nose``, a user's ``scale``):
        the executor asks the robot for this sensor by name.
    where : From
        Where it can be observed from.
    cost : float
        The cost of one observation (of the generated sensing action).
    likelihood : Likelihood
        ``P(report | true value)``.
    action : str
        The generated sensing action's name.
    """

    name: str
    sensor: str
    where: From
    cost: float
    likelihood: Likelihood
    action: str = ""

    def __post_init__(self) -> None:
        for what, v in (("name", self.name), ("sensor", self.sensor)):
            if not is_atom(v):
                raise InvalidNoiseError(f"observable {what} {v!r} is not an atom")
        if isinstance(self.cost, bool) or not isinstance(self.cost, int | float):
            raise InvalidNoiseError(f"{self.name}: cost {self.cost!r} is not a number")
        if not np.isfinite(self.cost) or self.cost < 0:
            raise InvalidNoiseError(f"{self.name}: cost {self.cost} must be finite and >= 0")
        if self.where is From.FACING and not isinstance(self.likelihood, Detection):
            raise InvalidNoiseError(
                f"{self.name}: a feature seen only from the place it faces is t/f "
                "(give :detection and :false-alarm)"
            )
        object.__setattr__(self, "cost", float(self.cost))
        object.__setattr__(self, "action", self.action or f"observe-{self.name}")

    @property
    def observation(self) -> str:
        """The name of its observation fluent: ``mark!``, ``seen!`` for presence."""
        return "seen!" if self.name == PRESENCE else f"{self.name}!"

    def distribution(self, true: str, reported: Sequence[str] = ()) -> dict[str, float]:
        """``P(report | true)``: for a facing feature, ``true`` is ``t`` when it faces the robot."""
        return self.likelihood.distribution(true, reported)

    def table(self, truths: Sequence[str], reports: Sequence[str]) -> np.ndarray:
        """``P(report | truth)`` as an array ``(len(truths), len(reports))``, rows summing to 1.

        The table of a gtsam ``DiscreteConditional`` (:mod:`belief.record`)
        and of the planner's noisy outcomes alike.
        """
        rows = []
        for t in truths:
            d = self.distribution(t, reports)
            row = np.array([d.get(r, 0.0) for r in reports])
            if abs(row.sum() - 1.0) > 1e-6:
                raise BeliefError(
                    f"{self.name}: reports {list(reports)} do not cover what the sensor may say "
                    f"about {t!r} ({d})"
                )
            rows.append(row)
        return np.array(rows)

    def text(self) -> str:
        """The entry in the file's syntax."""
        return (
            f"(observe {self.name} :sensor {self.sensor} :from {self.where.value} "
            f":action {self.action} :cost {self.cost!r} {self.likelihood.text()})"
        )


@dataclass(frozen=True)
class SensorModel:
    """What every sensor observes (see the module docstring).

    Examples
    --------
    >>> model = SensorModel.default()
    >>> model["mark"].likelihood
    Detection(detection=0.92, false_alarm=0.02)
    >>> model.by_observation("odor!").sensor
    'e-nose'
    """

    name: str
    observables: Mapping[str, Observable] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for key, o in self.observables.items():
            if key != o.name:
                raise InvalidNoiseError(f"observable registered as {key!r} is named {o.name!r}")
        object.__setattr__(self, "observables", MappingProxyType(dict(self.observables)))

    def __hash__(self) -> int:
        return hash((self.name, tuple(self.observables.values())))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SensorModel):
            return NotImplemented
        return self.name == other.name and dict(self.observables) == dict(other.observables)

    def __getitem__(self, name: str) -> Observable:
        try:
            return self.observables[name]
        except KeyError:
            known = ", ".join(self.observables) or "nothing"
            raise BeliefError(
                f"the sensor model {self.name!r} has no observable {name!r} (it declares {known})"
            ) from None

    def __contains__(self, name: object) -> bool:
        return name in self.observables

    def by_observation(self, observation: str) -> Observable | None:
        """The observable reported as ``observation`` (``mark!``, ``seen!``), if declared."""
        name = PRESENCE if observation == "seen!" else observation.removesuffix("!")
        return self.observables.get(name) if observation.endswith("!") else None

    # ------------------------------------------------------------ variants
    @staticmethod
    @cache
    def default() -> SensorModel:
        """The library's hand-set model, ``belief/models/default.sensors``."""
        return _shipped("default.sensors")

    @staticmethod
    @cache
    def calibrated() -> SensorModel:
        """The camera's measured model, ``belief/models/calibrated.sensors``.

        Written by ``python -m experiments calibrate`` (its header says how):
        the default's observables with ``mark``, ``presence``, ``shape`` and
        ``color`` measured against the simulator's ground truth.
        """
        return _shipped("calibrated.sensors")

    def perfect(self) -> SensorModel:
        """The same sensors, never wrong (the paper's model: every observation trusted)."""
        return SensorModel(
            f"{self.name}-perfect",
            {k: replace(o, likelihood=o.likelihood.perfect()) for k, o in self.observables.items()},
        )

    def with_(self, *observables: Observable, **likelihoods: Likelihood) -> SensorModel:
        """A copy with observables added or replaced, or only their likelihoods changed.

        ``model.with_(mark=Detection(0.8, 0.05))`` keeps the mark's sensor,
        place and cost; ``model.with_(Observable("mass", "scale", From.NEAR, 2, ...))``
        declares a new sensor.
        """
        obs = dict(self.observables)
        for o in observables:
            obs[o.name] = o
        for key, lik in likelihoods.items():
            name = key.replace("_", "-")
            obs[name] = replace(self[name], likelihood=lik)
        return SensorModel(self.name, obs)

    # ------------------------------------------------------------ the planner's noise
    def reports(
        self,
        observations: tuple[Observation, ...],
        values: Mapping[tuple[str, tuple[str, ...]], Sequence[str]],
    ) -> list[tuple[tuple[Observation, ...], float]]:
        """What a sensor may report for a noise-free outcome, with probabilities.

        Parameters
        ----------
        observations : tuple of Observation
            The noise-free outcome's observations, ``(mark! pi2 = f)``, or
            ``(seen! b1 = t)`` and ``(near! b1 = pi1)``. The first one is the
            sensor's report; the others ride along with it.
        values : mapping of (str, tuple of str) to sequence of str
            For each observed fluent instance (an :attr:`Observation.key`,
            ``("odor!", ("pi3",))``), the values the action's outcomes take
            (``("ethanol", "other")``).

        Returns
        -------
        list of (tuple of Observation, float)
            The reported outcomes and their probabilities (summing to 1). An
            observation the model does not declare is reported as it is; a
            missed object (``presence``) reports only ``(seen! s = f)``.

        Examples
        --------
        >>> seen = Observation("mark!", ("pi2",), "t")
        >>> reports = SensorModel.default().reports((seen,), {})
        >>> [(" ".join(map(str, r)), round(p, 12)) for r, p in reports]
        [('(mark! pi2 = t)', 0.92), ('(mark! pi2 = f)', 0.08)]
        """
        if not observations:
            return [((), 1.0)]
        first, rest = observations[0], observations[1:]
        obs = self.by_observation(first.name)
        if obs is None:
            return [(observations, 1.0)]
        if obs.name == PRESENCE:
            if first.value != "t":
                return [(observations, 1.0)]
            # a miss reports only (seen! s = f): where the object is near is not observed then
            p = obs.distribution("t")["t"]
            out = [(observations, p), ((Observation(first.name, first.args, "f"),), 1.0 - p)]
        else:
            dist = obs.distribution(first.value, list(values.get(first.key, (first.value,))))
            out = [((Observation(first.name, first.args, r), *rest), p) for r, p in dist.items()]
        return [(reported, p) for reported, p in out if p > 0.0]

    # ------------------------------------------------------------ the file format
    @classmethod
    def parse(cls, text: str, source: str = "<sensor model>") -> SensorModel:
        """Read a ``(sensor-model NAME (observe ...) ...)`` text (see ``default.sensors``)."""
        try:
            forms = read(text, source)
        except ParseError as e:
            raise SensorModelParseError(e.reason, e.source, e.line, e.column) from None
        if len(forms) != 1 or not isinstance(forms[0], SList) or forms[0].head() != "sensor-model":
            node = forms[0] if forms else None
            raise SensorModelParseError(
                "expected one (sensor-model NAME (observe ...) ...) form",
                source,
                node.line if node else 1,
                node.column if node else 1,
            )
        top = forms[0]
        if len(top) < 2 or not isinstance(top[1], Atom):
            raise SensorModelParseError(
                "the sensor model needs a name", source, top.line, top.column
            )
        observables: dict[str, Observable] = {}
        for node in top.items[2:]:
            o = _observable(node, source)
            if o.name in observables:
                raise SensorModelParseError(
                    f"{o.name} is declared twice", source, node.line, node.column
                )
            observables[o.name] = o
        return cls(top[1].text, observables)

    @classmethod
    def load(cls, path: str | Path) -> SensorModel:
        """Read a sensor-model file."""
        p = Path(path)
        if not p.exists():
            raise BeliefError(f"{p}: no such sensor-model file")
        try:  # regular files of at most 4 MiB: a FIFO or a device is refused without blocking
            text = read_file(p)
        except SensorModelParseError:
            raise
        except ParseError as e:
            raise SensorModelParseError(e.reason, e.source, e.line, e.column) from None
        return cls.parse(text, str(p))

    def text(self) -> str:
        """The model in the file's syntax (``parse(model.text()) == model``)."""
        body = "\n".join(f"  {o.text()}" for o in self.observables.values())
        return f"(sensor-model {self.name}\n{body})\n"


def _shipped(name: str) -> SensorModel:
    """A model of ``belief/models`` (package data)."""
    res = resources.files("belief") / "models" / name
    return SensorModel.parse(res.read_text(encoding="utf-8"), f"belief/models/{name}")


def _observable(node: Node, source: str) -> Observable:
    def fail(msg: str, at: Node) -> SensorModelParseError:
        return SensorModelParseError(msg, source, at.line, at.column)

    if not isinstance(node, SList) or node.head() != "observe" or len(node) < 2:
        raise fail("expected (observe NAME :sensor S :from WHERE ...)", node)
    name = node[1]
    if not isinstance(name, Atom):
        raise fail("the observable's name must be an atom", name)
    opts: dict[str, Node] = {}
    items = node.items[2:]
    if len(items) % 2:
        raise fail(f"{name.text}: options come in pairs (:key value)", node)
    for key, val in zip(items[::2], items[1::2], strict=True):
        if not isinstance(key, Atom) or not key.text.startswith(":"):
            raise fail(f"{name.text}: expected an option such as :sensor, found {key}", key)
        if key.text in opts:
            raise fail(f"{name.text}: option {key.text} given twice", key)
        opts[key.text] = val
    known = {":sensor", ":from", ":action", ":cost", ":detection", ":false-alarm", ":accuracy",
             ":classes", ":values", ":confusion"}  # fmt: skip
    for key_text in opts:
        if key_text not in known:
            raise fail(f"{name.text}: unknown option {key_text}", node)

    def given(key: str, has_default: bool) -> Node | None:
        """The option's value, ``None`` when absent with a default, an error when required."""
        v = opts.get(key)
        if v is None and not has_default:
            raise fail(f"{name.text}: {key} is missing", node)
        return v

    def atom(key: str, default: str | None = None) -> str:
        v = given(key, default is not None)
        if v is None:
            return default  # type: ignore[return-value]
        if not isinstance(v, Atom):
            raise fail(f"{name.text}: {key} must be an atom", v)
        return v.text

    def number(key: str, default: float | None = None) -> float:
        v = given(key, default is not None)
        if v is None:
            return default  # type: ignore[return-value]
        try:
            if not isinstance(v, Atom):
                raise ValueError
            return float(v.text)
        except ValueError:
            raise fail(f"{name.text}: {key} must be a number, found {v}", v) from None

    try:
        where = From(atom(":from"))
    except ValueError:
        raise fail(
            f"{name.text}: :from must be one of {', '.join(f.value for f in From)}",
            opts[":from"],
        ) from None
    lik: Likelihood
    try:
        if ":detection" in opts:
            lik = Detection(number(":detection"), number(":false-alarm", 0.0))
        elif ":accuracy" in opts:
            lik = Accuracy(number(":accuracy"), int(number(":classes", 5)))
        elif ":confusion" in opts:
            vals = opts.get(":values")
            rows = opts[":confusion"]
            if not isinstance(vals, SList) or not isinstance(rows, SList):
                raise fail(f"{name.text}: :values and :confusion must be lists", node)
            matrix = []
            for row in rows:
                if not isinstance(row, SList):
                    raise fail(f"{name.text}: each :confusion row must be a list", row)
                matrix.append(tuple(float(str(x)) for x in row))
            lik = Confusion(tuple(str(v) for v in vals), tuple(matrix))
        else:
            raise fail(
                f"{name.text}: give a likelihood (:detection, :accuracy or :values/:confusion)",
                node,
            )
        return Observable(
            name.text, atom(":sensor"), where, number(":cost", 1.0), lik, atom(":action", "")
        )
    except (InvalidNoiseError, ValueError) as e:
        if isinstance(e, SensorModelParseError):
            raise
        raise fail(f"{name.text}: {e}", node) from None
