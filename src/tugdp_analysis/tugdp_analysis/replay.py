"""`scripts/tugdp replay BAG`: publish a recorded bag's messages (as serialised bytes, with
/clock from the bag) into a node, at a rate or in lockstep with it.

With `--node NAME` (observer, smc, allocator, sensors, guidance) it starts a fresh node of
that name with the bag's own scenario parameters, replays the node's inputs in lockstep,
captures its outputs and compares them with the recorded ones: exit 0 if every output equals
the recording within --tolerance. With `--chain` it does so for the DP system's whole chain
with no plant (CHAIN_NODES: the navsat converter where the bag's sensors published NavSatFix
and Imu, the observer, guidance, the SMC and the allocator): it plays the sensors' topics,
/clock and tugs/status (what the tugs reported delivering) into them, so a chain runs on a
vessel's recorded sensor data, and their commands are compared with the recorded ones.
`--clock wall` (with --node or --chain) runs the started nodes off the lockstep instead
(run.clock: wall: each on its trigger with the newest of its other inputs, tugdp_core.join)
and plays the bag in wall time at --rate (x1 by default), as a vessel's drivers would publish;
then a node may skip a step whose inputs were stale, and the check passes when it answered at
least WALL_ANSWERED of the recorded steps and those within --tolerance (default 1e-3 there: an
input used a step old moves the estimate by about that much; in the lockstep the outputs are
the recording's to the bit).
Without --node it publishes --topics into the domain (--domain N to reach a node started
elsewhere), optionally awaiting --await topics.

Exit codes: 0 done (and equal), 1 the node disagreed or failed, 2 bad bag or arguments.
"""
from __future__ import annotations

import argparse
import array
import math
import os
import shutil
import sys
import tempfile
import time
from collections import defaultdict
from collections.abc import Collection
from pathlib import Path
from typing import Any

import numpy as np

from tugdp_analysis import bagseries
from tugdp_core import graph as topics
from tugdp_ros import launcher, qos
from tugdp_sim import bag, launching

WALL_ANSWERED = 0.99  # --clock wall: the least share of the recorded steps a node must answer
WALL_TOLERANCE = 1e-3  # --clock wall: the default largest difference of an answered output
WALL_SETTLE_S = 1.0  # --clock wall: wall time given to discovery after every node has matched
# The DP system's chain from the sensors' messages to the tugs' commands (those of a bag's rows)
CHAIN_NODES = ('navsat', 'observer', 'guidance', 'smc', 'allocator')


def chain(output: str) -> tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]:
    """The chain's nodes of a run whose sensors publish `output` (sensors.output), what they
    read from outside it (the sensors' topics, /clock, tugs/status) and what they publish."""
    names = tuple(n for n in topics.nodes(output) if n in CHAIN_NODES)
    made = tuple(dict.fromkeys(t for n in names for t in topics.NODES[n].publishes))
    reads = tuple(dict.fromkeys(t for n in names for t in topics.NODES[n].reads if t not in made))
    return names, reads, made


class ReplayError(Exception):
    """The replayed node did not answer, or answered differently; exit 1."""


def load(bag_dir: Path, publish: list[str], await_: list[str]
         ) -> tuple[dict[str, str], dict[int, list[bag.Message]], list[int]]:
    """(topic -> type, messages to publish (and /clock) by log time, stamps of the recorded
    answers); BagError naming the file if the bag is damaged or lacks a topic."""
    wanted = publish + await_
    by_time: dict[int, list[bag.Message]] = defaultdict(list)
    types: dict[str, str] = {}
    present: set[str] = set()
    try:
        msgs = list(bag.read(bag_dir))
    except bag.BagError:
        raise
    except Exception as exc:  # a damaged file can fail anywhere in the reader
        raise bag.BagError(f'{bag.mcap_file(bag_dir)}: unreadable ({type(exc).__name__}: {exc})') from None
    if not msgs:
        raise bag.BagError(f'{bag.mcap_file(bag_dir)}: the bag holds no messages')
    for m in msgs:
        present.add(m.topic)
        types[m.topic] = m.type
    missing = [t for t in wanted if t not in present]
    if missing:
        raise bag.BagError(f'{bag.mcap_file(bag_dir)}: no topic {", ".join(missing)} in the bag '
                           f'(it has {", ".join(sorted(present))})')
    keep = set(publish) | {topics.CLOCK}
    answers: set[int] = set()
    for m in msgs:
        if m.topic in keep:
            by_time[m.log_time_ns].append(m)
        if m.topic in await_:
            answers.add(m.log_time_ns)
    for t in by_time:  # /clock first within a step
        by_time[t].sort(key=lambda m: m.topic != topics.CLOCK)
    return types, dict(sorted(by_time.items())), sorted(answers)


