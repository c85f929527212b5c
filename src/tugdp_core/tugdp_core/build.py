"""Builders every package shares, from scenario values (a Scenario or any key -> value
mapping, first argument `v`): the poses A and B, the tug set, the number of steps.

Each package builds its own cores the same way (tugdp_<pkg>.build). A node's scenario keys
are what its builders read (tugdp_core.keys), so they are never listed by hand.
"""
from __future__ import annotations

import math

import numpy as np

from tugdp_core.maths import Vec
from tugdp_core.spec import Values
from tugdp_core.tugs import TugConfig


def start(v: Values) -> Vec:
    """Start pose A [x (m), y (m), psi (rad)], NED."""
    x, y = v['ship.start_xy_m']
    return np.array([float(x), float(y), math.radians(v['ship.start_psi_deg'])])


def target(v: Values) -> Vec:
    """Target pose B [x (m), y (m), psi (rad)], NED."""
    x, y = v['ship.target_xy_m']
    return np.array([float(x), float(y), math.radians(v['ship.target_psi_deg'])])


def tugs(v: Values) -> TugConfig:
    """The tug set: contact points (m, body FRD), push angles (rad), limits f_max (N)."""
    return TugConfig(contact_x=np.array(v['tugs.contact_x_m'], dtype=float),
                     contact_y=np.array(v['tugs.contact_y_m'], dtype=float),
                     push_angle=np.radians(np.array(v['tugs.push_angle_deg'], dtype=float)),
                     f_max=np.array(v['tugs.f_max_n'], dtype=float))


def steps(v: Values) -> int:
    """Number of control periods in the run."""
    return round(float(v['run.duration_s']) / float(v['run.control_period_s']))


def step_at(t: float, h: float) -> int:
    """The first step k with t_k = k h at or after t (s), within 1e-9 of a period."""
    return math.ceil(t / h - 1e-9)


def flush_steps(v: Values) -> int:
    """Control steps between two flushes of the recorder (its crash loses at most these)."""
    period, h = float(v['recording.flush_period_s']), float(v['run.control_period_s'])
    n = period / h
    if not (math.isfinite(n) and n >= 1.0 - 1e-9 and abs(n - round(n)) <= 1e-9):
        raise ValueError(f'recording.flush_period_s = {period:g} s must be a whole number of control periods '
                         f'(run.control_period_s = {h:g} s)')
    return round(n)


def rate_divider(rate_hz: float, control_period_s: float, name: str) -> int:
    """Control steps between two samples of a sensor at rate_hz; ValueError unless the rate
    divides the control rate."""
    if not (rate_hz > 0.0 and math.isfinite(rate_hz)):
        raise ValueError(f'{name}: rate must be > 0 Hz, got {rate_hz}')
    div = 1.0 / (rate_hz * control_period_s)
    if div < 1.0 - 1e-9 or abs(div - round(div)) > 1e-9:
        raise ValueError(f'{name}: rate {rate_hz} Hz must be the control rate '
                         f'{1.0 / control_period_s:g} Hz divided by an integer')
    return round(div)
