"""The one node adapter: any stage (tugdp_core.stage) as a tugdp node of the lockstep.

Its scenario keys are the stage's (its Config's, as read-only parameters); it joins the
stage's inputs by step (the node's row of tugdp_core.graph names the same topics), decodes
each message into its typed value (tugdp_ros.codecs), steps the stage with the tick of step
k (the time since its last step from the step grid), encodes the outputs and publishes them
in the stage's order, stamped t_k. A stage that integrates over the time since it last ran
(`SEQUENTIAL`) is given its steps in sequence. Everything else (readiness, admission,
reports, the end of the run) is the node base's (tugdp_ros.node).

Off the lockstep (run.clock: wall) it runs on each message of the stage's trigger with the
newest of its other inputs, each at most run.input_age_limit_s old (tugdp_core.join.LatestJoin:
a stale one skips the step, and the stage's last output stands), and watches every input
but a sensor's own-rate sample on the steady clock (TugdpNode.watch); a stage that PREDICTS
(the observer) steps without its trigger at each new step of /clock while that is stale.

A user's stage runs as a node with `main_of(MyStage)` as its entry point, and in process by
closed_loop.simulate(stages={'observer': MyStage}): the same class, unchanged.
"""
from __future__ import annotations

import functools
from typing import Any, ClassVar

from tugdp_core import build as core
from tugdp_core import graph
from tugdp_core.join import LatestJoin
from tugdp_core.realtime import Histogram
from tugdp_core.stage import Stage, Stamped, Tick
from tugdp_ros import codecs
from tugdp_ros.lifecycle import main as run_node
from tugdp_ros.node import TugdpNode, stamp_ns


class StageNode(TugdpNode):
    """Base of a stage's node: a subclass sets STAGE (and NAME, its graph row: the stage's)."""

    STAGE: ClassVar[type[Stage[Any]]]

    def __init__(self, namespace: str | None = None) -> None:
        super().__init__(namespace=namespace)
        self.stage = self.STAGE.from_values(self.values)
        self.h = float(self.values['run.control_period_s'])
        self.last_k: int | None = None
        row = set(self.row.reads) | set(self.row.publishes)
        unknown = [t for t in (*self.STAGE.INPUTS, *self.STAGE.OUTPUTS) if t not in row]
        if unknown:
            raise ValueError(f'{self.NAME}: the stage {self.STAGE.__name__} reads or publishes {unknown}, which '
                             f'its row of the graph does not')
        self.decode = {t: codecs.codec(t).decode for t in self.STAGE.INPUTS}
        self.outputs = [(self.pubs[t], codecs.codec(t).encode) for t in self.STAGE.OUTPUTS]
        fleet = core.Fleet.from_values(self.values).tugs() if 'tugs.contact_x_m' in self.values else None
        self.latest_join: LatestJoin | None = None
        self.predicted = 0  # off the lockstep: steps run without the trigger (it was stale)
        if not self.wall:
            sampled = {t: functools.partial(self.stage.samples, t) for t in self.STAGE.SAMPLED}
            self.join(self.run, in_order=self.STAGE.SEQUENTIAL, tugs=fleet, sampled=sampled)
            return
        limit_s = core.Clocking.from_values(self.values).input_age_limit_s
        trigger = self.STAGE.trigger()
        fresh = tuple(t for t in self.STAGE.SAMPLED if t != trigger)
        self.latest_join = self.latest(self.run, trigger, round(limit_s / self.h), fresh, self.stage.samples,
                                       tugs=fleet)
        inputs = graph.expand(self.row.reads, fleet.n if fleet is not None else 0)
        self.watch([t for t in inputs if t not in fresh], limit_s / self.rtf)

    def run(self, k: int, msgs: dict[str, Any]) -> None:
        t_ns = graph.stamp_ns(k, self.h_ns)
        tick = Tick(k, t_ns, 0.0 if self.last_k is None else (k - self.last_k) * self.h)
        self.last_k = k
        # each input with its message's own stamp (off the lockstep an input of an earlier step, or a
        # driver's off the grid; in the lockstep every one is t_k)
        inputs = {t: Stamped(decode(msgs[t], k), stamp_ns(msgs[t])) for t, decode in self.decode.items() if t in msgs}
        for (pub, encode), value in zip(self.outputs, self.stage.step(tick, inputs), strict=True):
            if value is not None:  # None: not published at this step (a sensor at its own rate)
                self.send(pub, encode(t_ns, value))
        if self.STAGE.SPARSE and self.last_step is not None and k >= self.last_step and not self.done:
            self.get_logger().info(f'step {self.last_step}, the last of the run, is done: finishing')
            self.done = True  # its last output may not come at the last step

    def on_watchdog(self, now: float) -> None:
        """A stage that predicts steps without its stale trigger, at the step /clock is at
        (no further: a stalled plant stops /clock, and the world with it)."""
        joined = self.latest_join
        if not self.STAGE.PREDICTS or joined is None or self.last_k is None:
            return
        if not self.watchdogs[joined.trigger].is_stale:
            return
        t = self.get_clock().now().nanoseconds
        k = t // self.h_ns
        if k > self.last_k and joined.run(k, {}, now, now):
            self.predicted += 1

    def report(self) -> dict[str, Any]:
        out = super().report()
        joined = self.latest_join
        if joined is not None:  # off the lockstep: each input's age when used, what was stale
            out['inputs'] = {
                'trigger': joined.trigger, 'ran': joined.ran, 'skipped': joined.skipped, 'waited': joined.waited,
                'predicted': self.predicted,
                'age_steps': {t: {str(a): n for a, n in sorted(c.items())} for t, c in joined.age_steps.items()},
                'stale': dict(joined.stale), 'age_ms': {t: Histogram(ms).summary() for t, ms in joined.age_ms.items()}}
        return out


def node_of(stage: type[Stage[Any]], module: str = __name__) -> type[StageNode]:
    """The node class of a stage (its graph row: the stage's NAME), named <Name>Node and
    defined in `module` (the node module that holds it)."""
    return type(f'{stage.NAME.capitalize()}Node', (StageNode,), {
        'NAME': stage.NAME, 'STAGE': stage, 'CONFIGS': (stage, core.Clocking), '__module__': module,
        '__doc__': f'{stage.NAME}: {stage.__doc__ or ""}'})


def main_of(stage: type[Stage[Any]]) -> int:
    """Run a stage as a node until the run ends (an entry point's body)."""
    return run_node(node_of(stage))
