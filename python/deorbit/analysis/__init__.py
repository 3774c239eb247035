"""Analyses built on the core: Floquet stability (P1)."""
