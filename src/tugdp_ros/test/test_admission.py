"""Message validation: every float field of every message type of the graph is checked."""
from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from tugdp_core import graph as topics
from tugdp_ros import admission as validate
from tugdp_ros.convert import message_class


def float_fields(msg: Any, prefix: str = '') -> list[str]:
    """Independent walk of the fields: the dotted path of every float scalar or float array."""
    out = []
    for name, kind in msg.get_fields_and_field_types().items():
        v = getattr(msg, name)
        if kind in ('double', 'float') or (kind.startswith(('double[', 'float[', 'sequence<double', 'sequence<float'))):
            out.append(prefix + name)
        elif '/' in kind and '[' not in kind and 'sequence' not in kind:
            out.extend(float_fields(v, f'{prefix}{name}.'))
    return out


def set_path(msg: Any, path: str, value: float) -> None:
    *parents, leaf = path.split('.')
    for p in parents:
        msg = getattr(msg, p)
    v = getattr(msg, leaf)
    if isinstance(v, float):
        setattr(msg, leaf, value)
    else:
        arr = np.array(v, dtype=float)
        if arr.size == 0:
            arr = np.zeros(1)
        arr[-1] = value
        setattr(msg, leaf, arr)


@pytest.mark.parametrize('type_name', sorted(set(topics.TYPES.values())))
def test_every_float_field_is_checked(type_name: str) -> None:
    cls = message_class(type_name)
    assert validate.non_finite(cls()) is None
    expected = float_fields(cls())
    assert [p for p, _, _ in validate.plan_of(cls)] == expected
    for path in expected:
        for bad in (math.nan, math.inf, -math.inf):
            msg = cls()
            set_path(msg, path, bad)
            assert validate.non_finite(msg) == path, (path, bad)


def _fix(status: int, lat: float, lon: float, kind: int = 2) -> Any:
    from sensor_msgs.msg import NavSatFix, NavSatStatus

    from tugdp_ros.convert import header
    return NavSatFix(header=header(200_000_000, 'base_link'), status=NavSatStatus(status=status), latitude=lat,
                     longitude=lon, altitude=math.nan, position_covariance=np.eye(3).ravel() * 2.5e-5,
                     position_covariance_type=kind)


def test_a_navsatfix_without_a_fix_may_carry_nan_and_one_with_a_fix_must_be_on_the_earth() -> None:
    """NavSatFix checks its own numbers: a driver's NaN position without a fix and its NaN
    altitude pass (the converter takes neither); a fix off the earth, a status or covariance
    type NavSatFix does not define, or a stated covariance that is not finite do not."""
    from tugdp_ros import rules
    adm = validate.Admission(100_000_000, lambda _why: None)
    topic = '/' + topics.GNSS_FIX
    adm.register(topic, rules.rule('sensor_msgs/msg/NavSatFix', None), own_finite=True)
    assert adm.admit(topic, _fix(-1, math.nan, math.nan, 0)) == 2
    adm.next_step[topic] = 0
    assert adm.admit(topic, _fix(0, 35.1, 129.04)) == 2
    bad = [_fix(0, 91.0, 0.0), _fix(0, math.nan, 129.04), _fix(3, 35.1, 129.04), _fix(0, 35.1, 129.04, 4)]
    nan_cov = _fix(0, 35.1, 129.04)
    nan_cov.position_covariance[0] = math.nan
    for msg in [*bad, nan_cov]:
        adm.next_step[topic] = 0
        assert adm.admit(topic, msg) is None
    assert adm.rejected[topic] == 5
    # every other type keeps the generic check: a NaN rejects a measurement whatever its rule
    other = validate.Admission(100_000_000, lambda _why: None)
    other.register('/m', rules.rule('tugdp_msgs/msg/Measurement', None))
    m = message_class('tugdp_msgs/msg/Measurement')()
    m.header.stamp.nanosec = 100_000_000
    m.y = [0.0, math.nan, 0.0]
    assert other.admit('/m', m) is None


def test_a_driver_on_its_own_clock_is_admitted_off_the_grid_at_the_step_its_stamp_falls_in() -> None:
    """Off the lockstep a standard sensor's topic is registered off_grid: a NavSatFix stamped
    0.234 s is of step 2 (h = 0.1 s), two samples in one step both pass (the newer is used),
    and a stamp not later than the last is rejected; a topic on the grid still rejects 0.234 s."""
    from tugdp_ros import rules
    adm = validate.Admission(100_000_000, lambda _why: None)
    topic = '/' + topics.GNSS_FIX
    adm.register(topic, rules.rule('sensor_msgs/msg/NavSatFix', None), own_finite=True, off_grid=True)
    stamps = [(0, 234_000_000), (0, 250_000_000), (0, 250_000_000), (0, 249_000_000), (1, 5)]
    ks = []
    for sec, ns in stamps:
        m = _fix(0, 35.1, 129.04)
        m.header.stamp.sec, m.header.stamp.nanosec = sec, ns
        ks.append(adm.admit(topic, m))
    assert ks == [2, 2, None, None, 10] and adm.rejected[topic] == 2
    on_grid = validate.Admission(100_000_000, lambda _why: None)
    on_grid.register(topic, rules.rule('sensor_msgs/msg/NavSatFix', None), own_finite=True)
    m = _fix(0, 35.1, 129.04)
    m.header.stamp.nanosec = 234_000_000
    assert on_grid.admit(topic, m) is None
