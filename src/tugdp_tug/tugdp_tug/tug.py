"""One pushing tug (beyond the paper): its force dynamics and what it does when its command
stops coming. No rclpy: the tug node and the in-process loop both step this.

Dynamics. The delivered force f follows the command u through a first-order lag with time
constant T (s) and a rate limit r (N/s),

    f_dot = clip((u - f) / T, -r, r)        (T = 0: f_dot = clip(inf (u - f), -r, r))

with u held over a control period h. The response has a closed form: while the error
e = u - f is larger than r T the rate limit holds (e falls linearly at r), after that e
decays as e^(-t/T). `respond_one` gives f at the end of the period and its mean over it
(the wrench the ship feels is B times the mean), exactly.

Loss policy, one state per control period [t_k, t_k+1]:
    PUSHING  its command of step k came (through its radio link): it follows it;
    HOLDING  no command came: it holds the last one, for at most `hold_s` in a row;
    RAMPING  still none after hold_s: it ramps its force to zero at its rate limit r (no lag);
    OFF      at zero without a command, or out of contact (a contact fault): no force.
A command that comes in any state but a contact fault makes it PUSHING again. A tug offers
itself to the allocator for step k+1 (`available`, with its limit) when it is in contact at
t_k+1 and was PUSHING or HOLDING over [t_k, t_k+1] (or out of contact, now back): the DP
system can count on its force.
A tug starts (and a restarted tug process starts again) PUSHING a held command of 0 N.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from tugdp_core.values import TugReport

PUSHING, HOLDING, RAMPING, OFF = 0, 1, 2, 3  # TugStatus.STATE_*


def respond_one(f: float, u: float, T: float, r: float, h: float) -> tuple[float, float]:
    """(f(h), mean of f over [0, h]) of one tug from f(0) = f, command u held (N, s, N/s)."""
    e0 = u - f
    if e0 == 0.0:
        return u, u
    a = abs(e0)
    s = math.copysign(1.0, e0)
    # rate-limited phase: |e| > r T, e falls at r until it reaches r T (or 0 without a lag)
    t1 = (a - r * T) / r if math.isfinite(r) and a > r * T else 0.0
    if t1 >= h:  # rate-limited all period
        e_h = e0 - s * r * h
        integral = e0 * h - s * r * h * h / 2.0
        return u - e_h, u - integral / h
    if t1 > 0.0:
        e1 = e0 - s * r * t1  # error when the lag takes over
        integral = e0 * t1 - s * r * t1 * t1 / 2.0
    else:  # within the lag's reach from the start (r T >= |e0|, or no rate limit)
        e1, integral = e0, 0.0
    tau = h - t1
    if T > 0.0:
        decay = math.exp(-tau / T)
        e_h = e1 * decay
        integral += e1 * T * (1.0 - decay)
    else:  # no lag: the command is reached when the rate limit lets go
        e_h = 0.0
    return u - e_h, u - integral / h


@dataclass(frozen=True)
class TugParams:
    """What one tug is: its number, where and how it pushes, how it moves, how long it holds."""

    tug: int  # its number 1..N in the fleet
    contact_x: float  # contact point, x forward in base_link_frd (m)
    contact_y: float  # contact point, y starboard in base_link_frd (m)
    push_angle: float  # push direction from x towards y in base_link_frd (rad)
    f_max: float  # pushing force limit (N)
    lag_s: float  # first-order lag T (s); 0 = none
    rate_n_per_s: float  # rate limit r (N/s); inf = none
    hold_s: float  # how long a missing command is held before the ramp to zero (s)
    contact_lost_s: tuple[float, float] = (0.0, 0.0)  # out of contact during [start, end) (s); empty = never

    def __post_init__(self) -> None:
        checks = ((self.tug >= 1, 'tug number', '>= 1'), (self.f_max > 0.0, 'tugs.f_max_n', '> 0 N'),
                  (math.isfinite(self.lag_s) and self.lag_s >= 0.0, 'tugs.lag_s', 'finite and >= 0 s'),
                  (self.rate_n_per_s > 0.0, 'tugs.rate_limit_n_per_s', '> 0 N/s (inf: none)'),
                  (math.isfinite(self.hold_s) and self.hold_s >= 0.0, 'tugs.hold_s', 'finite and >= 0 s'))
        for ok, name, bound in checks:
            if not ok:
                raise ValueError(f'{name} of tug {self.tug}: must be {bound}')

    @property
    def ideal(self) -> bool:
        """No lag and no rate limit: the delivered force is the command."""
        return self.lag_s == 0.0 and math.isinf(self.rate_n_per_s)

    def in_contact(self, t: float) -> bool:
        start, end = self.contact_lost_s
        return not (start <= t < end)


class Tug:
    """One tug, stepped once per control period with what its radio link delivered."""

    def __init__(self, p: TugParams, h: float) -> None:
        if not (h > 0.0 and math.isfinite(h)):
            raise ValueError(f'run.control_period_s: must be a finite positive time (s), got {h}')
        self.p, self.h = p, h
        self.f = 0.0  # delivered force now (N)
        self.u = 0.0  # the command it follows or holds (N)
        self.state = PUSHING
        self.missing_s = 0.0  # time since its last command (s)

    def step(self, k: int, command: float | None) -> TugReport:
        """Period [t_k, t_k+1] with the command the link delivered at step k (None: none)."""
        p, h = self.p, self.h
        t = k * h
        if command is not None and not math.isfinite(command):
            raise ValueError(f'tug {p.tug}: command of step {k} is {command}, not a finite force')
        contact = p.in_contact(t)
        if not contact:  # out of contact: nothing pushes, whatever comes
            self.state, self.f, self.u, self.missing_s = OFF, 0.0, 0.0, 0.0
            mean = 0.0
        elif command is not None:
            self.state, self.u, self.missing_s = PUSHING, float(command), 0.0
            mean = self._follow()
        else:
            self.missing_s += h
            if self.state == OFF:
                mean = 0.0
            elif self.missing_s <= p.hold_s + 1e-9 * h:  # holding (within rounding of whole periods)
                self.state = HOLDING
                mean = self._follow()
            else:
                self.state, self.u = RAMPING, 0.0
                self.f, mean = respond_one(self.f, 0.0, 0.0, p.rate_n_per_s, h)
                if abs(self.f) < 1e-12:  # at zero, up to the rounding of the ramp's periods (N)
                    self.f = 0.0
                    self.state = OFF if mean == 0.0 else RAMPING  # reached zero within the period
        # back in contact, it offers itself at once; cut off by its link, once a command comes
        available = p.in_contact((k + 1) * h) and (self.state in (PUSHING, HOLDING) or not contact)
        return TugReport(tug=p.tug, k=k, state=self.state, force=mean, received=command is not None,
                         available=available, f_max=p.f_max if available else 0.0)

    def _follow(self) -> float:
        """The period's response to u (ideal: f = u at once); the mean force (N)."""
        if self.p.ideal:
            self.f = self.u
            return self.u
        self.f, mean = respond_one(self.f, self.u, self.p.lag_s, self.p.rate_n_per_s, self.h)
        return mean
