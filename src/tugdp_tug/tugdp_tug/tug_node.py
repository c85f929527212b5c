"""tug: one autonomous pushing tug on its radio link from the ship (beyond the paper).

Started once per tug of the scenario, tug i as node `tug` in namespace /tug_i (parameter
`tug` = i, default the i of its namespace). It reads its slot of tugs/command (the whole
fleet's one allocation: one message is one decision of the DP computer, so no tug can act on
a step's command while another acts on the previous one's), passes it through its radio link
(tugdp_tug.link: latency, bursts of loss, outages, seeded per tug) and steps its own dynamics
and loss policy (tugdp_tug.tug: lag, rate limit, pushing / holding / ramping / off). Every
step k < N it publishes tug_i/report stamped t_k: the mean force it delivered over [t_k, t_k+1],
its state, whether its command came, and what it offers for step k+1.

Joining the ship (docs/interfaces.md, the handshake: tugdp_msgs/Handshake on system/ready).
Once its subscriptions have matched it says READY (node tug_i), then asks to join: JOIN with
a nonce of its process's own. The plant answers GRANT (node tug_i, its nonce, k = R): from
step R the plant awaits and sums its reports. The tug steps from the command of step R on (what it
hears before, from the writers' history, is the past) as a fresh tug: PUSHING a held 0 N,
its link where the seed puts it at step R. A tug the plant has counted lost (LOST, node
tug_i: its report did not come within the step deadline) asks to join again.

Off the lockstep (run.clock: wall) it keeps the ship's period in wall time itself: its
command reader keeps the latest (tugdp_ros.qos), and when no command has come for a step
run.input_age_limit_s (over the real-time factor) past its due time on the steady clock, it
steps that step without one: its loss policy holds, then ramps down, whatever the DP computer
does. A command that comes for a step it has already passed is late and dropped (counted).
"""
from __future__ import annotations

import secrets
from typing import Any

from tugdp_core import build as core_build
from tugdp_core import graph
from tugdp_core.stage import Stamped, Tick
from tugdp_core.values import TugCommand
from tugdp_msgs.msg import Handshake
from tugdp_ros import codecs, control
from tugdp_ros.lifecycle import main as run_node
from tugdp_ros.node import TugdpNode
from tugdp_tug.stages import TugStage

NAME = graph.TUG


def tug_number(namespace: str) -> int:
    """The i of a namespace ending in tug_i, else 0."""
    return graph.tug_of(namespace.rstrip('/').rpartition('/')[2])


