"""Between bags and time series: the in-process run written as the node system's bag, and any
bag read back into the series the metrics and plots use.

Both directions use the nodes' own message builders, so an in-process bag and a node bag of
the same seed hold the same messages, and a summary is a function of the bag alone.
"""
from __future__ import annotations

from collections.abc import Collection
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from rclpy.serialization import deserialize_message

from tugdp_core import build as core_build
from tugdp_core import graph as topics
from tugdp_core import scenario
from tugdp_core import scene as scene_core
from tugdp_msgs.msg import FleetEvent, NodeExit, RunOutcome
from tugdp_ros import cdr, codecs, control, convert, legacy
from tugdp_sim import bag
from tugdp_sim import convert as sim_convert
from tugdp_sim.closed_loop import SOURCES, Run
from tugdp_sim.signals import DTYPES, PER_TUG, SIGNALS, Signal

SCENARIO_ATTACHMENT = bag.SCENARIO_ATTACHMENT
# The in-process bag: no handshake, no node exits, no fleet events (no nodes); the outcome
DATA_TOPICS = [t for t in topics.RECORDED if t not in (topics.READY, topics.EXIT, topics.FLEET)]
SENSOR_TOPICS = topics.SENSOR_DRIVER_TOPICS  # sensors.output: navsatfix, at the sensors' rates


def data_topics(n: int) -> list[str]:
    """The topics of an in-process bag with a fleet of n (each tug's report)."""
    return list(topics.expand(tuple(DATA_TOPICS), n))


def fq(topic: str) -> str:
    return topic if topic.startswith('/') else '/' + topic


def bag_topics(names: list[str]) -> list[bag.Topic]:
    return [bag.Topic(fq(t), topics.type_of(t), bag.qos_profiles(topics.DEPTH)) for t in names]


def write_inprocess(run: Run, folder: Path, scenario_file: Path, wall_s: float) -> None:
    """The in-process run as the bag the node system records (no readiness topic): each step's
    stage outputs (Run.values) through the nodes' own codecs (tugdp_ros.codecs), the scene
    drawn from those very messages as the recorder draws it."""
    sc, values = run.scenario, run.values
    if values is None:
        raise ValueError('bagseries.write_inprocess: the run kept no stage outputs (closed_loop.simulate(keep=True))')
    h_ns = topics.period_ns(float(sc['run.control_period_s']))
    n_tugs = core_build.Fleet.from_values(sc).tugs().n
    scene = scene_core.from_values(sc)
    scene_msgs = sim_convert.SceneMessages(scene)
    mode = 'in-process-oracle' if run.oracle else 'in-process'
    w = bag.BagWriter(folder, bag_topics(data_topics(n_tugs)), custom_data=custom_data(sc, run.seed, mode),
                      attachments={SCENARIO_ATTACHMENT: scenario_file.read_bytes()},
                      flush_every_ns=core_build.Recording.from_values(sc).flush_steps() * h_ns,
                      clock_topic=fq(topics.CLOCK))
    order = [topics.SHIP_STATE, topics.REFERENCE, topics.MEASUREMENT, topics.OBSERVER_STATE,
             topics.WRENCH, topics.TUG_STATUS, topics.ALLOCATION_STATUS, topics.TUG_COMMAND, topics.CONSEQUENCE]
    reports = [topics.fleet_topic(topics.TUG_REPORT, i) for i in range(1, n_tugs + 1)]
    n = len(values[topics.SHIP_STATE]) - 1
    try:
        for k in range(n + 1):
            t = topics.stamp_ns(k, h_ns)
            msgs: list[tuple[str, Any]] = [(topics.CLOCK, codecs.clock_msg(t))]
            msgs += [(topic, codecs.codec(topic).encode(t, values[topic][k])) for topic in order]
            if scene.publishes(k):  # from the very messages the recorder draws it from
                by_topic = dict(msgs)
                msgs += scene_msgs.update(t, by_topic[topics.SHIP_STATE], by_topic[topics.OBSERVER_STATE],
                                          by_topic[topics.REFERENCE], by_topic[topics.TUG_STATUS],
                                          by_topic[topics.TUG_COMMAND])
            msgs += [(topic, codecs.report_msg(t, r)) for topic in reports if (r := values[topic][k]) is not None]
            msgs += [(topic, codecs.codec(topic).encode(t, x)) for topic in SENSOR_TOPICS
                     if topic in values and (x := values[topic][k]) is not None]  # at their own rates
            if k == n:
                status = values[topics.TUG_STATUS][k]
                lost = tuple(f'tug_{i + 1}' for i in range(n_tugs) if status.lost[i])
                msgs.append((topics.OUTCOME, control.outcome(t, n, n, 0, 0, wall_s, lost)))
            for topic, msg in msgs:
                w.write(fq(topic), cdr.serialize(msg), t)
    finally:
        w.close()


