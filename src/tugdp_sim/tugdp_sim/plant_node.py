"""plant: the ship plus bias and waves, the single time authority of the lockstep.

Publishes /clock, the true state (ship/state, for recording and evaluation only) and the
fleet's status (tugs/status) at t_k, then waits for step k's tug command and every counted
tug's report of step k (tug_i/report: what it delivered over [t_k, t_k+1]), integrates with
the wrench the tugs report delivering (B f), and publishes step k+1. The tugs are nodes of
their own (tugdp_tug.tug_node): the plant sums what they report, never what was asked.

Simulated time starts once the graph is matched as the plant sees it through the rclpy graph
API: every per-step topic of tugdp_core.graph (/clock too, each tug's report) has a writer and
as many readers as the graph has, with the graph's QoS (graph.unmatched). Any node that keeps
the contract of docs/interfaces.md can so take a bundled node's place. Seeing every endpoint
does not mean every writer has matched every reader, and a writer that ends before a late
reader matched takes its history with it: so sim time also waits for the word on
system/ready of each node in `ready_nodes`, and for every tug's request to join (the
handshake of tugdp_tug.tug_node), granted from step 0. After `graph_report_s` of waiting the
plant logs what is missing (and sends it on system/progress), then as often again.

Deadlines (wall time). The first command (step 0) may take up to `first_command_deadline_s`.
After it, a command missing for `command_deadline_s` is a missed deadline of the DP chain:
the tugs' last delivered forces are held (for `hold_missed_commands` periods in a row, then
zero: the chain is gone) and the miss counted. A tug whose report of step k has not come
within `report_deadline_s` of the step's start, the command being in, is counted lost from
step k (zero force, unavailable; the allocator reallocates from step k+1); so is one whose
report writer's liveliness is lost (a QoS event: its DDS participant stopped asserting it
within graph.FLEET_LEASE_S, a dead process or a cut link, seen even while the plant is not
waiting for it). Each loss and rejoin is published on diagnostics (tugdp/fleet, recorded)
and said on system/ready (`plant lost tug_i`, which a live tug answers by asking to join
again). A lost tug that asks to join is granted from the next step the plant publishes.

`fault_gates`: steps before which the plant pauses for the launcher to play a tug's process
fault (the scenario's faults.kill_node = tug_i, kill_s, restart_s): it says {"gate": k} on
system/progress and goes on once the launcher says `tugdp_launcher@k` on system/ready (with
`tugdp_launcher@k tug_i`: once tug_i has also asked to join), so the fault falls on the same
step in every run and the run equals the in-process one.
"""
from __future__ import annotations

import json
import time
from typing import Any

from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
from std_msgs.msg import String

from tugdp_core import build as core_build
from tugdp_core import graph, handshake
from tugdp_core.values import ShipState, TugStatus
from tugdp_ros import codecs, qos
from tugdp_ros.lifecycle import main as run_node
from tugdp_ros.node import TugdpNode
from tugdp_sim.convert import diagnostics_msg, fleet_event_msg
from tugdp_sim.stages import PlantStage

NAME = 'plant'