def _stamp(data: bytes) -> int:
    return bag.cdr_stamp_ns(data)


class Replayer:
    """A plain rclpy node: raw publishers of the replayed topics, raw subscribers of the awaited."""

    def __init__(self, types: dict[str, str], publish: list[str], await_: list[str]) -> None:
        from tugdp_ros.convert import message_class
        from tugdp_ros.tool import ToolNode
        self.tool = ToolNode('tugdp_replay')
        self.node = self.tool.node
        self.pubs = {t: self.node.create_publisher(message_class(types[t]), t, qos.PUB)
                     for t in [topics.CLOCK, *publish] if t in types}
        self.got: dict[str, dict[int, bytes]] = {t: {} for t in await_}
        for t in await_:
            self.node.create_subscription(message_class(types[t]), t, self._on(t), qos.SUB, raw=True)
        self.ready: set[str] = set()
        from tugdp_msgs.msg import Handshake
        self.node.create_subscription(Handshake, topics.READY, self._on_ready, qos.SUB)

    def _on_ready(self, msg: Any) -> None:
        if msg.kind == msg.READY:
            self.ready.add(msg.node)

    def _on(self, topic: str) -> Any:
        def cb(data: bytes) -> None:
            self.got[topic][_stamp(data)] = data
        return cb

    def spin_until(self, cond: Any, timeout_s: float, what: str) -> None:
        try:
            self.tool.spin_until(cond, timeout_s, what)
        except TimeoutError as exc:
            raise ReplayError(str(exc)) from None

    def matched(self) -> bool:
        return (all(p.get_subscription_count() > 0 for t, p in self.pubs.items() if t != topics.CLOCK)
                and all(s.get_publisher_count() > 0 for s in self.node.subscriptions if s.topic_name != '/' +
                        topics.READY))

    def close(self) -> None:
        self.tool.close()


def replay(rep: Replayer, by_time: dict[int, list[bag.Message]], rate: float, lockstep: bool,
           await_: list[str], answers: list[int], timeout_s: float, first_answered: bool = False) -> int:
    """Publish step by step; in lockstep wait after each step that the recording answered.
    `first_answered` (off the lockstep): the wall clock starts once the first step is answered,
    as the plant's does (the DP system is up once it has answered step 0)."""
    decode = bagseries.Decoder()
    answered = set(answers)
    t0_wall, t0_sim = time.monotonic(), next(iter(by_time), 0)
    for i, (t, msgs) in enumerate(by_time.items()):
        if i == 1 and first_answered and t0_sim in answered:
            rep.spin_until(lambda: all(t0_sim in rep.got[a] for a in await_), timeout_s,
                           f'{", ".join(await_)} stamped {t0_sim * 1e-9:.3f} s')
            t0_wall = time.monotonic() - (t - t0_sim) * 1e-9 / rate
        if rate > 0 and not lockstep:
            wait = t0_wall + (t - t0_sim) * 1e-9 / rate - time.monotonic()
            until = time.monotonic() + wait
            while time.monotonic() < until:  # keep serving callbacks while pacing
                rep.tool.spin_once(min(0.01, max(0.0, until - time.monotonic())))
        for m in msgs:
            rep.pubs[m.topic].publish(decode.current_bytes(m))  # an older bag's types as today's
        if lockstep and await_ and t in answered:
            rep.spin_until(lambda t=t: all(t in rep.got[a] for a in await_), timeout_s,
                           f'{", ".join(await_)} stamped {t * 1e-9:.3f} s')
        else:
            rep.tool.spin_once(0.0)
    return len(by_time)


