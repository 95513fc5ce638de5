"""The experiments package of anchor-recovery (see DESIGN.md)."""