class PlantNode(TugdpNode):
    NAME = NAME
    CONFIGS = (PlantStage, core_build.Timing)

    def __init__(self) -> None:
        super().__init__()
        v = self.values
        param = self.declare_option
        self.deadline_s = float(param('command_deadline_s', 2.0, 'wall-clock wait for the tug command (s)', 1e-3))
        self.report_deadline_s = float(param('report_deadline_s', 2.0, 'wall-clock wait (s) from the start of a step '
                                             "for a counted tug's report, its command being in; then it is lost",
                                             1e-3))
        self.first_deadline_s = float(param('first_command_deadline_s', 30.0, 'wall-clock wait for the command of '
                                            'step 0, while the last pairs of the graph match (s)', 1e-3))
        self.hold_missed = int(param('hold_missed_commands', 1, 'missed deadlines in a row during which the last '
                                     'delivered forces are held; after them zero thrust'))
        self.rtf = float(param('real_time_factor', 0.0, 'pace sim time at this multiple of wall time (0 = lockstep '
                                                        'as fast as the chain runs)', 0.0))
        self.progress_s = float(param('progress_period_s', 0.0, f'publish the progress on {graph.PROGRESS} every so '
                                                                'many wall seconds (0 = never)', 0.0))
        self.graph_report_s = float(param('graph_report_s', 5.0, 'wall seconds of waiting for the graph after which '
                                          'what is missing is logged (then as often)', 0.1))
        self.stage = PlantStage.from_values(v)  # its plant and its fleet status; this node steps them itself
        self.fleet = self.stage.fleet
        n = self.fleet.n
        self.ready_nodes = set(param('ready_nodes', [x for x in graph.start_order(n) if x != NAME],
                                     f'nodes whose announcement on {graph.READY} (every one of their '
                                     'subscriptions matched) sim time also waits for; the launcher leaves out '
                                     'replaced nodes'))
        gates = param('fault_gates', [-1], 'steps before which to wait for the launcher (it plays a tug process '
                      'fault; -1: none)')
        self.gates = {int(k) for k in gates if k >= 0}
        self.released: dict[int, str] = {}  # gate step -> the tug whose join the launcher also awaits ('' none)
        self.heard: set[str] = set()
        self.requests: dict[int, str] = {}  # tug -> the nonce of its latest request to join
        self.h = float(v['run.control_period_s'])
        self.n = core_build.Timing.from_values(v).steps
        self.plant = self.stage.plant
        self.k = -1  # -1: waiting for the graph
        self.missed = 0
        self.missed_in_a_row = 0
        self.stale = 0
        self.unexpected = 0  # reports carrying another tug's number than their topic's
        self.dead: set[int] = set()  # tugs whose report writer lost its liveliness
        self.losses: list[dict[str, Any]] = []  # each tug lost or back: step, how
        self.gated = -1  # the gate the plant waits at (-1: none)
        self.waiting: list[str] = []  # what the graph still lacks, topic by topic
        self.t_graph = 0.0  # wall time of the last look at the graph
        self.t_reported = self.wall_time()  # of the last report of what is missing
        self.t_start = 0.0
        self.t_published = 0.0
        self.t_progress = 0.0
        self.pub_clock = self.pubs[graph.CLOCK]
        self.pub_state = self.pubs[graph.SHIP_STATE]
        self.pub_tugs = self.pubs[graph.TUG_STATUS]
        self.pub_ready = self.pubs[graph.READY]
        self.pub_progress = self.pubs[graph.PROGRESS] if self.progress_s else None
        self.report_topic = {i: graph.fleet_topic(graph.TUG_REPORT, i) for i in range(1, n + 1)}
        profiles = {t: (qos.FLEET_SUB, SubscriptionEventCallbacks(
            liveliness=lambda info, i=i: self.on_liveliness(i, info))) for i, t in self.report_topic.items()}
        self.joined = self.join(self.on_step, tugs=self.fleet.tugs, profiles=profiles)
        self.listen(graph.READY, self.on_word)
        self.create_timer(min(0.01, self.deadline_s / 4, self.report_deadline_s / 4), self.on_tick, clock=self._wall)

    # -- the fleet --------------------------------------------------------------------------
    def await_counted(self) -> None:
        """The step join awaits the command and the reports of the tugs counted now (at step
        N the command only: the tugs report steps 0..N-1, N ends the run)."""
        last = self.k >= self.n
        self.joined.require([graph.TUG_COMMAND, *(self.report_topic[i] for i in self.fleet.counted() if not last)])

    def on_word(self, msg: Any) -> None:
        word = msg.data
        self.heard.add(word)
        f = handshake.parse(word)
        if f and f[0] == 'join' and graph.tug_of(f[1]) in self.report_topic:
            self.requests[graph.tug_of(f[1])] = f[2]
        elif f and f[0] == 'release':
            self.released[int(f[1])] = f[2]

    def on_liveliness(self, i: int, info: Any) -> None:
        """Tug i's report writer: liveliness lost (not_alive_count up) marks it dead until it joins again."""
        if info.not_alive_count_change > 0 and not self.fleet.lost[i - 1]:
            self.get_logger().warning(f'{self.report_topic[i]}: liveliness lost (no assertion within '
                                      f'{graph.FLEET_LEASE_S:g} s)')
            self.dead.add(i)

    def lose(self, tugs: list[tuple[int, str]]) -> None:
        """Each (tug i, how it was seen) counted lost from step k: published, said, no longer
        awaited; then the step may be complete and run."""
        k = max(self.k, 0)
        for i, how in tugs:
            why = {'deadline': f'no report within {self.report_deadline_s:g} s (the step deadline)',
                   'liveliness': f'its report writer\'s liveliness lost (lease {graph.FLEET_LEASE_S:g} s)'}[how]
            text = f'tug_{i} lost from step {k} (t = {k * self.h:.1f} s): {why}'
            self.get_logger().warning(text)
            self.fleet.lose(i)
            self.dead.discard(i)
            self.requests.pop(i, None)
            # wall times for the bench only (how soon a dead tug is counted lost), never for the maths
            self.losses.append({'tug': i, 'event': 'lost', 'step': k, 'detected_by': how,
                                'after_step_start_s': self.wall_time() - self.t_published, 'epoch_s': time.time()})
            self.send(self.diag_pub, fleet_event_msg(graph.stamp_ns(k, self.h_ns), i, 'lost', how, text))
            self.send(self.pub_ready, String(data=handshake.lost(f'tug_{i}')))
        self.await_counted()

    def grant(self, k: int) -> None:
        """Every lost tug (at the start: every tug) that asked to join is counted from step k."""
        for i, nonce in sorted(self.requests.items()):
            if k > 0 and not self.fleet.lost[i - 1]:
                continue  # counted: a new process of it is granted once the old one is lost
            del self.requests[i]
            self.dead.discard(i)
            if k > 0:
                self.fleet.rejoin(i)
                text = f'tug_{i} back from step {k} (t = {k * self.h:.1f} s): asked to join, granted'
                self.get_logger().info(text)
                self.losses.append({'tug': i, 'event': 'rejoined', 'step': k, 'detected_by': 'handshake'})
                self.send(self.diag_pub, fleet_event_msg(graph.stamp_ns(k, self.h_ns), i, 'rejoined', 'handshake',
                                                         text))
            self.send(self.pub_ready, String(data=handshake.grant(f'tug_{i}', nonce, k)))
        self.await_counted()

    # -- the graph ----------------------------------------------------------------------------
    def unmatched(self) -> list[str]:
        """What each per-step topic still lacks (graph.unmatched), as this node's graph cache
        sees the writers and readers."""
        def endpoints(infos: list[Any]) -> list[graph.Endpoint]:
            return [graph.Endpoint(i.node_name, i.qos_profile.reliability == ReliabilityPolicy.RELIABLE,
                                   i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL) for i in infos]
        out = []
        for topic in graph.per_step(self.fleet.n):
            name = self.resolve_topic_name(topic)
            problem = graph.unmatched(topic, endpoints(self.get_publishers_info_by_topic(name)),
                                      endpoints(self.get_subscriptions_info_by_topic(name)), self.fleet.n)
            if problem:
                out.append(problem)
        return out

    def on_tick(self) -> None:
        now = self.wall_time()
        if self.k < 0:
            self.wait_for_graph(now)
            return
        if self.done:
            return
        if self.progress_s and now - self.t_progress >= self.progress_s:
            self.tell_progress(now)
        if self.gated >= 0:
            self.pass_gate()
            return
        got = self.joined.pending.get(self.k, {})
        wait = now - self.t_published
        silent = [i for i in self.fleet.counted() if self.report_topic[i] not in got] if self.k < self.n else []
        # liveliness lost: no use waiting for its report; past the deadline, with the command in
        late = [(i, 'liveliness') for i in silent if i in self.dead]
        if graph.TUG_COMMAND in got and wait > self.report_deadline_s:
            late += [(i, 'deadline') for i in silent if i not in self.dead]
        if late:
            self.lose(late)
            return
        if graph.TUG_COMMAND in got:
            return
        limit = self.deadline_s if self.k > 0 else max(self.deadline_s, self.first_deadline_s)
        if wait > limit:
            self.missed += 1
            self.missed_in_a_row += 1
            zero = self.missed_in_a_row > self.hold_missed
            self.get_logger().warning(
                f'no {graph.TUG_COMMAND} stamped t = {self.k * self.h:.1f} s within {limit:g} s: '
                f'{"zero thrust" if zero else "holding the delivered forces"} (missed {self.missed})')
            self.joined.pending.pop(self.k, None)
            self.fleet.hold(self.k, zero)
            self.advance()

    def wait_for_graph(self, now: float) -> None:
        if now - self.t_graph < 0.05:  # the graph is looked at every 50 ms
            return
        self.t_graph = now
        self.waiting = self.unmatched()
        if not self.is_ready:
            self.waiting.append(f'{graph.TUG_COMMAND}: the plant\'s own readers have not all matched a writer')
        if not self.ready_nodes <= self.heard:  # seeing endpoints is not every pair matched
            silent = ', '.join(sorted(self.ready_nodes - self.heard))
            self.waiting.append(f'{graph.READY}: no word yet from {silent}')
        asked = set(self.requests)
        if len(asked) < self.fleet.n:
            silent = ', '.join(f'tug_{i}' for i in self.report_topic if i not in asked)
            self.waiting.append(f'{graph.READY}: no request to join from {silent}')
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

    def pass_gate(self) -> None:
        """Go on from the gate once the launcher has released it (and the tug it names asked to join)."""
        k = self.gated
        if k not in self.released:
            return
        tug = graph.tug_of(self.released[k])
        if tug and tug not in self.requests:
            return
        self.gated = -1
        self.publish_step()

    def tell_progress(self, now: float, gate: int = -1) -> None:
        """Sim time, its end, wall time since the start (s) and missed deadlines, as JSON on
        system/progress (wall-clock data: never recorded); at a gate, its step."""
        if self.pub_progress is None:
            return
        self.t_progress = now
        if self.k < 0:  # before the start: what the graph lacks
            self.pub_progress.publish(String(data=json.dumps({'waiting': self.waiting})))
            return
        p = {'t': self.k * self.h, 'total': self.n * self.h, 'wall': now - self.t_start, 'missed': self.missed}
        if gate >= 0:
            p['gate'] = gate
        self.pub_progress.publish(String(data=json.dumps(p)))

    # -- the step -----------------------------------------------------------------------------
    def on_step(self, k: int, msgs: dict[str, Any]) -> None:
        """Step k's command and every counted tug's report are in."""
        if self.k < 0 or self.done or self.gated >= 0:
            return
        if k != self.k:
            self.stale += 1
            return
        self.missed_in_a_row = 0
        if k < self.n:
            reports = {}
            for i in self.fleet.counted():
                msg = msgs[self.report_topic[i]]
                if msg.tug != i:  # a tug started with the wrong number: its reports are not tug i's
                    self.unexpected += 1
                    self.get_logger().error(f'{self.report_topic[i]}: a report of tug {msg.tug}; tug {i} counted lost',
                                            throttle_duration_sec=2.0)
                    self.fleet.lose(i)
                    continue
                reports[i] = codecs.report_of(msg, k)
            self.fleet.take(k, reports)
        self.advance()

    def advance(self) -> None:
        """Integrate over [t_k, t_k+1] with what the tugs delivered and publish step k+1; done after step N."""
        if self.k >= self.n:
            self.done = True
            self.wall_s = self.wall_time() - self.t_start
            lost = tuple(f'tug_{i + 1}' for i in range(self.fleet.n) if self.fleet.lost[i])
            self.send(self.diag_pub, diagnostics_msg(graph.stamp_ns(self.k, self.h_ns), self.k, self.n, self.missed,
                                                     self.stale, self.wall_s, lost))
            return
        self.plant.step(self.fleet.tau, self.h)
        self.k += 1
        if self.rtf > 0.0:  # paced mode: wall time by definition, never used by the maths
            wait = self.t_start + self.k * self.h / self.rtf - self.wall_time()
            if wait > 0.0:
                time.sleep(wait)
        self.publish_step()

    def publish_step(self) -> None:
        if self.k in self.gates and self.gated < 0 and self.k not in self.released:
            self.gated = self.k  # the launcher plays a fault now: on_tick goes on once it is done
            self.tell_progress(self.wall_time(), gate=self.k)
            return
        t_ns = graph.stamp_ns(self.k, self.h_ns)
        # The lockstep's critical path first: ship/state starts the chain (sensors), /clock
        # (guidance) and tugs/status (allocator) are needed hops later. A write takes 0.25 ms
        # of wall time here, /clock with its readers 0.8 ms (docs/performance.md).
        p, f = self.plant, self.fleet
        self.send(self.pub_state, codecs.ship_state_msg(t_ns, ShipState(p.eta, p.nu, p.b, p.xi, p.eta_w)))
        self.send(self.pub_clock, codecs.clock_msg(t_ns))
        self.send(self.pub_tugs, codecs.tug_status_msg(t_ns, TugStatus(f.available, f.f_max, f.force, f.tau, f.state,
                                                                       f.received, f.lost)))
        self.t_published = self.wall_time()
        # (and the step's join) after the status: a tug back from step k is unavailable in k's, as in-process
        self.grant(self.k)

    def report(self) -> dict[str, Any]:
        return {**super().report(), 'steps': max(self.k, 0), 'steps_expected': self.n, 'finished': self.done,
                'missed_deadlines': self.missed, 'stale_commands': self.stale, 'fleet_events': self.losses,
                'wall_time_s': getattr(self, 'wall_s', self.wall_time() - self.t_start if self.k >= 0 else 0.0)}


def main() -> int:
    return run_node(PlantNode)
