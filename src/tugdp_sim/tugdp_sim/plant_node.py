"""plant: the ship plus bias and waves, the single time authority of the lockstep.

Publishes /clock and the true state (ship/state, for recording and evaluation only) at t_k,
then waits for the tug command stamped t_k, applies the wrench the tugs deliver (B f), and
integrates to t_k+1. Simulated time starts once the graph is matched as the plant sees it
through the rclpy graph API: every per-step topic of tugdp_core.graph (/clock too) has a
writer and as many readers as the graph has, with the graph's QoS (graph.unmatched). Any node
that keeps the contract of docs/interfaces.md can so take a bundled node's place. Seeing every
endpoint does not mean every writer has matched every reader, and a writer that ends before a
late reader matched takes its history with it: so sim time also waits for the word on
system/ready of each node in `ready_nodes` (a tugdp node sends it once all its subscriptions
have matched; the launcher leaves replaced nodes out). After
`graph_report_s` of waiting the plant logs what is missing (and sends it on system/progress),
then as often again. The first command (step 0) may take up to `first_command_deadline_s`: a
chain hop matched late (discovery took seconds here) only delays step 0; once its command is
in, every hop of the chain is matched. After it, a command missing for `command_deadline_s` of
wall time is a missed deadline: the last command is held (for `hold_missed_commands` periods in a row,
then zero thrust: the safe command once the chain is gone) and the miss counted and reported.
The tugs (tugdp_tug's cores: each one's radio link, dynamics and loss policy) are stepped
here with the command (tugdp_sim.fleet_status.LocalFleet, as in the in-process loop); the
plant integrates with the mean forces they report, and tugs/status is the fleet's reports.
"""
from __future__ import annotations

import json
import time
from typing import Any

import numpy as np
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
from std_msgs.msg import String

from tugdp_core import graph
from tugdp_ros.lifecycle import main as run_node
from tugdp_ros.node import TugdpNode
from tugdp_sim import build
from tugdp_sim.convert import clock_msg, diagnostics_msg, state_msg, tug_status_msg
from tugdp_sim.fleet_status import local_fleet

NAME = 'plant'


