"""Anchor hypotheses and object positions as beliefs (Broxvall et al., §4).

* :mod:`belief.hypotheses`: the paper's hypothesis formulation, steps 1-3
  (D, D_i, D+_i, D-_i, H_i, no-match, cautious two-match, visible-from);
* :mod:`belief.formula` and :mod:`belief.weighted`: formulas in the paper's
  syntax, and hypotheses as weighted worlds printed as a ptl-problem's
  ``:hypotheses``;
* :mod:`belief.discrete`, :mod:`belief.construct`, :mod:`belief.sensor_models`:
  the belief as a gtsam discrete factor graph, built from the hypotheses,
  updated by sensor-model likelihoods;
* :mod:`belief.dense` and :mod:`belief.possibilistic`: the same belief as a
  dense numpy joint (for the planner) and as possibility degrees;
* :mod:`belief.tracking` (filterpy Kalman tracks, imported lazily) and
  :mod:`belief.landmarks` (gtsam ISAM2 landmarks), fed with a robot's stamped
  odometry, fixes and relative measurements by :mod:`belief.localization`.

``import belief`` does not import filterpy.
"""

from belief.construct import (
    anchor_weights,
    belief_from_hypotheses,
    hypothesis_probabilities,
    rank_hypotheses,
    structure_layout,
    view_evidence,
)
from belief.dense import CompiledObservation, DenseBelief, Layout
from belief.discrete import AnchorBelief, Evidence
from belief.errors import (
    BeliefError,
    BeliefTooLarge,
    InconsistentEvidence,
    PoseStampError,
    UnknownFluentError,
)
from belief.formula import FALSE, TRUE, And, Fact, Formula, Not, Or, conj, disj, models, neg
from belief.hypotheses import formulate
from belief.hypothesis_set import (
    CandidateExtensions,
    Coupling,
    FluentSpec,
    GoalKind,
    Hypothesis,
    HypothesisKind,
    HypothesisSet,
    Viewpoints,
)
from belief.keys import Atom, KeyRegistry, Variable
from belief.landmarks import LandmarkMap, near_degree
from belief.localization import PoseGraph
from belief.object_map import ObjectMap
from belief.possibilistic import PossibilisticBelief, possibilistic_likelihood
from belief.sensor_models import (
    ConfusionModel,
    ObservationModel,
    color_confusion,
    enose,
    mark_detector,
    object_detector,
    shape_confusion,
)
from belief.tracking import KalmanTrack, association_likelihoods, kalman_track_factory
from belief.weighted import WeightedWorld, fact_text, render_hypotheses, worlds_table

__all__ = [
    "FALSE",
    "TRUE",
    "AnchorBelief",
    "And",
    "Atom",
    "BeliefError",
    "BeliefTooLarge",
    "CandidateExtensions",
    "CompiledObservation",
    "ConfusionModel",
    "Coupling",
    "DenseBelief",
    "Evidence",
    "Fact",
    "FluentSpec",
    "Formula",
    "GoalKind",
    "Hypothesis",
    "HypothesisKind",
    "HypothesisSet",
    "InconsistentEvidence",
    "KalmanTrack",
    "KeyRegistry",
    "LandmarkMap",
    "Layout",
    "Not",
    "ObjectMap",
    "ObservationModel",
    "Or",
    "OutcomeTable",
    "PoseGraph",
    "PoseStampError",
    "PossibilisticBelief",
    "Semantics",
    "UnknownFluentError",
    "Variable",
    "Viewpoints",
    "WeightedWorld",
    "WorldTable",
    "anchor_weights",
    "association_likelihoods",
    "belief_from_hypotheses",
    "belief_key",
    "color_confusion",
    "conj",
    "disj",
    "enose",
    "fact_text",
    "formulate",
    "hypothesis_probabilities",
    "kalman_track_factory",
    "mark_detector",
    "models",
    "near_degree",
    "neg",
    "object_detector",
    "possibilistic_likelihood",
    "rank_hypotheses",
    "render_hypotheses",
    "shape_confusion",
    "structure_layout",
    "view_evidence",
    "worlds_table",
]

# --- The planner's compiled belief state (belief/worlds.py, from the planning work). ---
# Explicit re-exports (``X as X``), so this block merges with other exports unchanged.
from belief.worlds import OutcomeTable as OutcomeTable
from belief.worlds import Semantics as Semantics
from belief.worlds import WorldTable as WorldTable
from belief.worlds import belief_key as belief_key
# --- end of the planning block ---
