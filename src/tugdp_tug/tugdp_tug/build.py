"""A tug and its radio link from their typed configurations (tugdp_core.stage), read from
scenario values (a Scenario or a node's parameters): tug i (1..N) takes the i-th entry of
every per-tug key (a list of one value: every tug's, for the keys that broadcast). The tug
node, the plant and the in-process loop build from the same values with the same functions.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from tugdp_core import build as core
from tugdp_core.spec import SPEC, Values
from tugdp_core.stage import StageConfig, key
from tugdp_tug.link import Link, LinkParams
from tugdp_tug.tug import Tug, TugParams

# The link noise streams under the run's seed: spawn key (LINK_STREAM, tug). tugdp_sim.build
# numbers the plant's and sensors' streams 0-4; a test keeps the two apart.
LINK_STREAM = 5
PerTug = tuple[float, ...]  # one value per tug, or one for all (a key that broadcasts)


@dataclass(frozen=True)
class TugsConfig(StageConfig):
    """Every tug as it is: where and how it pushes, how it moves, how long it holds, its contact fault."""

    h: float = key('run.control_period_s')  # (s)
    contact_x_m: PerTug = key('tugs.contact_x_m')
    contact_y_m: PerTug = key('tugs.contact_y_m')
    push_angle_deg: PerTug = key('tugs.push_angle_deg')
    f_max_n: PerTug = key('tugs.f_max_n')
    lag_s: PerTug = key('tugs.lag_s')
    rate_limit_n_per_s: PerTug = key('tugs.rate_limit_n_per_s')
    hold_s: PerTug = key('tugs.hold_s')
    tug_lost: int = key('faults.tug_lost')  # the tug out of contact (0: none)
    tug_lost_s: float = key('faults.tug_lost_s')
    tug_back_s: float = key('faults.tug_back_s')

    @property
    def n(self) -> int:
        """N, the tug count."""
        return len(self.contact_x_m)


@dataclass(frozen=True)
class LinksConfig(StageConfig):
    """Every tug's radio link from the ship (links.*, per tug)."""

    timing: core.Timing
    latency_steps: PerTug = key('links.latency_steps')
    p_good_bad: PerTug = key('links.p_good_bad')
    p_bad_good: PerTug = key('links.p_bad_good')
    loss_good: PerTug = key('links.loss_good')
    loss_bad: PerTug = key('links.loss_bad')
    loss_from_s: PerTug = key('links.loss_from_s')
    loss_until_s: PerTug = key('links.loss_until_s')
    outage_from_s: PerTug = key('links.outage_from_s')
    outage_until_s: PerTug = key('links.outage_until_s')


def count(v: Values) -> int:
    """N, the tug count of the scenario."""
    return len(v['tugs.contact_x_m'])


def _entry(values: Any, name: str, i: int) -> float:
    """Tug i's value of per-tug key `name` (a list of one value: every tug's)."""
    if len(values) == 1 and SPEC[name].broadcast:
        return float(values[0])
    if not 1 <= i <= len(values):
        raise ValueError(f'tug {i}: {name} has {len(values)} entries (tugs 1..{len(values)})')
    return float(values[i - 1])


def _entries(c: StageConfig, i: int, prefix: str) -> dict[str, float]:
    """Tug i's entry of every per-tug field of `c`, by field name."""
    fields = c.__dataclass_fields__
    return {name: _entry(getattr(c, name), f.metadata['key'], i) for name, f in fields.items()
            if f.metadata.get('key', '').startswith(prefix)}


def tug_of(c: TugsConfig, i: int) -> Tug:
    """Tug i (1..N): geometry, limit, dynamics, hold time, and its contact fault (faults.tug_lost)."""
    e = _entries(c, i, 'tugs.')
    lost = c.tug_lost == i
    params = TugParams(
        tug=i, contact_x=e['contact_x_m'], contact_y=e['contact_y_m'], push_angle=math.radians(e['push_angle_deg']),
        f_max=e['f_max_n'], lag_s=e['lag_s'], rate_n_per_s=e['rate_limit_n_per_s'], hold_s=e['hold_s'],
        contact_lost_s=(c.tug_lost_s, c.tug_back_s) if lost else (0.0, 0.0))
    return Tug(params, c.h)


def link_params_of(c: LinksConfig, i: int) -> LinkParams:
    """Tug i's link settings."""
    e = _entries(c, i, 'links.')
    latency = e['latency_steps']
    if latency != int(latency):
        raise ValueError(f'links.latency_steps of tug {i}: {latency} is not a whole number of periods')
    return LinkParams(latency_steps=int(latency), p_good_bad=e['p_good_bad'], p_bad_good=e['p_bad_good'],
                      loss_good=e['loss_good'], loss_bad=e['loss_bad'], loss_s=(e['loss_from_s'], e['loss_until_s']),
                      outage_s=(e['outage_from_s'], e['outage_until_s']))


def link_of(c: LinksConfig, i: int, seed: int) -> Link:
    """Tug i's radio link over the run, its losses drawn from `seed`."""
    rng = np.random.default_rng(np.random.SeedSequence(entropy=int(seed), spawn_key=(LINK_STREAM, i)))
    return Link(link_params_of(c, i), c.timing.h, c.timing.steps, rng)


def link_params(v: Values, i: int) -> LinkParams:
    """Tug i's link settings (links.*) from scenario values."""
    return link_params_of(LinksConfig.from_values(v), i)


def link(v: Values, i: int, seed: int | None = None) -> Link:
    """Tug i's radio link over the run, its losses drawn from `seed` (default: run.seed)."""
    return link_of(LinksConfig.from_values(v), i, int(v['run.seed']) if seed is None else int(seed))