CONTROL = (topics.READY, topics.EXIT, topics.OUTCOME, topics.FLEET)  # not series: read by ControlPlane
CONTROL_FQ = frozenset(fq(t) for t in CONTROL)


class ControlPlane:
    """The control plane a bag holds: the plant's outcome, each node's exit counts by node,
    the fleet events in order (each {t_s, tug, event, detected_by, message})."""

    def __init__(self) -> None:
        self.outcome: RunOutcome | None = None
        self.exits: dict[str, NodeExit] = {}
        self.fleet: list[dict[str, Any]] = []

    def add(self, topic: str, msg: Any) -> None:
        if topic == legacy.DIAGNOSTICS:  # a bag from before the typed control plane
            for m in legacy.diagnostics(msg):
                self.add(fq(topics.FLEET if isinstance(m, FleetEvent) else
                            topics.OUTCOME if isinstance(m, RunOutcome) else topics.EXIT), m)
        elif topic == fq(topics.OUTCOME) and self.outcome is None:
            self.outcome = msg
        elif topic == fq(topics.EXIT):
            self.exits[msg.node] = msg
        elif topic == fq(topics.FLEET):
            event, detected_by = control.event_name(msg)
            self.fleet.append({'t_s': msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9,
                               'tug': f'tug_{msg.tug}', 'event': event, 'detected_by': detected_by,
                               'message': msg.text})


class Decoder:
    """Messages of a bag as today's classes. A type whose stored definition (the bag's MCAP
    schema) is today's is deserialised directly; an older one (the tugs' fixed [4] arrays
    before any number of tugs was allowed) is decoded with its own stored definition by the
    rosbags library and copied field by field into today's class."""

    def __init__(self) -> None:
        self._current: dict[str, str] = {}
        self._stores: dict[str, Any] = {}  # stored definition -> a rosbags type store holding it
        self._added: dict[str, tuple[str, ...]] = {}  # stored definition -> today's fields it lacks

    def added(self, m: bag.Message) -> tuple[str, ...]:
        """The fields of today's type that the message's stored definition lacks (added since,
        so decoded as their defaults): none for a message of today's definition."""
        if self.is_current(m):
            return ()
        if m.schema not in self._added:
            self(m)
        return self._added[m.schema]

    def is_current(self, m: bag.Message) -> bool:
        if m.type not in self._current:
            self._current[m.type] = bag.message_definition(m.type)
        return not m.schema or m.schema == self._current[m.type]

    def __call__(self, m: bag.Message) -> Any:
        cls = convert.message_class(m.type)
        if self.is_current(m):
            return deserialize_message(m.data, cls)
        try:
            old = self._store(m).deserialize_cdr(m.data, m.type)
        except Exception as exc:  # rosbags raises several types for bad data
            raise bag.BagError(f'{m.topic}: cannot decode {m.type} with the bag\'s own definition '
                               f'({type(exc).__name__}: {exc})') from None
        self._added.setdefault(m.schema, tuple(f for f in cls.get_fields_and_field_types() if not hasattr(old, f)))
        return _copy_into(old, cls)

    def current_bytes(self, m: bag.Message) -> bytes:
        """The message serialised as today's type (the recorded bytes when it already is)."""
        return m.data if self.is_current(m) else cdr.serialize(self(m))

    def _store(self, m: bag.Message) -> Any:
        if m.schema not in self._stores:
            from rosbags.typesys import Stores, get_types_from_msg, get_typestore
            store = get_typestore(Stores.EMPTY)
            name, types = m.type, {}
            for part in m.schema.split(bag.SEPARATOR):
                text = part.strip('\n')
                if text.startswith('MSG: '):
                    first, _, text = text.partition('\n')
                    name = first[len('MSG: '):].strip()
                types.update(get_types_from_msg(text, name if '/msg/' in name else name.replace('/', '/msg/')))
            store.register(types)
            self._stores[m.schema] = store
        return self._stores[m.schema]


