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
reader matched takes its history with it: so sim time also waits for the readiness on
system/ready of each node in `ready_nodes`, and for every tug's request to join (the
handshake of tugdp_tug.tug_node), granted from step 0. After `graph_report_s` of waiting the
plant logs what is missing (and sends it on system/progress), then as often again.

Deadlines (wall time). The first command (step 0) may take up to `first_command_deadline_s`.
After it, a command missing for `command_deadline_s` is a missed deadline of the DP chain:
the tugs' last delivered forces are held (for `hold_missed_commands` periods in a row, then
zero: the chain is gone) and the miss counted. A tug whose report of step k has not come
within `report_deadline_s` of the step's start, the command being in, is counted lost from
step k (zero force, unavailable; the allocator reallocates from step k+1); so is one that
has reported since it was counted and whose report writer's liveliness is lost (a QoS event:
its DDS participant stopped asserting it within graph.FLEET_LEASE_S, a dead process or a cut
link, seen even while the plant is not waiting for it). Each loss and rejoin is published on
system/fleet (FleetEvent, recorded) and a loss said on system/ready (Handshake LOST, which a
live tug answers by asking to join again). A lost tug that asks to join is granted from the
next step the plant publishes.

The coordination itself (step k out, reports in, deadlines, join, grant, lost, gates) is
tugdp_core.lockstep's, a pure core with events in and actions out: this node feeds it what
it sees (the graph, the handshake on system/ready, the step join, liveliness, wall time) and carries
out its actions (publish a step, integrate, hold, count a tug lost or back, grant, finish).

Off the lockstep (run.clock: wall; tugdp_core.wallclock): the plant waits for nobody once the
DP system is up, that is once every tug has answered step 0 (the wall clock's t_0; at most
`first_command_deadline_s` after step 0 went out). Step
k+1 goes out when period k has ended in wall time, t_0 + (k + 1) h / real_time_factor, the
period integrated with the force each counted tug reported last (zero-order hold): the report
of step k if it came within the period, and then the period is the lockstep's to the bit, else
an earlier one's (a late period, counted as missed). A counted tug whose last report is older
than `report_deadline_s`, or whose writer's liveliness is lost, is counted lost at a period's
end. Its exit report (logs/plant.json) gives the late periods and the age of the latest
command at each period's end, in steps and in wall milliseconds.

