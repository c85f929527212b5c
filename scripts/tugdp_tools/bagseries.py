"""Between bags and time series: the in-process run written as the node system's bag, and any
bag read back into the series the metrics and plots use.

Both directions use the nodes' own message builders, so an in-process bag and a node bag of
the same seed hold the same messages, and a summary is a function of the bag alone.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import yaml
from rclpy.serialization import deserialize_message, serialize_message

from tugdp_allocation import convert as allocation_convert
from tugdp_allocation.allocator import Allocation
from tugdp_control import convert as control_convert
from tugdp_core import graph as topics
from tugdp_core import scenario
from tugdp_core import scene as scene_core
from tugdp_observer import convert as observer_convert
from tugdp_observer.passive_observer import Estimate
from tugdp_ros import convert
from tugdp_sim import bag, sensors
from tugdp_sim import build as sim_build
from tugdp_sim import convert as sim_convert
from tugdp_sim.closed_loop import Run
from tugdp_sim.signals import DTYPES, SIGNALS, Signal

SCENARIO_ATTACHMENT = 'scenario.yaml'
DATA_TOPICS = [t for t in topics.RECORDED if t != topics.READY]  # the in-process bag: no readiness


def fq(topic: str) -> str:
    return topic if topic.startswith('/') else '/' + topic


def bag_topics(names: list[str]) -> list[bag.Topic]:
    return [bag.Topic(fq(t), topics.TYPES[t], bag.qos_profiles(topics.DEPTH)) for t in names]


def write_inprocess(run: Run, folder: Path, scenario_file: Path, wall_s: float) -> None:
    """The in-process run as the bag the node system records (no readiness topic)."""
    sc, s = run.scenario, run.series
    h_ns = topics.period_ns(float(sc['run.control_period_s']))
    tug_status = sim_build.tug_status(sc)
    tugs = tug_status.tugs
    scene = scene_core.from_values(sc)
    scene_msgs = sim_convert.SceneMessages(scene)
    mode = 'in-process-oracle' if run.oracle else 'in-process'
    w = bag.BagWriter(folder, bag_topics(DATA_TOPICS), custom_data=custom_data(sc, run.seed, mode),
                      attachments={SCENARIO_ATTACHMENT: scenario_file.read_bytes()})
    n = s['t'].size - 1
    try:
        for k in range(n + 1):
            t = topics.stamp_ns(k, h_ns)
            x = np.concatenate([s['eta'][k], s['nu'][k], s['b'][k], s['xi'][k]])
            meas = sensors.Measurement(s['y'][k], bool(s['position_valid'][k]), bool(s['heading_valid'][k]))
            est = Estimate(s['eta_hat'][k], s['nu_hat'][k], s['b_hat'][k], s['xi_hat'][k])
            alloc = Allocation(f=s['f'][k], tau_achieved=s['tau_achieved'][k], residual=s['residual'][k],
                                           saturated_low=s['saturated_low'][k], saturated_high=s['saturated_high'][k],
                                           status=int(s['status'][k]), status_text=str(s['status_text'][k]),
                                           iterations=int(s['iterations'][k]))
            msgs: list[tuple[str, Any]] = [
                (topics.CLOCK, sim_convert.clock_msg(t)),
                (topics.SHIP_STATE, sim_convert.state_msg(t, x)),
                (topics.REFERENCE, control_convert.reference_msg(t, s['eta_d'][k], s['eta_d_dot'][k],
                                                               s['eta_d_ddot'][k])),
                (topics.MEASUREMENT, sim_convert.measurement_msg(t, meas)),
                (topics.OBSERVER_STATE, observer_convert.state_msg(t, est, s['innovation'][k],
                                                                bool(s['measurement_used'][k]),
                                                                bool(s['position_rejected'][k]),
                                                                int(s['rejected_total'][k]),
                                                                float(s['since_fix_s'][k]))),
                (topics.WRENCH, convert.wrench_msg(t, s['tau_c'][k])),
                (topics.TUG_STATUS, sim_convert.tug_status_msg(t, s['available'][k],
                                                               tug_status.f_max(s['available'][k]),
                                                               s['force_delivered'][k], tugs.B)),
                (topics.ALLOCATION_STATUS, allocation_convert.status_msg(t, s['tau_c'][k], alloc, s['available'][k],
                                                                     s['unreachable'][k])),
                (topics.TUG_COMMAND, allocation_convert.command_msg(t, tugs, s['f'][k], s['available'][k])),
                (topics.CONSEQUENCE, allocation_convert.consequence_msg(t, allocation_convert.consequence_result(
                    s['consequence_level'][k], s['consequence_margin'][k], s['consequence_intact_margin'][k],
                    s['consequence_loss_margin'][k], s['consequence_load'][k]))),
            ]
            if scene.publishes(k):  # from the very messages the recorder draws it from
                by_topic = dict(msgs)
                msgs += scene_msgs.update(t, by_topic[topics.SHIP_STATE], by_topic[topics.OBSERVER_STATE],
                                          by_topic[topics.REFERENCE], by_topic[topics.TUG_STATUS],
                                          by_topic[topics.TUG_COMMAND])
            if k == n:
                msgs.append((topics.DIAGNOSTICS, sim_convert.diagnostics_msg(t, n, n, 0, 0, wall_s)))
            for topic, msg in msgs:
                w.write(fq(topic), serialize_message(msg), t)
    finally:
        w.close()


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


def read_series(bag_dir: Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Series indexed by step k (from each message's stamp), and per-topic counts, diagnostics
    by status name, the stored scenario and the custom_data, from one pass over the bag.

    The steps are those of the plant's /clock; per topic and step the first message counts.
    Anything else the bag holds (garbage a test injected: off-grid, far-future or repeated
    stamps) is counted but not part of the series.
    """
    sc, custom = read_scenario(bag_dir)
    h_ns = topics.period_ns(float(sc['run.control_period_s']))
    classes = {fq(t): convert.message_class(ty) for t, ty in topics.TYPES.items()}
    rows: dict[str, dict[int, Any]] = {fq(t): {} for t in topics.TYPES if t not in topics.AT_SCENE_RATE}  # no signal
    counts: dict[str, int] = {}
    messages = list(bag.read(bag_dir))
    clock, diagnostics = fq(topics.CLOCK), fq(topics.DIAGNOSTICS)
    steps = {m.log_time_ns // h_ns for m in messages if m.topic == clock and m.log_time_ns % h_ns == 0}
    diag: dict[str, dict[str, str]] = {}  # status name (tugdp/<node>) -> its values
    for m in messages:
        counts[m.topic] = counts.get(m.topic, 0) + 1
        if m.topic == diagnostics:
            for st in deserialize_message(m.data, classes[m.topic]).status:
                diag.setdefault(st.name, {}).update({kv.key: kv.value for kv in st.values})
        k, off = divmod(m.log_time_ns, h_ns)
        if (m.topic in rows and m.topic not in (fq(topics.READY), diagnostics) and not off
                and k in steps and k not in rows[m.topic]):
            rows[m.topic][k] = deserialize_message(m.data, classes[m.topic])
    states = rows[fq(topics.SHIP_STATE)]
    if not states:
        raise bag.BagError(f'{bag.mcap_file(bag_dir)}: no {fq(topics.SHIP_STATE)} messages')
    n = max(states) + 1

    consequences: dict[int, dict[str, Any]] = {}  # by message id: its signals, parsed once

    def value(name: str, sig: Signal, m: Any) -> Any:
        if sig.topic == topics.CONSEQUENCE:
            if id(m) not in consequences:
                consequences[id(m)] = allocation_convert.consequence_of(m)
            return consequences[id(m)][name]
        if name == 'eta':  # the unwrapped heading, as the plant integrates it
            return [m.eta[0], m.eta[1], m.psi_unwrapped]
        if name == 'tau_c':
            return list(convert.wrench_of(m))
        v = getattr(m, sig.field)
        return list(v) if sig.width else v

    s: dict[str, np.ndarray] = {'t': np.arange(n) * (h_ns * 1e-9)}
    for name, sig in SIGNALS.items():
        if sig.topic:
            r = rows[fq(sig.topic)]
            missing = [sig.missing] * sig.width if sig.width else sig.missing
            s[name] = np.array([value(name, sig, r[k]) if k in r else missing for k in range(n)],
                               dtype=DTYPES.get(name))
    return s, {'counts': counts, 'diagnostics': diag, 'scenario': sc, 'custom_data': custom}
