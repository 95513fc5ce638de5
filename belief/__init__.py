"""The belief package of anchor-recovery (see DESIGN.md)."""

# --- The planner's compiled belief state (belief/worlds.py, from the planning work). ---
# Explicit re-exports (``X as X``), so this block merges with other exports unchanged.
from belief.worlds import OutcomeTable as OutcomeTable
from belief.worlds import Semantics as Semantics
from belief.worlds import WorldTable as WorldTable
from belief.worlds import belief_key as belief_key
# --- end of the planning block ---