def compare(recorded: dict[int, Any], captured: dict[int, Any], skip: Collection[str] = ()
            ) -> tuple[int, float, list[str]]:
    """(messages compared, max abs float difference, other mismatches) between two stamp maps;
    `skip`: fields not compared (those a recorded message's definition lacks: added since)."""
    worst, problems = 0.0, []
    for stamp, rec in recorded.items():
        if stamp not in captured:
            problems.append(f'no output stamped {stamp * 1e-9:.3f} s' if isinstance(stamp, int) else f'no {stamp}')
            continue
        d, bad = _diff(rec, captured[stamp], '', skip)
        worst = max(worst, d)
        problems += [f'{stamp * 1e-9:.3f} s: {b}' if isinstance(stamp, int) else f'{stamp}: {b}' for b in bad]
    return len(recorded), worst, problems


# What may differ between two runs of the same scenario and seed: the start-up handshake's
# order, and the wall time in the plant's outcome.
UNCOMPARED = ('/' + topics.READY,)
WALL_VALUES = ('wall_time_s',)  # of the plant's RunOutcome


def bag_messages(bag_dir: Path) -> dict[str, dict[Any, Any]]:
    """Every message of a bag, decoded, by topic: {stamp (ns): msg}, or for system/exit (many
    nodes, one stamp) {(stamp, node): msg}; the outcome's wall-clock values zeroed."""
    from rclpy.serialization import deserialize_message

    from tugdp_ros.convert import message_class
    out: dict[str, dict[Any, Any]] = {}
    for m in bag.read(bag_dir):
        if m.topic in UNCOMPARED:
            continue
        msg = deserialize_message(m.data, message_class(m.type))
        key: Any = m.log_time_ns
        if m.topic == '/' + topics.EXIT:
            key = (m.log_time_ns, msg.node)
        elif m.topic == '/' + topics.OUTCOME:
            for f in WALL_VALUES:
                setattr(msg, f, 0.0)
        out.setdefault(m.topic, {})[key] = msg
    return out


def compare_bags(a: Path, b: Path, tolerance: float = 1e-9, skip: tuple[str, ...] = ()) -> list[str]:
    """Problems between two bags of the same run (empty: equal message for message, stamps
    identical, floats within `tolerance`), the handshake, wall times and `skip` topics aside."""
    ma, mb = bag_messages(a), bag_messages(b)
    for t in skip:
        ma.pop(t, None)
        mb.pop(t, None)
    problems = [f'{t}: only in {a if t in ma else b}' for t in sorted(set(ma) ^ set(mb))]
    for t in sorted(set(ma) & set(mb)):
        if len(ma[t]) != len(mb[t]):
            problems.append(f'{t}: {len(ma[t])} messages in {a}, {len(mb[t])} in {b}')
        _, worst, bad = compare(ma[t], mb[t])
        if worst > tolerance:
            problems.append(f'{t}: values differ by {worst:.3g} (> {tolerance:g})')
        problems += [f'{t}: {p}' for p in bad[:3]]
    return problems


