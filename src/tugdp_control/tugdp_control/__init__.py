"""Guidance reference model and sliding mode controller for tugdp."""
