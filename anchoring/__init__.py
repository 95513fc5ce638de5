"""Perceptual anchoring with ambiguity detection (Broxvall et al., §2-§3).

The anchoring core connects symbols to percepts:

* descriptions (:mod:`anchoring.description`, :mod:`anchoring.syntax`): definite
  or indefinite, with properties and (nested) relations, in the paper's syntax or
  built in Python;
* vocabularies (:mod:`anchoring.vocabulary`): which properties and relations
  exist, as data;
* percepts (:mod:`anchoring.percept`), with the robot-relative measurements
  behind their positions (:mod:`anchoring.measurement`), and matching (:mod:`anchoring.matching`):
  full, partial or none, with graded degrees;
* the table of cases 1-5 (:mod:`anchoring.cases`) and relational anchoring
  candidates (:mod:`anchoring.relational`);
* anchors and the store with Find, Track and Reacquire (:mod:`anchoring.anchors`).

``anchoring`` imports only numpy: it knows nothing of gtsam, planners or open3d.
"""

from anchoring.anchors import Anchor, AnchorStore, Functionality, Outcome, Status
from anchoring.cases import Case, CaseOutcome, RecoveryAction, Result, case_of, classify
from anchoring.description import (
    Definiteness,
    Description,
    ObjectDescription,
    PropertyConstraint,
    RelatedObject,
    RelationConstraint,
    a,
    the,
)
from anchoring.errors import (
    AnchoringError,
    ContradictoryDescriptionError,
    DescriptionError,
    DescriptionInsufficient,
    InvalidMeasurementError,
    InvalidPerceptError,
    InvalidTrackError,
    InvalidValueError,
    ParseError,
    UndeclaredSymbolError,
    UnknownPropertyError,
    UnknownSymbolError,
)
from anchoring.matching import Match, MatchKind, match, relation_degree
from anchoring.measurement import Odometry, PoseFix, RelativeMeasurement
from anchoring.percept import Percept
from anchoring.relational import CandidateKind, RelationalCandidate, Situation, find_situation
from anchoring.syntax import parse_description
from anchoring.tracks import PositionTrack, StaticTrack
from anchoring.vocabulary import (
    DEFAULT_VOCABULARY,
    PropertySpec,
    RelationMeasure,
    RelationSpec,
    Vocabulary,
)

__all__ = [
    "DEFAULT_VOCABULARY",
    "Anchor",
    "AnchorStore",
    "AnchoringError",
    "CandidateKind",
    "Case",
    "CaseOutcome",
    "ContradictoryDescriptionError",
    "Definiteness",
    "Description",
    "DescriptionError",
    "DescriptionInsufficient",
    "Functionality",
    "InvalidMeasurementError",
    "InvalidPerceptError",
    "InvalidTrackError",
    "InvalidValueError",
    "Match",
    "MatchKind",
    "ObjectDescription",
    "Odometry",
    "Outcome",
    "ParseError",
    "Percept",
    "PoseFix",
    "PositionTrack",
    "PropertyConstraint",
    "PropertySpec",
    "RecoveryAction",
    "RelatedObject",
    "RelationConstraint",
    "RelationMeasure",
    "RelationSpec",
    "RelationalCandidate",
    "RelativeMeasurement",
    "Result",
    "Situation",
    "StaticTrack",
    "Status",
    "UndeclaredSymbolError",
    "UnknownPropertyError",
    "UnknownSymbolError",
    "Vocabulary",
    "a",
    "case_of",
    "classify",
    "find_situation",
    "match",
    "parse_description",
    "relation_degree",
    "the",
]
