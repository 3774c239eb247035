"""Analyses built on the core: Floquet stability (P1); the D3 link budget, boom thermal balance and
mission success score."""