class TugNode(TugdpNode):
    NAME = NAME
    CONFIGS = (TugStage, core_build.Clocking)

    def __init__(self, namespace: str | None = None) -> None:
        super().__init__(namespace=namespace)
        default = tug_number(self.get_namespace())
        self.i = int(self.declare_option('tug', default, 'its number 1..N in the fleet (default: the i of its '
                                         'namespace /tug_i)'))
        fleet = core_build.Fleet.from_values(self.values).tugs()
        if not 1 <= self.i <= fleet.n:
            raise ValueError(f'parameter tug: {self.i} is not a tug of the scenario\'s fleet (1..{fleet.n}); start '
                             'it in namespace /tug_i or set tug:=i')
        self.graph_name = f'tug_{self.i}'
        self.nonce = secrets.token_hex(8)  # this process's: a grant in the history is not for it
        self.first: int | None = None  # the step it joins at (granted)
        self.next_k = 0
        self.pending: dict[int, TugCommand] = {}  # commands heard before the grant, by step
        self.stage = self.fresh()
        # It reports steps 0..N-1: the command of step N would act past the run's end (the plant
        # ends at step N). It is done once that command has come, so that what it admitted, and
        # the stamp of its exit diagnostics, are the same in every layout.
        self.n = core_build.Timing.from_values(self.values).steps
        self.h = float(self.values['run.control_period_s'])
        self.pub = self.pubs[graph.TUG_REPORT]
        self.ready_pub = self.pubs[graph.READY]
        self.listen(graph.READY, self.on_word)
        self.asked = False
        # off the lockstep: the latest command stepped (its step, when it came: s, steady) and
        # the steps stepped without a command on the steady clock, and the commands come too late
        self.last_command: tuple[int, float] | None = None
        self.unheard = self.late = 0
        if not self.wall:
            self.join(self.on_command, tugs=fleet)
            return
        self.limit_s = core_build.Clocking.from_values(self.values).input_age_limit_s / self.rtf
        self.period_s = self.h / self.rtf
        self.latest(self.on_command, graph.TUG_COMMAND, 0, tugs=fleet)
        self.watch([graph.TUG_COMMAND], self.limit_s)

    def fresh(self) -> TugStage:
        """The tug as it starts, on its link over the run (from the run's seed)."""
        stage: TugStage = TugStage.from_values(self.values, tug=self.i)
        return stage

    def _check_ready(self) -> None:
        super()._check_ready()
        if self.is_ready and not self.asked:
            self.asked = True
            self.send(self.ready_pub, control.join(self.graph_name, self.nonce))

    def on_word(self, msg: Handshake) -> None:
        if msg.node != self.graph_name:
            return
        if msg.kind == Handshake.GRANT and msg.nonce == self.nonce:
            self.start_at(msg.k)
        elif msg.kind == Handshake.LOST and self.first is not None:
            # counted lost while alive (its reports were late, its link was cut): it asks again
            self.get_logger().warning(f'the plant counts {self.graph_name} lost; asking to join again')
            self.first = None
            self.nonce = secrets.token_hex(8)
            self.send(self.ready_pub, control.join(self.graph_name, self.nonce))

    def start_at(self, k: int) -> None:
        """Granted from step k: a fresh tug on its link; the commands of steps >= k heard so far run."""
        if self.first is not None and k <= self.first:
            return
        self.get_logger().info(f'{self.graph_name}: joined the ship from step {k}')
        self.first = self.next_k = k
        self.stage = self.fresh()
        for j in sorted(self.pending):
            if j >= k:
                self.step(j, self.pending[j])
        self.pending.clear()

    def on_command(self, k: int, msgs: dict[str, Any]) -> None:
        if k >= self.n:  # step N: the run is over (the plant needs step N-1's reports to send it)
            if not self.done:
                self.get_logger().info(f'step {self.n}, the end of the run: finishing')
            self.done = True
            return
        u = codecs.command_of(msgs[graph.TUG_COMMAND], k)
        if self.first is None:
            self.pending[k] = u
            return
        if k >= self.next_k:
            self.step(k, u)
        elif self.wall:
            self.late += 1

    def on_watchdog(self, now: float) -> None:
        """Off the lockstep: each step whose command is over the limit past its due time
        (the latest command's arrival plus the periods since) is stepped without one."""
        if self.first is None or self.last_command is None:
            return
        k_last, at = self.last_command
        while self.next_k < self.n and now >= at + (self.next_k - k_last) * self.period_s + self.limit_s:
            self.publish(self.next_k, None)
            self.unheard += 1

    def report(self) -> dict[str, Any]:
        out = super().report()
        if self.wall:
            out['commands'] = {'unheard_steps': self.unheard, 'late': self.late}
        return out

    def step(self, k: int, u: TugCommand) -> None:
        """Step k with the allocator's command (its slot is this tug's); a gap in the steps
        (the DP computer missed some) is missing commands, as a lost one is."""
        while self.next_k < k:
            self.publish(self.next_k, None)
        self.publish(k, u)
        if self.wall:
            self.last_command = (k, self.wall_time())

    def publish(self, k: int, u: TugCommand | None) -> None:
        if k >= self.n:
            return
        t_ns = graph.stamp_ns(k, self.h_ns)
        r = self.stage.step(Tick(k, t_ns, self.h), {} if u is None else {graph.TUG_COMMAND: Stamped(u, t_ns)})[0]
        self.next_k = k + 1
        self.send(self.pub, codecs.report_msg(t_ns, r))


def main() -> int:
    return run_node(TugNode)
