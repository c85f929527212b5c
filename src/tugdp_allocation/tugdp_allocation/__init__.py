"""Tug geometry and constrained thrust allocation (OSQP) for four pushing-only tugs."""
