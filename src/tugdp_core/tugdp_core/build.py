"""Builders every package shares, from scenario values (a Scenario or any key -> value
mapping, first argument `v`): the poses A and B, the tug set, the number of steps; and the
typed configurations (tugdp_core.stage) the stages' own configurations are made of.

Each package builds its own cores the same way (tugdp_<pkg>.build), from its stages'
configurations: a node's scenario keys are what those declare, never listed by hand.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from tugdp_core.maths import Mat, Vec
from tugdp_core.spec import Values
from tugdp_core.stage import StageConfig, key
from tugdp_core.tugs import TugConfig


def pose(xy_m: Any, psi_deg: float) -> Vec:
    """A pose [x (m), y (m), psi (rad)], NED, from its position (m) and heading (deg)."""
    x, y = xy_m
    return np.array([float(x), float(y), math.radians(psi_deg)])


def start(v: Values) -> Vec:
    """Start pose A [x (m), y (m), psi (rad)], NED."""
    return pose(v['ship.start_xy_m'], v['ship.start_psi_deg'])


def target(v: Values) -> Vec:
    """Target pose B [x (m), y (m), psi (rad)], NED."""
    return pose(v['ship.target_xy_m'], v['ship.target_psi_deg'])


def tugs(v: Values) -> TugConfig:
    """The tug set: contact points (m, body FRD), push angles (rad), limits f_max (N)."""
    fleet: Fleet = Fleet.from_values(v)
    return fleet.tugs()


def steps(v: Values) -> int:
    """Number of control periods in the run."""
    timing: Timing = Timing.from_values(v)
    return timing.steps


def step_at(t: float, h: float) -> int:
    """The first step k with t_k = k h at or after t (s), within 1e-9 of a period."""
    return math.ceil(t / h - 1e-9)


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


# -- typed configurations every package shares (tugdp_core.stage) ------------------------
@dataclass(frozen=True)
class Layout(StageConfig):
    """What decides the graph's rows of a run besides its fleet: what its sensors publish."""

    sensors_output: str = key('sensors.output')  # measurement | navsatfix (tugdp_core.graph.SENSOR_ROWS)


@dataclass(frozen=True)
class Clocking(StageConfig):
    """Whose time a run is in: the lockstep's or the wall's; off the lockstep, how old an input may be."""

    clock: str = key('run.clock')  # lockstep | wall
    input_age_limit_s: float = key('run.input_age_limit_s')  # off the lockstep: an input's oldest (s, sim time)

    def __post_init__(self) -> None:
        if self.clock not in CLOCKS:
            raise ValueError(f"run.clock = {self.clock!r}: not one of {', '.join(CLOCKS)}")


CLOCKS = ('lockstep', 'wall')


@dataclass(frozen=True)
class Timing(StageConfig):
    """The run's time grid."""

    h: float = key('run.control_period_s')  # control period (s)
    duration_s: float = key('run.duration_s')  # t_N (s)

    @property
    def steps(self) -> int:
        """N, the number of control periods."""
        return round(self.duration_s / self.h)


@dataclass(frozen=True)
class Poses(StageConfig):
    """A and B, NED."""

    start_xy_m: Vec = key('ship.start_xy_m')
    start_psi_deg: float = key('ship.start_psi_deg')
    target_xy_m: Vec = key('ship.target_xy_m')
    target_psi_deg: float = key('ship.target_psi_deg')

    def start(self) -> Vec:
        return pose(self.start_xy_m, self.start_psi_deg)

    def target(self) -> Vec:
        return pose(self.target_xy_m, self.target_psi_deg)


@dataclass(frozen=True)
class Fleet(StageConfig):
    """The tug set as the DP computer knows it: contact points (m, body FRD), push angles, limits."""

    contact_x_m: Vec = key('tugs.contact_x_m')
    contact_y_m: Vec = key('tugs.contact_y_m')
    push_angle_deg: Vec = key('tugs.push_angle_deg')
    f_max_n: Vec = key('tugs.f_max_n')

    def tugs(self) -> TugConfig:
        return TugConfig(contact_x=np.array(self.contact_x_m, dtype=float),
                         contact_y=np.array(self.contact_y_m, dtype=float),
                         push_angle=np.radians(np.array(self.push_angle_deg, dtype=float)),
                         f_max=np.array(self.f_max_n, dtype=float))


@dataclass(frozen=True)
class Ship(StageConfig):
    """The ship's model, eq. (28): inertia with added mass and linear damping."""

    M: Mat = key('ship.M')  # (kg, kg, kg m^2)
    D: Mat = key('ship.D')  # (kg/s, kg m^2/s)


@dataclass(frozen=True)
class Recording(StageConfig):
    """How the recorder keeps a bag safe."""

    h: float = key('run.control_period_s')  # (s)
    flush_period_s: float = key('recording.flush_period_s')  # (s)

    def flush_steps(self) -> int:
        """Control steps between two flushes of the recorder (its crash loses at most these)."""
        n = self.flush_period_s / self.h
        if not (math.isfinite(n) and n >= 1.0 - 1e-9 and abs(n - round(n)) <= 1e-9):
            raise ValueError(f'recording.flush_period_s = {self.flush_period_s:g} s must be a whole number of '
                             f'control periods (run.control_period_s = {self.h:g} s)')
        return round(n)
