"""The admission rule of each message type, in one place.

Beyond what every subscription checks (a stamp on the step grid, later than the last, every
float finite: tugdp_ros.admission), a message type may have a rule of its own. Each reader
of the type applies the same rule (tugdp_ros.node.TugdpNode.join registers it per topic):
a reader that knows the fleet (the scenario's tugs) also checks the tug count and the
tugs' own limits; one that does not (the observer) checks what a message must hold alone.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from tugdp_core.tugs import TugConfig

Check = Callable[[Any], 'str | None']
TOLERANCE = 1e-9  # relative slack on a tug's limit (N): an allocation exactly at f_max may round above it
POSITION_LIMIT_M = 1e6  # |x|, |y| of a fix beyond this is not a position of this world (m)


def measurement(_tugs: TugConfig | None) -> Check:
    """tugdp_msgs/Measurement: y = [x (m), y (m), psi (rad)], |psi| <= pi, |x|, |y| <= 1e6 m."""
    def check(msg: Any) -> str | None:
        y = np.asarray(msg.y, dtype=float)
        if abs(y[2]) > math.pi or np.any(np.abs(y[0:2]) > POSITION_LIMIT_M):
            return f'y = {y.tolist()} out of range (|x|, |y| <= {POSITION_LIMIT_M:g} m, psi in [-pi, pi])'
        return None
    return check


def tug_status(tugs: TugConfig | None) -> Check:
    """tugdp_msgs/TugStatus: one entry per tug in every per-tug field (as many as the fleet
    has, if known), limits >= 0 (and within each tug's own, if known), 0 for a tug that is
    not available, delivered forces in [0, limit of the tug]."""
    limits = tugs.f_max if tugs is not None else None  # the tugs' own limits (N)
    ceiling = limits * (1 + TOLERANCE) if limits is not None else None

    def check(msg: Any) -> str | None:
        f_max = np.asarray(msg.f_max, dtype=float)
        delivered = np.asarray(msg.force_delivered, dtype=float)
        available = np.asarray(msg.available, dtype=bool)
        n = limits.size if limits is not None else len(available)
        if not len(available) == f_max.size == delivered.size == n:
            return (f'{len(available)} tugs, {f_max.size} limits, {delivered.size} delivered forces: expected {n} '
                    'tugs in each')
        if np.any(f_max < 0.0):
            return f'f_max {f_max.tolist()} N: a limit below 0'
        if np.any(f_max[~available] != 0.0):
            return f'f_max {f_max.tolist()} N: a tug that is not available has a limit'
        if limits is not None and ceiling is not None and np.any(f_max > ceiling):
            return f'f_max {f_max.tolist()} N above the tugs\' own limits {limits.tolist()} N'
        if np.any(delivered < 0.0) or (ceiling is not None and np.any(delivered > ceiling)):
            return f'force_delivered {delivered.tolist()} N outside [0, f_max] (a tug only pushes)'
        return None
    return check


def tug_command(tugs: TugConfig | None) -> Check:
    """tugdp_msgs/TugCommand: one force per tug (as many as the fleet has, if known), each in
    [0, the tug's own limit] (0 <= f if the fleet is not known)."""
    limits = tugs.f_max if tugs is not None else None  # the tugs' own limits (N)
    ceiling = limits * (1 + TOLERANCE) if limits is not None else None

    def check(msg: Any) -> str | None:
        f = np.asarray(msg.force, dtype=float)
        if limits is not None and f.shape != limits.shape:
            return f'force {f.tolist()} N: {f.size} tugs, the scenario has {limits.size}'
        if np.any(f < 0.0) or (ceiling is not None and np.any(f > ceiling)):
            limit = limits.tolist() if limits is not None else 'the tug\'s'
            return f'force {f.tolist()} N outside [0, f_max = {limit}]'
        return None
    return check


STATES = 4  # TugReport.STATE_PUSHING .. STATE_OFF


def tug_report(tugs: TugConfig | None) -> Check:
    """tugdp_msgs/TugReport: a tug number 1..N (N the fleet's, if known), a state of the four,
    a limit >= 0 (within the tug's own, if known), 0 unless available, and a delivered force
    in [0, the tug's own limit] (>= 0 if the fleet is not known)."""
    limits = tugs.f_max if tugs is not None else None  # the tugs' own limits (N)

    def check(msg: Any) -> str | None:
        i = int(msg.tug)
        if i < 1 or (limits is not None and i > limits.size):
            return f'tug {i}: not a tug of the fleet (1..{limits.size if limits is not None else "N"})'
        if int(msg.state) >= STATES:
            return f'tug {i}: state {msg.state} is none of pushing, holding, ramping, off (0..3)'
        ceiling = limits[i - 1] * (1 + TOLERANCE) if limits is not None else math.inf
        if not 0.0 <= msg.f_max <= ceiling or (not msg.available and msg.f_max != 0.0):
            return f'tug {i}: f_max {msg.f_max} N outside [0, its own limit], or a limit while not available'
        if not 0.0 <= msg.force <= ceiling:
            return f'tug {i}: force {msg.force} N outside [0, its own limit] (a tug only pushes)'
        return None
    return check


NAVSAT_STATUS = (-1, 2)  # sensor_msgs/NavSatStatus: STATUS_NO_FIX .. STATUS_GBAS_FIX
NAVSAT_COVARIANCE_TYPES = (0, 3)  # sensor_msgs/NavSatFix: COVARIANCE_TYPE_UNKNOWN .. KNOWN


def navsat_fix(_tugs: TugConfig | None) -> Check:
    """sensor_msgs/NavSatFix: a status of NavSatStatus and a covariance type of NavSatFix;
    with a fix (status >= 0), a latitude within +-90 deg and a longitude within +-180 deg. It
    checks its own numbers (OWN_FINITE): without a fix a driver may give NaN for the position,
    as many do, and the altitude is often not known (NaN) even with one; the converter takes
    neither then (tugdp_observer.navsat)."""
    def check(msg: Any) -> str | None:
        status, kind = int(msg.status.status), int(msg.position_covariance_type)
        if not NAVSAT_STATUS[0] <= status <= NAVSAT_STATUS[1]:
            return f'status {status}: not a NavSatStatus ({NAVSAT_STATUS[0]}..{NAVSAT_STATUS[1]})'
        if not NAVSAT_COVARIANCE_TYPES[0] <= kind <= NAVSAT_COVARIANCE_TYPES[1]:
            return f'position_covariance_type {kind}: not one of NavSatFix\'s (0..3)'
        if status >= 0 and not (abs(msg.latitude) <= 90.0 and abs(msg.longitude) <= 180.0):
            return f'a fix at latitude {msg.latitude}, longitude {msg.longitude} deg: not on the earth'
        if status >= 0 and kind != 0 and not np.all(np.isfinite(np.asarray(msg.position_covariance))):
            return 'a fix with a stated covariance that is not finite'
        return None
    return check


# Types whose rule checks its own numbers: admission does not reject them for a NaN alone.
OWN_FINITE = frozenset({'sensor_msgs/msg/NavSatFix'})

# Message type (pkg/msg/Type) -> its rule, given the fleet the reader knows (None: not known).
RULES: dict[str, Callable[[TugConfig | None], Check]] = {
    'tugdp_msgs/msg/Measurement': measurement,
    'tugdp_msgs/msg/TugStatus': tug_status,
    'tugdp_msgs/msg/TugCommand': tug_command,
    'tugdp_msgs/msg/TugReport': tug_report,
    'sensor_msgs/msg/NavSatFix': navsat_fix,
}


def rule(type_name: str, tugs: TugConfig | None) -> Check | None:
    """The rule of a message type for a reader that knows `tugs`, or None if it has none."""
    factory = RULES.get(type_name)
    return factory(tugs) if factory is not None else None