`fault_gates`: steps before which the plant pauses for the launcher to play a tug's process
fault (the scenario's faults.kill_node = tug_i, kill_s, restart_s): it says {"gate": k} on
system/progress and goes on once the launcher releases gate k on system/ready (Handshake
RELEASE; naming tug_i: once tug_i has also asked to join), so the fault falls on the same
step in every run and the run equals the in-process one.
"""
from __future__ import annotations

import math
import time
from typing import Any

from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

from tugdp_core import build as core_build
from tugdp_core import graph
from tugdp_core.lockstep import (
    Action,
    Await,
    Deadlines,
    Finish,
    Grant,
    Hold,
    Integrate,
    Lockstep,
    Lose,
    Publish,
    Rejoin,
    Wait,
)
from tugdp_core.realtime import Histogram
from tugdp_core.values import ShipState, TugReport, TugStatus
from tugdp_core.wallclock import FreeRun
from tugdp_msgs.msg import Handshake, Progress
from tugdp_ros import codecs, control, qos
from tugdp_ros.lifecycle import main as run_node
from tugdp_ros.node import TugdpNode
from tugdp_sim.stages import PlantStage

NAME = 'plant'


class PlantNode(TugdpNode):
    NAME = NAME
    CONFIGS = (PlantStage, core_build.Timing, core_build.Layout, core_build.Clocking)

    def __init__(self) -> None:
        super().__init__()
        v = self.values
        param = self.declare_option
        deadlines = Deadlines(
            command_s=float(param('command_deadline_s', 2.0, 'wall-clock wait for the tug command (s)', 1e-3)),
            report_s=float(param('report_deadline_s', 2.0, 'wall-clock wait (s) from the start of a step for a '
                                 "counted tug's report, its command being in; then it is lost", 1e-3)),
            first_command_s=float(param('first_command_deadline_s', 30.0, 'wall-clock wait for the command of '
                                        'step 0, while the last pairs of the graph match (s)', 1e-3)),
            hold_missed=int(param('hold_missed_commands', 1, 'missed deadlines in a row during which the last '
                                  'delivered forces are held; after them zero thrust')))
        self.rtf = float(param('real_time_factor', 0.0, 'pace sim time at this multiple of wall time (0 = lockstep '
                                                        'as fast as the chain runs)', 0.0))
        self.progress_s = float(param('progress_period_s', 0.0, f'publish the progress on {graph.PROGRESS} every so '
                                                                'many wall seconds (0 = never)', 0.0))
        self.graph_report_s = float(param('graph_report_s', 5.0, 'wall seconds of waiting for the graph after which '
                                          'what is missing is logged (then as often)', 0.1))
        self.stage = PlantStage.from_values(v)  # its plant and its fleet status; this node steps them itself
        self.plant, self.fleet, n = self.stage.plant, self.stage.fleet, self.stage.fleet.n
        self.output = core_build.Layout.from_values(v).sensors_output  # the graph's rows of this run
        self.ready_nodes = set(param('ready_nodes', [x for x in graph.start_order(n, self.output) if x != NAME],
                                     f'nodes whose announcement on {graph.READY} (every one of their '
                                     'subscriptions matched) sim time also waits for; the launcher leaves out '
                                     'replaced nodes'))
        gates = param('fault_gates', [-1], 'steps before which to wait for the launcher (it plays a tug process '
                      'fault; -1: none)')
        self.h = float(v['run.control_period_s'])
        self.n = core_build.Timing.from_values(v).steps
        # the coordination (step out, reports in, deadlines, join, grant, lost, gates): a pure core
        self.lockstep = Lockstep(self.n, n, deadlines, frozenset(int(k) for k in gates if k >= 0))
        # off the lockstep (run.clock: wall): its own timer in wall time, the latest reports held
        self.wall = core_build.Clocking.from_values(v).clock == 'wall'
        self.free: FreeRun | None = None
        if self.wall:
            if self.rtf <= 0.0:
                raise ValueError("run.clock = 'wall': the plant needs real_time_factor > 0 (x1 by default with "
                                 'scripts/tugdp run --clock wall)')
            if any(k >= 0 for k in gates):
                raise ValueError("run.clock = 'wall': a tug process fault of the run plan (faults.kill_node tug_i) "
                                 'is played at a step of the lockstep; run it with run.clock lockstep')
            self.free = FreeRun(self.n, self.h / self.rtf, deadlines.report_s)
        self.granted_at: dict[int, float] = {}  # wall: when each tug was last granted (s)
        self.heard: set[str] = set()  # every node heard ready on system/ready
        self.reports: dict[int, Any] = {}  # the reports of the step that came in last, by tug
        self.losses: list[dict[str, Any]] = []  # each tug lost or back: step, how
        self.waiting: list[str] = []  # what the graph still lacks, topic by topic
        self.t_graph = self.t_start = self.t_progress = 0.0  # wall times (s): the last look at the graph, ...
        self.t_reported = self.wall_time()  # ... of the last report of what is missing
        self.pub_progress = self.pubs[graph.PROGRESS] if self.progress_s else None
        self.report_topic = {i: graph.fleet_topic(graph.TUG_REPORT, i) for i in range(1, n + 1)}
        profiles = {t: (qos.FLEET_SUB, SubscriptionEventCallbacks(liveliness=self.liveliness_of(i)))
                    for i, t in self.report_topic.items()}
        self.joined = None
        if self.free is None:
            self.joined = self.join(self.on_step, tugs=self.fleet.tugs, profiles=profiles)
            tick = min(0.01, deadlines.command_s / 4, deadlines.report_s / 4)
        else:
            self.each(self.on_message, tugs=self.fleet.tugs, profiles=profiles)
            tick = max(0.001, min(0.01, self.free.period_s / 20.0))  # a period's end seen within 5 %
        self.listen(graph.READY, self.on_word)
        self.create_timer(tick, self.on_tick, clock=self._wall)

    @property
    def k(self) -> int:
        return self.lockstep.k

    # -- events in --------------------------------------------------------------------------
    def on_word(self, msg: Handshake) -> None:
        if msg.kind == Handshake.READY:
            self.heard.add(msg.node)
        elif msg.kind == Handshake.JOIN and graph.tug_of(msg.node):
            self.lockstep.word_join(graph.tug_of(msg.node), msg.nonce)
        elif msg.kind == Handshake.RELEASE and msg.k >= 0:
            self.lockstep.word_release(msg.k, graph.tug_of(msg.node))

    def liveliness_of(self, i: int) -> Any:
        """The liveliness event callback of tug i's report reader."""
        return lambda info: self.on_liveliness(i, info)

    def on_liveliness(self, i: int, info: Any) -> None:
        """Tug i's report writer: liveliness lost (not_alive_count up) marks it dead until it joins again."""
        if info.not_alive_count_change > 0 and i not in self.lockstep.lost:
            self.get_logger().warning(f'{self.report_topic[i]}: liveliness lost (no assertion within '
                                      f'{graph.FLEET_LEASE_S:g} s)')
            self.lockstep.liveliness_lost(i)

    def on_step(self, k: int, msgs: dict[str, Any]) -> None:
        """Step k's command and every counted tug's report are in."""
        self.reports = {}
        for i in (self.lockstep.counted() if k < self.n else ()):
            msg = msgs.get(self.report_topic[i])  # (a stale step, completed after a missed deadline, may lack it)
            if msg is None:
                continue
            if msg.tug != i:  # a tug started with the wrong number: its reports are not tug i's
                self.get_logger().error(f'{self.report_topic[i]}: a report of tug {msg.tug}; tug {i} counted lost',
                                        throttle_duration_sec=2.0)
                continue
            self.reports[i] = codecs.report_of(msg, k)
        self.execute(self.lockstep.step_in(k, tuple(self.reports), self.wall_time()))

    def on_message(self, topic: str, k: int, msg: Any) -> None:
        """Off the lockstep: a command or a tug's report as it comes; the latest is held."""
        assert self.free is not None
        now = self.wall_time()
        if topic == graph.TUG_COMMAND:
            self.free.command_in(k, now)
            return
        i = graph.tug_of(topic.lstrip('/').partition('/')[0])
        if msg.tug != i:  # a tug started with the wrong number: its reports are not tug i's
            self.get_logger().error(f'{topic}: a report of tug {msg.tug}; not taken as tug {i}\'s',
                                    throttle_duration_sec=2.0)
            return
        if i in self.lockstep.counted():
            self.lockstep.heard.add(i)
            self.free.report_in(i, k, now, codecs.report_of(msg, k))

    def on_wall_tick(self, now: float) -> None:
        """Off the lockstep: at each period's end in wall time, integrate it with the force each
        counted tug reported last (tugs silent beyond the report deadline, or whose writer's
        liveliness is lost, counted lost first) and publish the next step; after N, finish."""
        free, ls = self.free, self.lockstep
        assert free is not None
        k = ls.k
        if not free.started():  # the DP system is up once it has answered step 0 (or its first deadline passed)
            answered = all(i in free.reports for i in ls.counted())
            if not answered and now - ls.t_step <= max(ls.deadlines.command_s, ls.deadlines.first_command_s):
                return
            if not answered:
                self.get_logger().warning('the chain has not answered step 0 within its first deadline: the wall '
                                          'clock starts without it')
            free.start(now)
            return
        if k >= self.n:
            if now >= free.end_of(k):
                self.execute(ls.advance(now))
            return
        if not free.due(k, now):
            return
        dead = [(i, 'liveliness') for i in ls.counted() if i in ls.dead]
        silent = [(i, 'deadline') for i in free.silent(ls.counted(), now, self.granted_at) if i not in ls.dead]
        if dead or silent:
            self.execute(ls.lose(dead + silent))
        held = free.period(k, ls.counted(), now)
        reports = {i: held[i] if i in held else self.opening(i, k) for i in ls.counted()}
        self.fleet.take(k, reports)
        self.plant.step(self.fleet.tau, self.h)
        self.execute(ls.advance(now))

    def opening(self, i: int, k: int) -> TugReport:
        """What a counted tug that has not reported yet is held at: no force, its status as it stands."""
        f = self.fleet
        return TugReport(i, k, int(f.state[i - 1]), 0.0, False, bool(f.available[i - 1]), float(f.f_max[i - 1]))

    def on_tick(self) -> None:
        now = self.wall_time()
        if self.lockstep.k < 0 and not self.lockstep.done:
            self.wait_for_graph(now)
            return
        if self.lockstep.done:
            return
        if self.progress_s and now - self.t_progress >= self.progress_s:
            self.tell_progress(now)
        if self.free is not None:
            self.on_wall_tick(now)
            return
        assert self.joined is not None
        got = self.joined.pending.get(self.lockstep.k, {})
        reported = tuple(i for i, t in self.report_topic.items() if t in got)
        self.execute(self.lockstep.tick(now, graph.TUG_COMMAND in got, reported))

    def wait_for_graph(self, now: float) -> None:
        if now - self.t_graph < 0.05:  # the graph is looked at every 50 ms
            return
        self.t_graph = now
        self.waiting = self.unmatched()
        if not self.is_ready:
            self.waiting.append(f'{graph.TUG_COMMAND}: the plant\'s own readers have not all matched a writer')
        if not self.ready_nodes <= self.heard:  # seeing endpoints is not every pair matched
            silent = ', '.join(sorted(self.ready_nodes - self.heard))
            self.waiting.append(f'{graph.READY}: not ready yet: {silent}')
        if self.lockstep.missing():
            silent = ', '.join(f'tug_{i}' for i in self.lockstep.missing())
            self.waiting.append(f'{graph.READY}: no request to join from {silent}')
        if self.waiting:
            if now - self.t_reported >= self.graph_report_s:
                self.t_reported = now
                self.get_logger().warning('waiting for the graph: ' + ' | '.join(self.waiting))
                self.tell_progress(now)
            return
        self.get_logger().info('graph matched (every per-step topic has its writer and readers): sim time starts')
        self.t_start = now
        self.execute(self.lockstep.graph(now, True))
        self.tell_progress(now)

    def unmatched(self) -> list[str]:
        """What each per-step topic still lacks (graph.unmatched), as this node's graph cache
        sees the writers and readers."""
        def endpoints(infos: list[Any]) -> list[graph.Endpoint]:
            return [graph.Endpoint(i.node_name, i.qos_profile.reliability == ReliabilityPolicy.RELIABLE,
                                   i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL) for i in infos]
        out = []
        for topic in graph.per_step(self.fleet.n, self.output):
            name = self.resolve_topic_name(topic)
            problem = graph.unmatched(topic, endpoints(self.get_publishers_info_by_topic(name)),
                                      endpoints(self.get_subscriptions_info_by_topic(name)), self.fleet.n, self.output,
                                      self.wall)
            if problem:
                out.append(problem)
        return out

    # -- actions out ------------------------------------------------------------------------
    def execute(self, actions: list[Action]) -> None:
        """Carry out what the coordination decided, in its order."""
        for a in actions:
            if isinstance(a, Publish):
                self.publish_step(a.k)
            elif isinstance(a, Integrate):
                self.fleet.take(a.k, self.reports)
                self.plant.step(self.fleet.tau, self.h)
            elif isinstance(a, Hold):
                self.hold(a)
            elif isinstance(a, Lose):
                self.lose(a)
            elif isinstance(a, Rejoin | Grant):
                self.grant(a)
            elif isinstance(a, Await):
                if self.joined is not None:  # off the lockstep nothing is awaited
                    self.joined.require([graph.TUG_COMMAND, *(self.report_topic[i] for i in a.tugs)])
            elif isinstance(a, Wait):
                self.tell_progress(self.wall_time(), gate=a.k)  # the launcher plays a fault now
            elif isinstance(a, Finish):
                self.finish_run(a.k)

    def publish_step(self, k: int) -> None:
        if k > 0 and self.rtf > 0.0 and self.free is None:  # paced mode: wall time by definition, never the maths'
            wait = self.t_start + k * self.h / self.rtf - self.wall_time()
            if wait > 0.0:
                time.sleep(wait)
        t_ns = graph.stamp_ns(k, self.h_ns)
        # The lockstep's critical path first: ship/state starts the chain (sensors), /clock
        # (guidance) and tugs/status (allocator) are needed hops later. A write takes 0.25 ms
        # of wall time here, /clock with its readers 0.8 ms (docs/performance.md).
        p, f = self.plant, self.fleet
        self.send(self.pubs[graph.SHIP_STATE], codecs.ship_state_msg(t_ns, ShipState(p.eta, p.nu, p.b, p.xi, p.eta_w)))
        self.send(self.pubs[graph.CLOCK], codecs.clock_msg(t_ns))
        self.send(self.pubs[graph.TUG_STATUS], codecs.tug_status_msg(t_ns, TugStatus(
            f.available, f.f_max, f.force, f.tau, f.state, f.received, f.lost)))
        self.lockstep.published(self.wall_time())
        # the grants (and the step's join) come after the status: a tug back from step k is
        # unavailable in k's, as in process

    def hold(self, a: Hold) -> None:
        self.get_logger().warning(
            f'no {graph.TUG_COMMAND} stamped t = {a.k * self.h:.1f} s within {a.limit_s:g} s: '
            f'{"zero thrust" if a.zero else "holding the delivered forces"} (missed {self.lockstep.missed})')
        if self.joined is not None:
            self.joined.pending.pop(a.k, None)
        self.fleet.hold(a.k, a.zero)
        self.plant.step(self.fleet.tau, self.h)

    def lose(self, a: Lose) -> None:
        """Tug a.tug counted lost from step a.k: published, said, no longer awaited."""
        self.fleet.lose(a.tug)
        if a.how == 'unexpected':
            return
        d = self.lockstep.deadlines
        why = {'deadline': f'no report within {d.report_s:g} s (the step deadline)',
               'liveliness': f'its report writer\'s liveliness lost (lease {graph.FLEET_LEASE_S:g} s)'}[a.how]
        text = f'tug_{a.tug} lost from step {a.k} (t = {a.k * self.h:.1f} s): {why}'
        self.get_logger().warning(text)
        # wall times for the bench only (how soon a dead tug is counted lost), never for the maths
        self.losses.append({'tug': a.tug, 'event': 'lost', 'step': a.k, 'detected_by': a.how,
                            'after_step_start_s': self.wall_time() - self.lockstep.t_step, 'epoch_s': time.time()})
        self.send(self.pubs[graph.FLEET], control.fleet_event(graph.stamp_ns(a.k, self.h_ns), a.tug, 'lost', a.how,
                                                              text))
        self.send(self.pubs[graph.READY], control.lost(f'tug_{a.tug}'))

    def grant(self, a: Rejoin | Grant) -> None:
        if self.free is not None:  # off the lockstep: silent from now only, its old reports not its
            self.granted_at[a.tug] = self.wall_time()
            self.free.forget(a.tug)
        if isinstance(a, Rejoin):
            self.fleet.rejoin(a.tug)
            text = f'tug_{a.tug} back from step {a.k} (t = {a.k * self.h:.1f} s): asked to join, granted'
            self.get_logger().info(text)
            self.losses.append({'tug': a.tug, 'event': 'rejoined', 'step': a.k, 'detected_by': 'handshake'})
            self.send(self.pubs[graph.FLEET], control.fleet_event(graph.stamp_ns(a.k, self.h_ns), a.tug, 'rejoined',
                                                                  'handshake', text))
            return
        self.send(self.pubs[graph.READY], control.grant(f'tug_{a.tug}', a.nonce, a.k))

    def finish_run(self, k: int) -> None:
        self.done = True
        self.wall_s = self.wall_time() - self.t_start
        lost = tuple(f'tug_{i + 1}' for i in range(self.fleet.n) if self.fleet.lost[i])
        ls = self.lockstep
        missed = len(self.free.late) if self.free is not None else ls.missed  # wall: the periods a report lagged
        self.send(self.pubs[graph.OUTCOME],
                  control.outcome(graph.stamp_ns(k, self.h_ns), k, self.n, missed, ls.stale, self.wall_s, lost))

    def tell_progress(self, now: float, gate: int = -1) -> None:
        """Sim time, its end, wall time since the start (s) and missed deadlines on
        system/progress (wall-clock data: never recorded); at a gate, its step; before the
        start, what the graph lacks."""
        if self.pub_progress is None:
            return
        self.t_progress = now
        ls = self.lockstep
        started = ls.k >= 0
        self.pub_progress.publish(Progress(
            started=started, t_s=max(ls.k, 0) * self.h, total_s=self.n * self.h,
            wall_s=now - self.t_start if started else 0.0, missed=ls.missed, gate=gate,
            waiting=[] if started else list(self.waiting)))

    def report(self) -> dict[str, Any]:
        ls = self.lockstep
        wall: dict[str, Any] = {}
        if self.free is not None:  # off the lockstep: what the timing did (wall time)
            ages = Histogram([x for x in self.free.command_age_ms if math.isfinite(x)])
            steps = self.free.command_age_steps
            wall = {'clock': 'wall', 'late_periods': list(self.free.late), 'command_age_ms': ages.summary(),
                    'command_age_steps': {str(a): steps.count(a) for a in sorted(set(steps))}}
        return {**super().report(), **wall, 'steps': max(ls.k, 0), 'steps_expected': self.n, 'finished': self.done,
                'missed_deadlines': len(self.free.late) if self.free is not None else ls.missed,
                'stale_commands': ls.stale, 'fleet_events': self.losses,
                'wall_time_s': getattr(self, 'wall_s', self.wall_time() - self.t_start if ls.k >= 0 else 0.0)}


def main() -> int:
    return run_node(PlantNode)
