"""The planning package of anchor-recovery (see DESIGN.md)."""