class PlantNode(TugdpNode):
    NAME = NAME
    BUILDERS = (build.plant, local_fleet, build.steps)

    def __init__(self) -> None:
        super().__init__()
        v = self.values
        param = self.declare_option
        self.deadline_s = float(param('command_deadline_s', 2.0, 'wall-clock wait for the tug command (s)', 1e-3))
        self.first_deadline_s = float(param('first_command_deadline_s', 30.0, 'wall-clock wait for the command of '
                                            'step 0, while the last pairs of the graph match (s)', 1e-3))
        self.hold_missed = int(param('hold_missed_commands', 1, 'missed deadlines in a row during which the last '
                                     'command is held; after them zero thrust'))
        self.rtf = float(param('real_time_factor', 0.0, 'pace sim time at this multiple of wall time (0 = lockstep '
                                                        'as fast as the chain runs)', 0.0))
        self.progress_s = float(param('progress_period_s', 0.0, f'publish the progress on {graph.PROGRESS} every so '
                                                                'many wall seconds (0 = never)', 0.0))
        self.graph_report_s = float(param('graph_report_s', 5.0, 'wall seconds of waiting for the graph after which '
                                          'what is missing is logged (then as often)', 0.1))
        self.ready_nodes = set(param('ready_nodes', [n for n in graph.NODES if n != NAME],
                                     f'nodes whose announcement on {graph.READY} (every one of their '
                                     'subscriptions matched) sim time also waits for; the launcher leaves out '
                                     'replaced nodes'))
        self.heard: set[str] = set()
        self.h = float(v['run.control_period_s'])
        self.n = build.steps(v)
        self.plant = build.plant(v)
        self.tugs = local_fleet(v)
        self.fleet = self.tugs.status
        self.f = np.zeros(self.fleet.n)  # last command applied (N)
        self.k = -1  # -1: waiting for the graph
        self.missed = 0
        self.missed_in_a_row = 0
        self.stale = 0
        self.waiting: list[str] = []  # what the graph still lacks, topic by topic
        self.t_graph = 0.0  # wall time of the last look at the graph
        self.t_reported = self.wall_time()  # of the last report of what is missing
        self.t_start = 0.0
        self.t_published = 0.0
        self.t_progress = 0.0
        self.pub_clock = self.pubs[graph.CLOCK]
        self.pub_state = self.pubs[graph.SHIP_STATE]
        self.pub_tugs = self.pubs[graph.TUG_STATUS]
        self.pub_progress = self.pubs[graph.PROGRESS] if self.progress_s else None
        self.join(self.on_command, tugs=self.fleet.tugs)
        self.listen(graph.READY, lambda msg: self.heard.add(msg.data))
        self.create_timer(min(0.01, self.deadline_s / 4), self.on_tick, clock=self._wall)

    def unmatched(self) -> list[str]:
        """What each per-step topic still lacks (graph.unmatched), as this node's graph cache
        sees the writers and readers."""
        def endpoints(infos: list[Any]) -> list[graph.Endpoint]:
            return [graph.Endpoint(i.node_name, i.qos_profile.reliability == ReliabilityPolicy.RELIABLE,
                                   i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL) for i in infos]
        out = []
        for topic in graph.PER_STEP:
            name = self.resolve_topic_name(topic)
            problem = graph.unmatched(topic, endpoints(self.get_publishers_info_by_topic(name)),
                                      endpoints(self.get_subscriptions_info_by_topic(name)))
            if problem:
                out.append(problem)
        return out

    def on_tick(self) -> None:
        now = self.wall_time()
        if self.k < 0:
            if now - self.t_graph < 0.05:  # the graph is looked at every 50 ms
                return
            self.t_graph = now
            self.waiting = self.unmatched()
            if not self.is_ready:
                self.waiting.append(f'{graph.TUG_COMMAND}: the plant\'s own reader has matched no writer')
            if not self.ready_nodes <= self.heard:  # seeing endpoints is not every pair matched
                silent = ', '.join(sorted(self.ready_nodes - self.heard))
                self.waiting.append(f'{graph.READY}: no word yet from {silent}')
            if self.waiting:
                if now - self.t_reported >= self.graph_report_s:
                    self.t_reported = now
                    self.get_logger().warning('waiting for the graph: ' + ' | '.join(self.waiting))
                    self.tell_progress(now)
                return
            self.get_logger().info('graph matched (every per-step topic has its writer and readers): sim time starts')
            self.t_start = now
            self.k = 0
            self.tell_progress(now)
            self.publish_step()
            return
        if self.done:
            return
        if self.progress_s and now - self.t_progress >= self.progress_s:
            self.tell_progress(now)
        limit = self.deadline_s if self.k > 0 else max(self.deadline_s, self.first_deadline_s)
        if now - self.t_published > limit:
            self.missed += 1
            self.missed_in_a_row += 1
            if self.missed_in_a_row > self.hold_missed:
                self.f = np.zeros_like(self.f)  # the chain is gone: the safe command is no push
            self.get_logger().warning(
                f'no {graph.TUG_COMMAND} stamped t = {self.k * self.h:.1f} s within {limit:g} s: '
                f'{"zero thrust" if self.missed_in_a_row > self.hold_missed else "holding the last command"} '
                f'(missed {self.missed})')
            self.advance()

    def tell_progress(self, now: float) -> None:
        """Sim time, its end, wall time since the start (s) and missed deadlines, as JSON on
        system/progress (wall-clock data: never recorded)."""
        if self.pub_progress is None:
            return
        self.t_progress = now
        if self.k < 0:  # before the start: what the graph lacks
            self.pub_progress.publish(String(data=json.dumps({'waiting': self.waiting})))
            return
        text = json.dumps({'t': self.k * self.h, 'total': self.n * self.h, 'wall': now - self.t_start,
                           'missed': self.missed})
        self.pub_progress.publish(String(data=text))

    def on_command(self, k: int, msgs: dict[str, Any]) -> None:
        msg = msgs[graph.TUG_COMMAND]
        if self.k < 0 or self.done:
            return
        if k != self.k:
            self.stale += 1
            return
        self.f = np.array(msg.force, dtype=float)
        self.missed_in_a_row = 0
        self.advance()

    def advance(self) -> None:
        """Apply the held command over [t_k, t_k+1] and publish step k+1; done after step N."""
        if self.k >= self.n:
            self.done = True
            self.wall_s = self.wall_time() - self.t_start
            self.send(self.diag_pub, diagnostics_msg(graph.stamp_ns(self.k, self.h_ns), self.k, self.n, self.missed,
                                                     self.stale, self.wall_s))
            return
        # The tugs' response to the held command through their links, felt as its mean.
        self.tugs.step(self.k, self.f)
        self.plant.step(self.fleet.tau, self.h)
        self.k += 1
        if self.rtf > 0.0:  # paced mode: wall time by definition, never used by the maths
            wait = self.t_start + self.k * self.h / self.rtf - self.wall_time()
            if wait > 0.0:
                time.sleep(wait)
        self.publish_step()

    def publish_step(self) -> None:
        t_ns = graph.stamp_ns(self.k, self.h_ns)
        # The lockstep's critical path first: ship/state starts the chain (sensors), /clock
        # (guidance) and tugs/status (allocator) are needed hops later. A write takes 0.25 ms
        # of wall time here, /clock with its 8 readers 0.8 ms (docs/performance.md).
        self.send(self.pub_state, state_msg(t_ns, self.plant.state))
        self.send(self.pub_clock, clock_msg(t_ns))
        f = self.fleet
        self.send(self.pub_tugs, tug_status_msg(t_ns, f.available, f.f_max, f.force, f.tugs.B, f.state, f.received,
                                                f.lost))
        self.t_published = self.wall_time()

    def report(self) -> dict[str, Any]:
        return {**super().report(), 'steps': max(self.k, 0), 'steps_expected': self.n, 'finished': self.done,
                'missed_deadlines': self.missed, 'stale_commands': self.stale,
                'wall_time_s': getattr(self, 'wall_s', self.wall_time() - self.t_start if self.k >= 0 else 0.0)}


def main() -> int:
    return run_node(PlantNode)