def _copy_into(old: Any, cls: Any) -> Any:
    """A `cls` message with the fields of a rosbags-decoded message (nested messages copied
    the same way; arrays as lists). A field the recorded definition lacks (added since)
    keeps its default."""
    msg = cls()
    for name in cls.get_fields_and_field_types():
        if not hasattr(old, name):
            continue
        value = getattr(old, name)
        current = getattr(msg, name)
        if hasattr(current, 'get_fields_and_field_types'):
            value = _copy_into(value, type(current))
        elif isinstance(value, np.ndarray):
            value = value.tolist()
        elif isinstance(value, list) and value and hasattr(value[0], '__dataclass_fields__'):
            raise bag.BagError(f'{cls.__name__}.{name}: sequences of messages are not converted')
        setattr(msg, name, value)
    return msg


def custom_data(sc: scenario.Scenario, seed: int, mode: str) -> dict[str, str]:
    return {'tugdp.scenario': sc.name, 'tugdp.seed': str(seed), 'tugdp.mode': mode}


def read_scenario(bag_dir: Path) -> tuple[scenario.Scenario, dict[str, str]]:
    """The scenario stored in a bag, and its custom_data."""
    text = bag.attachment(bag_dir, SCENARIO_ATTACHMENT)
    path = Path(bag_dir) / SCENARIO_ATTACHMENT
    try:
        sc = scenario.load_text(text.decode(), path)
    except scenario.ScenarioError as exc:
        raise bag.BagError(f'{bag.mcap_file(bag_dir)}: stored scenario is invalid: {exc}') from None
    meta_file = Path(bag_dir) / 'metadata.yaml'
    custom: dict[str, str] = {}
    if meta_file.is_file():
        custom = dict((yaml.safe_load(meta_file.read_text()) or {}).get('rosbag2_bagfile_information', {})
                      .get('custom_data') or {})
    return sc, custom


