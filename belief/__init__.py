"""The belief package of anchor-recovery (see DESIGN.md)."""
