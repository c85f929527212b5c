"""A tug's radio link from the ship's DP computer (beyond the paper): latency, loss in bursts,
outages. Seeded and decided per step, so the same seed loses the same commands in-process and
across nodes, and a tug process that restarts finds its link where it was.

The command sent at step k is lost when
 - k falls in an outage window [outage_from, outage_until) (s), or
 - k falls in the loss window [loss_from, loss_until) (s) and the two-state Gilbert-Elliott
   chain loses it: in state G a command is lost with probability loss_good, in B with
   loss_bad; from one step to the next G -> B with probability p (p_good_bad), B -> G with
   r (p_bad_good). The chain runs from step 0, started from its stationary law, so inside
   the window its statistics are stationary: P(B) = p / (p + r), the loss rate
   P(G) loss_good + P(B) loss_bad, and with loss_good = 0, loss_bad = 1 (Gilbert) a burst
   of losses lasts 1 / r steps on average.
A command not lost arrives `latency_steps` control periods after it was sent.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tugdp_core.build import step_at


@dataclass(frozen=True)
class LinkParams:
    latency_steps: int = 0  # control periods between sending and arrival
    p_good_bad: float = 0.0  # G -> B per step
    p_bad_good: float = 1.0  # B -> G per step
    loss_good: float = 0.0  # chance of a loss in G
    loss_bad: float = 1.0  # chance of a loss in B
    loss_s: tuple[float, float] = (0.0, 0.0)  # the chain loses commands during [start, end) (s)
    outage_s: tuple[float, float] = (0.0, 0.0)  # every command lost during [start, end) (s)

    def __post_init__(self) -> None:
        if self.latency_steps < 0 or int(self.latency_steps) != self.latency_steps:
            raise ValueError(f'links.latency_steps: must be a whole number of periods >= 0, got {self.latency_steps}')
        for name in ('p_good_bad', 'p_bad_good', 'loss_good', 'loss_bad'):
            x = getattr(self, name)
            if not 0.0 <= x <= 1.0:
                raise ValueError(f'links.{name}: a probability in [0, 1] is needed, got {x}')
        if self.p_good_bad > 0.0 and self.p_bad_good == 0.0:
            raise ValueError('links.p_bad_good: must be > 0 when p_good_bad > 0 (the bad state would never end)')

    @property
    def stationary_bad(self) -> float:
        """P(B) of the chain: p / (p + r)."""
        p, r = self.p_good_bad, self.p_bad_good
        return p / (p + r) if p + r > 0.0 else 0.0

    @property
    def loss_rate(self) -> float:
        """Stationary share of commands lost inside the loss window."""
        b = self.stationary_bad
        return (1.0 - b) * self.loss_good + b * self.loss_bad


def window(n: int, span: tuple[float, float], h: float) -> np.ndarray:
    """Which of the steps 0..n fall in [start, end) (s), by the steps at or after each end."""
    k = np.arange(n + 1)
    return (k >= step_at(span[0], h)) & (k < step_at(span[1], h))


class Link:
    """The link of one tug over a run of n + 1 steps: which commands are lost (decided for every
    step at once from `rng`), and the commands in flight."""

    def __init__(self, p: LinkParams, h: float, n: int, rng: np.random.Generator) -> None:
        self.p, self.n = p, n
        u_loss, u_move = rng.random(n + 1), rng.random(n + 1)  # two draws per step, always
        bad = np.zeros(n + 1, dtype=bool)  # the chain's state per step
        if p.p_good_bad > 0.0:
            bad[0] = u_move[0] < p.stationary_bad  # started from the stationary law
            stay_bad, go_bad = 1.0 - p.p_bad_good, p.p_good_bad
            for k in range(1, n + 1):
                bad[k] = u_move[k] < (stay_bad if bad[k - 1] else go_bad)
        chance = np.where(bad, p.loss_bad, p.loss_good)
        self.lost = (window(n, p.loss_s, h) & (u_loss < chance)) | window(n, p.outage_s, h)
        self.in_flight: dict[int, float] = {}  # arrival step -> command

    def send(self, k: int, command: float) -> None:
        """The ship sends step k's command; it arrives latency_steps later unless lost."""
        if not (0 <= k <= self.n and math.isfinite(command)):
            raise ValueError(f'link: step {k} (0..{self.n}) with command {command}')
        if not self.lost[k]:
            self.in_flight[k + self.p.latency_steps] = command

    def receive(self, k: int) -> float | None:
        """The command that arrives at step k, or None."""
        return self.in_flight.pop(k, None)