def _diff(a: Any, b: Any, path: str, skip: Collection[str] = ()) -> tuple[float, list[str]]:
    if hasattr(a, 'get_fields_and_field_types'):
        worst, bad = 0.0, list[str]()
        for f in a.get_fields_and_field_types():
            if not path and f in skip:
                continue
            d, p = _diff(getattr(a, f), getattr(b, f), f'{path}.{f}' if path else f)
            worst, bad = max(worst, d), bad + p
        return worst, bad
    if isinstance(a, float) or (isinstance(a, np.ndarray) and a.dtype.kind == 'f') or (
            isinstance(a, array.array) and a.typecode in 'fd'):  # rclpy gives sequence<double> as array('d')
        d = float(np.max(np.abs(np.asarray(a, dtype=float) - np.asarray(b, dtype=float)), initial=0.0))
        return (d, []) if math.isfinite(d) else (math.inf, [f'{path}: not finite'])
    if isinstance(a, (list, tuple, np.ndarray)):
        a, b = list(a), list(b)
        if len(a) == len(b) and a and all(hasattr(x, 'get_fields_and_field_types') for x in a):
            worst, bad = 0.0, []  # a sequence of messages (markers, statuses, key-values): element by element
            for i, (x, y) in enumerate(zip(a, b, strict=True)):
                d, p = _diff(x, y, f'{path}[{i}]')
                worst, bad = max(worst, d), bad + p
            return worst, bad
    if isinstance(a, str) and isinstance(b, str) and a != b:
        x, y = _number(a), _number(b)  # a number written as text (a diagnostic's value): as a number
        if x is not None and y is not None:
            d = abs(x - y)
            return (d, []) if math.isfinite(d) or x == y else (math.inf, [f'{path}: {a!r} != {b!r}'])
    return (0.0, []) if a == b else (0.0, [f'{path}: {a!r} != {b!r}'])


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='replay', description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('bag', type=Path, help='rosbag2 folder or .mcap file')
    which = ap.add_mutually_exclusive_group()
    which.add_argument('--node', choices=list(topics.WORKERS),
                       help='start a fresh node of this name and check its outputs against the bag')
    which.add_argument('--chain', action='store_true',
                       help="start the chain's nodes (CHAIN_NODES of the bag's sensors) and play the sensors' "
                            'topics, /clock and tugs/status into them, with no plant; check their outputs')
    ap.add_argument('--topics', nargs='+', help="topics to publish (default with --node: the node's inputs)")
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument('--rate', type=float, default=None, help='publish at X times recorded time (0 = at once)')
    mode.add_argument('--lockstep', action='store_true', help='after each step wait for the --await topics')
    ap.add_argument('--await', dest='await_', nargs='+', default=None,
                    help="topics the node under test answers on (default with --node: its outputs)")
    ap.add_argument('--out', type=Path, help='keep params, logs and the captured outputs (bag/) here')
    ap.add_argument('--tolerance', type=float, default=None,
                    help=f'largest allowed difference (default 1e-9; {WALL_TOLERANCE:g} with --clock wall)')
    ap.add_argument('--clock', choices=('lockstep', 'wall'), default='lockstep',
                    help='wall: run the started nodes off the lockstep and play the bag in wall time at --rate')
    ap.add_argument('--timeout', type=float, default=30.0, help='wall seconds to wait for each answer')
    a = ap.parse_args(argv)
    fq = bagseries.fq
    try:
        sc, _ = bagseries.read_scenario(a.bag) if a.node or a.chain else (None, None)
    except bag.BagError as exc:
        print(f'tugdp replay: {exc}', file=sys.stderr)
        return 2
    started: tuple[str, ...] = ()
    inputs: tuple[str, ...] = ()
    outputs: tuple[str, ...] = ()
    if a.chain and sc is not None:
        started, inputs, outputs = chain(sc['sensors.output'])
    elif a.node:
        started, inputs, outputs = (a.node,), topics.NODES[a.node].reads, topics.NODES[a.node].publishes
    pub = [fq(t) for t in (a.topics or inputs)]
    await_ = [fq(t) for t in (a.await_ if a.await_ is not None else outputs)]
    if not pub:
        print('tugdp replay: nothing to publish: give --topics or --node', file=sys.stderr)
        return 2
    wall = a.clock == 'wall'
    if wall and (not started or a.lockstep):
        print('tugdp replay: --clock wall runs started nodes (--node or --chain) in wall time, not --lockstep',
              file=sys.stderr)
        return 2
    if wall and a.rate is None:
        a.rate = 1.0
    if wall and not a.rate > 0:
        print('tugdp replay: --clock wall plays the bag in wall time: --rate must be > 0', file=sys.stderr)
        return 2
    tolerance = a.tolerance if a.tolerance is not None else (WALL_TOLERANCE if wall else 1e-9)
    lockstep = a.lockstep or (bool(started) and a.rate is None)
    if lockstep and not await_:
        print('tugdp replay: --lockstep needs --await TOPIC (what the node under test publishes)', file=sys.stderr)
        return 2
    try:
        types, by_time, answers = load(a.bag, pub, await_)
    except bag.BagError as exc:
        print(f'tugdp replay: {exc}', file=sys.stderr)
        return 2
    out = a.out or Path(tempfile.mkdtemp(prefix='tugdp-replay-'))
    out.mkdir(parents=True, exist_ok=True)
    system = None
    rep = Replayer(types, pub, await_)
    try:
        if started and sc is not None:
            params = out / 'params.yaml'
            run_sc = sc.with_values(run__clock='wall') if wall else sc
            options = {n: {'real_time_factor': float(a.rate)} for n in started} if wall else {}
            launching.write_parameters(params, launching.parameters(run_sc, int(sc['run.seed']), options))
            system = launcher.System(out, params, dict(os.environ))
            system.start(started)
            rep.spin_until(lambda: set(started) <= rep.ready and rep.matched(), 60.0,
                           f'node {", ".join(started)} to match')
            if wall:  # a best-effort reader (a standard sensor's) keeps nothing sent before it has matched
                until = time.monotonic() + WALL_SETTLE_S  # the writer too: discovery is not symmetric in time
                while time.monotonic() < until:
                    rep.tool.spin_once(0.05)
        else:
            rep.spin_until(rep.matched, 60.0, 'subscribers of ' + ', '.join(pub))
        n = replay(rep, by_time, a.rate or 0.0, lockstep, await_, answers, a.timeout, first_answered=wall)
        if wall:  # a node may have skipped a step: its last answer, or the timeout, ends the wait
            last = max(answers, default=0)
            rep.spin_until(lambda: all(last in rep.got[t] for t in await_), a.timeout, 'the last answers')
        else:
            rep.spin_until(lambda: all(set(answers) <= set(rep.got[t]) for t in await_), a.timeout,
                           'the last answers')
        if a.out:
            w = bag.BagWriter(out / 'bag', [bag.Topic(t, types[t], bag.qos_profiles(topics.DEPTH)) for t in await_])
            for t in await_:
                for stamp, data in sorted(rep.got[t].items()):
                    w.write(t, data, stamp)
            w.close()
        print(f'tugdp replay: {n} steps of {", ".join(pub)} replayed', file=sys.stderr)
        if not started:
            return 0
        return check(a.bag, rep, await_, types, tolerance, WALL_ANSWERED if wall else 1.0)
    except ReplayError as exc:
        print(f'tugdp replay: {exc}', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return 130
    finally:
        rep.close()
        if system is not None:
            problems = system.stop(tuple(system.procs))
            for p in problems:
                print(f'tugdp replay: {p}', file=sys.stderr)
        if a.out is None:
            shutil.rmtree(out, ignore_errors=True)


def check(bag_dir: Path, rep: Replayer, await_: list[str], types: dict[str, str], tol: float,
          answered: float = 1.0) -> int:
    """Exit 0 if every awaited topic's outputs equal the recording within `tol`; with
    `answered` < 1 (off the lockstep) a node may leave some recorded steps unanswered (at most
    1 - answered of them), and only those it answered are compared."""
    from rclpy.serialization import deserialize_message

    from tugdp_ros.convert import message_class
    decode = bagseries.Decoder()
    ok = True
    for t in await_:
        cls = message_class(types[t])
        messages = list(bag.read(bag_dir, [t]))
        recorded = {m.log_time_ns: decode(m) for m in messages}
        captured = {s: deserialize_message(d, cls) for s, d in rep.got[t].items()}
        added = {f for m in messages[:1] for f in decode.added(m)}  # a bag from before a field: not compared
        share = sum(1 for stamp in recorded if stamp in captured) / max(len(recorded), 1)
        if answered < 1.0:
            recorded = {stamp: m for stamp, m in recorded.items() if stamp in captured}
        n, worst, problems = compare(recorded, captured, added)
        good = worst <= tol and not problems and share >= answered
        ok &= good
        what = 'equal' if good and worst == 0.0 else ('within tolerance' if good else 'DIFFERENT')
        print(f'{t}: {n} messages, max |difference| {worst:.3g} ({what})'
              + (f', {100.0 * share:.1f} % of the recorded steps answered' if answered < 1.0 else ''))
        for p in problems[:5]:
            print(f'  {p}')
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
