"""The sensors package of anchor-recovery (see DESIGN.md)."""
