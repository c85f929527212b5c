"""Fossen and Strand passive nonlinear observer (wave filter, bias and velocity estimation) for tugdp."""
