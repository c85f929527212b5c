"""A tug and its radio link from scenario values (a Scenario or a node's parameters): tug i
(1..N) takes the i-th entry of every per-tug key. The tug node and the in-process loop build
from the same values with the same functions.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from tugdp_core import build as core
from tugdp_core.spec import SPEC, Values
from tugdp_tug.link import Link, LinkParams
from tugdp_tug.tug import Tug, TugParams

# The link noise streams under the run's seed: spawn key (LINK_STREAM, tug). tugdp_sim.build
# numbers the plant's and sensors' streams 0-4; a test keeps the two apart.
LINK_STREAM = 5


def count(v: Values) -> int:
    """N, the tug count of the scenario."""
    return len(v['tugs.contact_x_m'])


def _entry(values: Any, key: str, i: int) -> float:
    """Tug i's value of per-tug key `key` (a list of one value: every tug's)."""
    if len(values) == 1 and SPEC[key].broadcast:
        return float(values[0])
    if not 1 <= i <= len(values):
        raise ValueError(f'tug {i}: {key} has {len(values)} entries (tugs 1..{len(values)})')
    return float(values[i - 1])


def tug(v: Values, i: int) -> Tug:
    """Tug i (1..N): geometry, limit, dynamics, hold time, and its contact fault (faults.tug_lost)."""
    e = {k: _entry(x, k, i) for k, x in (
        ('tugs.contact_x_m', v['tugs.contact_x_m']), ('tugs.contact_y_m', v['tugs.contact_y_m']),
        ('tugs.push_angle_deg', v['tugs.push_angle_deg']), ('tugs.f_max_n', v['tugs.f_max_n']),
        ('tugs.lag_s', v['tugs.lag_s']), ('tugs.rate_limit_n_per_s', v['tugs.rate_limit_n_per_s']),
        ('tugs.hold_s', v['tugs.hold_s']))}
    lost = int(v['faults.tug_lost']) == i
    params = TugParams(
        tug=i, contact_x=e['tugs.contact_x_m'], contact_y=e['tugs.contact_y_m'],
        push_angle=math.radians(e['tugs.push_angle_deg']), f_max=e['tugs.f_max_n'], lag_s=e['tugs.lag_s'],
        rate_n_per_s=e['tugs.rate_limit_n_per_s'], hold_s=e['tugs.hold_s'],
        contact_lost_s=(float(v['faults.tug_lost_s']), float(v['faults.tug_back_s'])) if lost else (0.0, 0.0))
    return Tug(params, float(v['run.control_period_s']))


def link_params(v: Values, i: int) -> LinkParams:
    """Tug i's link settings (links.*)."""
    e = {k: _entry(x, k, i) for k, x in (
        ('links.latency_steps', v['links.latency_steps']), ('links.p_good_bad', v['links.p_good_bad']),
        ('links.p_bad_good', v['links.p_bad_good']), ('links.loss_good', v['links.loss_good']),
        ('links.loss_bad', v['links.loss_bad']), ('links.loss_from_s', v['links.loss_from_s']),
        ('links.loss_until_s', v['links.loss_until_s']), ('links.outage_from_s', v['links.outage_from_s']),
        ('links.outage_until_s', v['links.outage_until_s']))}
    latency = e['links.latency_steps']
    if latency != int(latency):
        raise ValueError(f'links.latency_steps of tug {i}: {latency} is not a whole number of periods')
    return LinkParams(latency_steps=int(latency), p_good_bad=e['links.p_good_bad'], p_bad_good=e['links.p_bad_good'],
                      loss_good=e['links.loss_good'], loss_bad=e['links.loss_bad'],
                      loss_s=(e['links.loss_from_s'], e['links.loss_until_s']),
                      outage_s=(e['links.outage_from_s'], e['links.outage_until_s']))


def link(v: Values, i: int, seed: int | None = None) -> Link:
    """Tug i's radio link over the run, its losses drawn from `seed` (default: run.seed)."""
    seed = int(v['run.seed']) if seed is None else int(seed)
    rng = np.random.default_rng(np.random.SeedSequence(entropy=seed, spawn_key=(LINK_STREAM, i)))
    return Link(link_params(v, i), float(v['run.control_period_s']), core.steps(v), rng)