def read_series(bag_dir: Path, only: Collection[str] | None = None,
                stride: int = 1) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Series indexed by step k (from each message's stamp), and per-topic counts, the control
    plane (the plant's outcome, each node's exit, the fleet events: a bag from before their
    types through tugdp_ros.legacy), the stored scenario and the custom_data, from one pass.

    `only` (graph topic names): decode only these, /clock, the control plane and ship/state; the series
    and counts then hold only theirs (a reader that needs a few topics of a long run).
    `stride`: decode only every stride-th step (k % stride == 0) and the last one; the series'
    rows are then those steps, at their times in `t`.

    The steps are those of the plant's /clock; per topic and step the first message counts.
    Anything else the bag holds (garbage a test injected: off-grid, far-future or repeated
    stamps) is counted but not part of the series. A step a topic has no message of is its
    signal's `missing` value; in a run off the lockstep (run.clock wall), where a stage that
    skipped a step left its last output standing, it is that output (a standard sensor's
    samples aside: they come at their own rate).
    """
    sc, custom = read_scenario(bag_dir)
    h_ns = topics.period_ns(float(sc['run.control_period_s']))
    rows: dict[str, dict[int, Any]] = {fq(t): {} for t in topics.TYPES if t not in topics.AT_SCENE_RATE}  # no signal
    counts: dict[str, int] = {}
    wanted = None if only is None else {fq(t) for t in (*only, topics.CLOCK, *CONTROL, topics.SHIP_STATE)} | {
        legacy.DIAGNOSTICS}
    messages = list(bag.read(bag_dir, None if wanted is None else sorted(wanted)))
    decode = Decoder()
    clock = fq(topics.CLOCK)
    steps = {m.log_time_ns // h_ns for m in messages if m.topic == clock and m.log_time_ns % h_ns == 0}
    if stride < 1:
        raise ValueError(f'read_series: stride must be >= 1, got {stride}')
    if stride > 1 and steps:
        last = max(steps)
        steps = {k for k in steps if k % stride == 0 or k == last}
    plane = ControlPlane()
    for m in messages:
        counts[m.topic] = counts.get(m.topic, 0) + 1
        if m.topic in CONTROL_FQ or m.topic == legacy.DIAGNOSTICS:
            plane.add(m.topic, decode(m))
            continue
        k, off = divmod(m.log_time_ns, h_ns)
        if m.topic in rows and not off and k in steps and k not in rows[m.topic]:
            rows[m.topic][k] = decode(m)
    states = rows[fq(topics.SHIP_STATE)]
    if not states:
        raise bag.BagError(f'{bag.mcap_file(bag_dir)}: no {fq(topics.SHIP_STATE)} messages')
    n = max(states) + 1
    ks = list(range(0, n, stride)) + ([n - 1] if (n - 1) % stride else [])  # the series' steps

    consequences: dict[int, Any] = {}  # by message id: its result, parsed once

    def value(name: str, sig: Signal, m: Any) -> Any:
        if sig.topic == topics.CONSEQUENCE:
            if id(m) not in consequences:
                consequences[id(m)] = codecs.consequence_of(m)
            return getattr(consequences[id(m)], SOURCES[name][1])
        if name == 'eta':  # the unwrapped heading, as the plant integrates it
            return [m.eta[0], m.eta[1], m.psi_unwrapped]
        if name == 'tau_c':
            return list(convert.wrench_of(m))
        v = getattr(m, sig.field)
        if sig.width == PER_TUG and len(v) != n_tugs:  # a bag from before the field: its default, empty
            width = sig.values(n_tugs)
            return [sig.missing] * width if width else sig.missing
        return list(v) if sig.width else v

    n_tugs = core_build.tugs(sc).n
    # Off the lockstep a stage that skipped a step (an input stale) left its last output standing
    # for its readers: so it stands in the series (a standard sensor's own-rate samples aside)
    hold = sc['run.clock'] == 'wall'
    s: dict[str, np.ndarray] = {'t': np.array(ks) * (h_ns * 1e-9)}
    for name, sig in SIGNALS.items():
        if sig.topic and (wanted is None or fq(sig.topic) in wanted):
            r = rows[fq(sig.topic)]
            width = sig.values(n_tugs)
            missing = [sig.missing] * width if width else sig.missing
            held = hold and sig.topic not in topics.SENSOR_DRIVER_TOPICS
            column: list[Any] = []
            standing: Any = missing
            for k in ks:
                if k in r:
                    standing = value(name, sig, r[k])
                    column.append(standing)
                else:
                    column.append(standing if held else missing)
            s[name] = np.array(column, dtype=DTYPES.get(name))
    return s, {'counts': counts, 'outcome': plane.outcome, 'exits': plane.exits, 'fleet_events': plane.fleet,
               'scenario': sc, 'custom_data': custom}


def write_series(series: dict[str, np.ndarray], out: Path) -> Path:
    """The series as NumPy's .npz (one array per signal, first axis step k) or as .csv (one
    row per step; a signal of width n is n columns, `name[i]`). ValueError for another suffix."""
    if out.suffix == '.npz':
        np.savez_compressed(out, **series)  # type: ignore[arg-type]  # (numpy's stub: ** may be allow_pickle)
        return out
    if out.suffix != '.csv':
        raise ValueError(f'{out}: write .npz or .csv')
    columns: list[tuple[str, np.ndarray]] = []
    for name, x in series.items():
        x = np.asarray(x)
        if x.ndim == 1:
            columns.append((name, x))
        else:
            columns += [(f'{name}[{i}]', x[:, i]) for i in range(x.shape[1])]
    table = np.column_stack([c.astype(float) for _, c in columns])
    np.savetxt(out, table, delimiter=',', header=','.join(n for n, _ in columns), comments='', fmt='%.17g')
    return out


def main(argv: list[str] | None = None) -> int:
    """`ros2 run tugdp_analysis series BAG --out FILE.npz|FILE.csv`: a bag as time series."""
    import argparse
    import sys
    ap = argparse.ArgumentParser(prog='series', description='A run\'s bag as the time series of every recorded '
                                 'signal (tugdp_sim.signals; first axis: step k, t in s), to .npz or .csv.')
    ap.add_argument('bag', type=Path, help='a bag folder (metadata.yaml and one .mcap) or an .mcap file')
    ap.add_argument('--out', type=Path, required=True, help='FILE.npz or FILE.csv')
    args = ap.parse_args(argv)
    try:
        series, info = read_series(args.bag)
        path = write_series(series, args.out)
    except (bag.BagError, ValueError, OSError) as exc:
        print(f'series: {exc}', file=sys.stderr)
        return 2
    print(f'series: {len(series)} signals over {len(series["t"])} steps of {info["scenario"].name} -> {path}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
