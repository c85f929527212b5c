"""The bench's JSON as text: the generated blocks of docs/performance.md and docs/usage.md, and the
table `scripts/tugdp bench` prints. Nothing here measures.

Every figure of those documents' performance claims sits between `<!-- bench:NAME -->` and
`<!-- /bench:NAME -->` and is rendered here from one bench JSON (docs/data/bench.json: a full
`scripts/tugdp bench --doc` run); tests/test_bench.py renders every block again and compares,
so a hand-edited figure fails. A claim that depends on a figure (met, within the spread, the
faster one) is a condition on the JSON here, not a word in the document.

    python -m tugdp_dev.bench_doc [--json FILE] [--check]

rewrites the blocks of both documents from FILE (default docs/data/bench.json) without
measuring anything (`scripts/tugdp bench --doc --render-only` does the same); --check writes
nothing and exits 1 if a document differs from its rendering.
"""
from __future__ import annotations

import argparse
import itertools
import json
import re
import statistics
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from tugdp_dev import checkout, steptrace

ROOT = checkout.ROOT
DOC = ROOT / 'docs' / 'performance.md'
USAGE = ROOT / 'docs' / 'usage.md'
DOC_JSON = ROOT / 'docs' / 'data' / 'bench.json'

Bench = dict[str, Any]


class DocError(ValueError):
    pass


ROWS = (  # (key, format, what it is): the printed table and the doc's main table
    ('floor_ms_per_round', '.3f', ('ms per round of the ring: {floor_hops} rclpy processes, {floor_message} '
                                   '({floor_message_bytes} B) taken typed; median, best of {repeats} rings')),
    ('floor_raw_ms_per_round', '.3f', 'the same ring forwarding raw bytes'),
    ('floor_with_sink_ms_per_round', '.3f', 'the typed ring plus a sink on every ring topic (as the recorder)'),
    ('graph_floor_ms_per_step', '.3f', ('the graph alone: {graph_processes} rclpy processes carrying '
                                        '{graph_topics} topics a step to {graph_readers} readers with the nodes\' '
                                        'joins, nothing computed')),
    ('graph_floor_over_floor', '.2f', 'graph_floor_ms_per_step / floor_ms_per_round'),
    ('lockstep_ms_per_step', '.3f', ('node system, {scenario}, {steps} steps of {control_period_s} s; '
                                     'best of {repeats} untraced runs')),
    ('lockstep_real_time_factor', '.1f', 'sim time / wall time of the node system'),
    ('lockstep_over_floor', '.2f', 'lockstep_ms_per_step / floor_ms_per_round'),
    ('floor_mean_ms_per_round', '.3f', ('the mean round of the same ring (its slow rounds counted, as a '
                                        'step\'s mean is)')),
    ('lockstep_over_floor_mean', '.2f', ('lockstep_ms_per_step / floor_mean_ms_per_round: mean over mean '
                                         '(the target is on lockstep_over_floor)')),
    ('lockstep_over_graph_floor', '.2f', 'lockstep_ms_per_step / graph_floor_ms_per_step'),
    ('lockstep_cpu_ms_per_step', '.3f', 'CPU time a step of all the node processes together (every thread)'),
    ('lockstep_cpu_bound_over_floor', '.2f', ('the least lockstep_over_floor that CPU time allows: '
                                              'lockstep_cpu_ms_per_step / {machine[cpus]} cores / floor_ms_per_round')),
    ('composed_floor_ms_per_round', '.3f', 'the same ring as {floor_hops} nodes of ONE process on one executor'),
    ('composed_ms_per_step', '.3f', ('node system composed (one process, one executor), same scenario; '
                                     'best of {repeats} untraced runs')),
    ('composed_real_time_factor', '.1f', 'sim time / wall time of the composed node system'),
    ('composed_over_floor', '.2f', 'composed_ms_per_step / composed_floor_ms_per_round'),
    ('composed_graph_floor_ms_per_step', '.3f', ('the graph alone (as graph_floor) as ONE process on one executor; '
                                                 'best of {repeats}')),
    ('composed_over_graph_floor', '.2f', 'composed_ms_per_step / composed_graph_floor_ms_per_step'),
    ('composed_bound_real_time_factor', '.1f', ('the most a composed run could reach: h / (composed graph floor + '
                                                'in-process step), the nodes\' glue costing nothing')),
    ('composed_glue_ms_per_step', '.3f', ('what the composed run spends beyond that bound: the nodes\' Python glue '
                                          '(messages, admission, bag writing)')),
    ('composed_raw_graph_floor_ms_per_step', '.3f', ('the composed graph alone taking and publishing CDR bytes: '
                                                     'rclpy and Fast DDS with no message conversion')),
    ('composed_raw_bound_real_time_factor', '.1f', 'h / (composed raw graph floor + in-process step)'),
    ('composed_bag_differences', 'd', 'differences of the composed bag from the lockstep\'s (compare_bags, 1e-9)'),
    ('hosts_ms_per_step', '.3f', ('the same scenario on --layout hosts: ship, bridge and shore in three network '
                                  'namespaces, UDP between them (one run, untraced)')),
    ('hosts_real_time_factor', '.1f', 'sim time / wall time on hosts'),
    ('hosts_bag_differences', 'd', 'differences of the hosts bag from the lockstep\'s (compare_bags, 1e-9)'),
    ('scene_slowdown', '.3f', ('lockstep with the scene at {scene[rate_hz]:g} Hz over the lockstep with none, best '
                               'of {scene[pairs]} alternating {scene[sim_s]:g} s runs of each')),
    ('flush_slowdown', '.3f', ('lockstep with the recorder flushing every {flush[period_s]:g} s of sim time over '
                               'flushing once, best of {flush[pairs]} alternating {flush[sim_s]:g} s runs of each')),
    ('flush_recorder_cpu_ratio', '.3f', "the recorder's own CPU per step flushing every {flush[period_s]:g} s over "
                                         'flushing once, median of the same runs (what the flushes cost it)'),
    ('death_exit_max_s', '.3f', ('wall s from kill -9 of the {death[node]} to the exit of scripts/tugdp run '
                                 '(processes), the longest of {death[runs]} runs')),
    ('inprocess_us_per_step', '.1f', ('the in-process closed loop, same scenario, construction included (best of '
                                      '{inprocess[runs]}; median {inprocess[median_us_per_step]:.1f})')),
    ('inprocess_real_time_factor', '.0f', 'sim time / wall time in-process'),
    ('alloc_median_us', '.1f', 'Allocator.allocate (OSQP) on the recorded demands, median'),
    ('alloc_p99_us', '.1f', '... 99th percentile'),
    ('alloc_lsq_median_us', '.1f', 'scipy.optimize.lsq_linear (bvls) on the same demands, median'),
    ('alloc_max_cost_gap', '.1e', 'largest relative difference of the QP cost J at the two solutions'),
)

TARGETS = {  # what the bench is judged on: key -> (comparison, bound)
    'composed_real_time_factor': ('>=', 100.0), 'lockstep_over_floor': ('<=', 3.0), 'death_exit_max_s': ('<=', 2.0),
    'inprocess_real_time_factor': ('>=', 500.0), 'alloc_median_us': ('<=', 50.0), 'alloc_max_cost_gap': ('<=', 1e-4),
    'scene_slowdown': ('<=', 1.10),
}
EXECUTORS = {'events': 'EventsExecutor', 'single': 'SingleThreadedExecutor'}


# ---- small pieces ---------------------------------------------------------------------------

def met(key: str, value: float) -> bool:
    op, bound = TARGETS[key]
    return value >= bound if op == '>=' else value <= bound


def target(key: str) -> str:
    """`<= 3`, `>= 100`: the target of `key` as the tables write it."""
    op, bound = TARGETS[key]
    return f'{op} {bound:g}'


def verdict(ok: bool) -> str:
    return 'met' if ok else '**not met**'


def listing(values: list[float], fmt: str = '.3f') -> str:
    """'1, 2 and 3'."""
    items = [format(v, fmt) for v in values]
    return items[0] if len(items) == 1 else f'{", ".join(items[:-1])} and {items[-1]}'


def apart(values: list[float]) -> float:
    """How far apart values are: the largest over the smallest, less 1, in per cent."""
    return 100.0 * (max(values) / min(values) - 1.0)


def block(text: str) -> str:
    """A block on lines of its own between its markers (an inline one has no newlines)."""
    return f'\n{text}\n'


def walls_s(run: Bench) -> list[float]:
    """Wall seconds of each untraced run of a best_of lockstep (ms per step x steps)."""
    return [1e-3 * ms * run['steps'] for ms in run['runs_ms_per_step']]


def events_at(tl: Bench) -> dict[tuple[str, str, str], float]:
    return {(e['node'], e['event'], e['topic']): e['t_us'] for e in tl['events']}


def chain(r: Bench) -> tuple[list[str], list[str]]:
    """The lockstep chain's nodes and topics from the JSON: its topics are those of
    chain_message_bytes, in order; each node the one publishing a topic in the timeline."""
    topics = ['/' + t for t in r['chain_message_bytes']]
    publisher = {e['topic']: e['node'] for e in r['lockstep']['timeline']['events'] if e['event'] == 'publish'}
    return [publisher[t] for t in topics], topics


def chain_costs(r: Bench) -> tuple[list[float], list[float]]:
    """Along the lockstep timeline's chain: each hop's publish -> next node's received (us), and
    each node after the first its received -> publish."""
    nodes, topics = chain(r)
    at = events_at(r['lockstep']['timeline'])
    n = len(nodes)
    hops = [at[(nodes[(i + 1) % n], 'received', topics[i])] - at[(nodes[i], 'publish', topics[i])] for i in range(n)]
    dwell = [at[(nodes[i], 'publish', topics[i])] - at[(nodes[i], 'received', topics[i - 1])] for i in range(1, n)]
    return hops, dwell


def publish_costs(tl: Bench) -> list[tuple[str, str, float]]:
    """Every publish of a timeline, publish -> published: (node, topic, us)."""
    at = events_at(tl)
    return [(node, topic, at[(node, 'published', topic)] - t) for (node, event, topic), t in at.items()
            if event == 'publish' and (node, 'published', topic) in at]


def composed_step(tl: Bench) -> tuple[list[float], list[tuple[str, float]]]:
    """One thread's step: each delivery within the step (a received, from the event before it)
    and each node's callback, from its last input to its first publish (the node starting the
    step: from its last input to the step's end), in the order they run."""
    events, start = tl['events'], tl['events'][0]
    deliveries = [e['t_us'] - before['t_us'] for before, e in itertools.pairwise(events)
                  if e['event'] == 'received' and e['t_us'] < tl['step_us']]
    callbacks = []
    for node in dict.fromkeys(e['node'] for e in events if e['event'] == 'publish' and e is not start):
        first = min(e['t_us'] for e in events if e['node'] == node and e['event'] == 'publish' and e is not start)
        inputs = [e['t_us'] for e in events if e['node'] == node and e['event'] == 'received' and e['t_us'] < first]
        if inputs:
            callbacks.append((node, first - max(inputs)))
    last_input = max(e['t_us'] for e in events if e['node'] == start['node'] and e['event'] == 'received')
    callbacks.append((start['node'], tl['step_us'] - last_input))
    return deliveries, callbacks


# ---- docs/performance.md ----------------------------------------------------------------------

def tables(r: Bench) -> str:
    """The main tables: every key with its target, the executors, the scaling, CPU, timelines."""
    fields = dict(r, steps=r['lockstep']['steps'])
    lines = [(f'Measured by `scripts/tugdp bench --doc` on {r["machine"]["cpus"]} CPUs ({r["machine"]["platform"]}, '
              f'Python {r["machine"]["python"]}), executor `{r["executor"]}`; every figure from the same run '
              '([docs/data/bench.json](data/bench.json)).'), '',
             '| key | value | target | what |', '|---|---:|---|---|']
    for key, fmt, what in (row for row in ROWS if row[0] in r):  # hosts, death: absent where not measured
        mark = f'{target(key)}: {"met" if met(key, r[key]) else "**not met**"}' if key in TARGETS else ''
        lines.append(f'| `{key}` | {format(r[key], fmt)} | {mark} | {what.format(**fields)} |')
    if 'executors' in r:
        lines += ['', f'Executors, same run (ring of the floor; node system on a {r["executors_sim_s"]:g} s run):', '',
                  '| executor | floor ms/round | lockstep ms/step | x real time |', '|---|---:|---:|---:|']
        lines += [f'| `{name}` | {e["floor_ms_per_round"]:.3f} | {e["lockstep_ms_per_step"]:.3f} | '
                  f'{e["lockstep_real_time_factor"]:.1f} |' for name, e in r['executors'].items()]
    if 'scaling' in r:
        lines += ['', 'Cost per step against the control rate (fixed sim time) and the run length (fixed rate):', '',
                  '| control Hz | sim s | steps | lockstep ms/step | x real time | in-process us/step |',
                  '|---:|---:|---:|---:|---:|---:|']
        lines += [f'| {s["control_hz"]:g} | {s["sim_s"]:g} | {s["steps"]} | {s["lockstep_ms_per_step"]:.3f} | '
                  f'{s["lockstep_real_time_factor"]:.1f} | {s["inprocess_us_per_step"]:.1f} |'
                  for s in r['scaling']['rows']]
    lines += ['', 'CPU time per step of each process (ms, every thread, from readiness to exit), same run:', '']
    lines += cpu_table(r)
    tl = r['lockstep']['timeline']
    lines += ['', (f'One lockstep step (median over the run, {tl["step_us"]:.0f} us), from the plant publishing '
                   'ship/state:'), '', '| t (us) | node | event | topic |', '|---:|---|---|---|']
    lines += [f'| {e["t_us"]:.0f} | {e["node"]} | {e["event"]} | `{e["topic"]}` |' for e in tl['events']]
    if 'timeline' in r.get('composed', {}):
        tc, cpu = r['composed']['timeline'], r['composed']['process_cpu_ms_per_step']
        lines += ['', (f'One composed step (one process, {cpu:.3f} ms of CPU a step '
                       f'untraced; median traced step {tc["step_us"]:.0f} us), from the plant publishing ship/state: '
                       'every gap is a node computing or rclpy handing a message over in the same thread:'), '',
                  '| t (us) | node | event | topic |', '|---:|---|---|---|']
        lines += [f'| {e["t_us"]:.0f} | {e["node"]} | {e["event"]} | `{e["topic"]}` |' for e in tc['events']]
    return block('\n'.join(lines))


def cpu_table(r: Bench) -> list[str]:
    """Markdown rows: CPU ms per step of each process, graph floor against lockstep, and the
    cores the processes kept busy on average (CPU time / wall time)."""
    g, n = r['graph_floor']['cpu_ms_per_step'], r['lockstep']['cpu_ms_per_step']
    rows = ['| process | graph floor | lockstep |', '|---|---:|---:|']
    rows += [f'| {name} | {g[name]:.3f} | {n[name]:.3f} |' for name in n]
    rows.append(f'| all | {sum(g.values()):.3f} | {sum(n.values()):.3f} |')
    rows.append(f'| cores busy (all / wall per step) | {graph_cores(r):.2f} | '
                f'{sum(n.values()) / r["lockstep_ms_per_step"]:.2f} |')
    return rows


def graph_cores(r: Bench) -> float:
    return float(sum(r['graph_floor']['cpu_ms_per_step'].values()) / r['graph_floor_ms_per_step'])


def spread(r: Bench) -> str:
    runs = r['lockstep']['runs_ms_per_step']
    return (f'the {len(runs)} untraced {r["lockstep"]["sim_s"]:g} s lockstep runs of the doc\'s bench took '
            f'{listing(runs)} ms a step, {apart(runs):.0f} % apart')


def allocation(r: Bench) -> str:
    ok = met('alloc_median_us', r['alloc_median_us']) and met('alloc_max_cost_gap', r['alloc_max_cost_gap'])
    gap, ratio = r['alloc_max_cost_gap'], r['alloc_lsq_median_us'] / r['alloc_median_us']
    agrees = 'agrees with lsq_linear to rounding' if gap <= 1e-12 else f'is within {gap:.1e} of lsq_linear\'s cost'
    speed = (f'is {ratio:.1f} times faster' if ratio >= 1.0 else f'takes {1.0 / ratio:.1f} times as long')
    return (f'(median {target("alloc_median_us")} us, cost gap {target("alloc_max_cost_gap")}): {verdict(ok)}, '
            f'{r["alloc_median_us"]:.1f} us and {gap:.1e}; the allocator {agrees} and {speed} '
            f'({r["alloc_lsq_median_us"]:.1f} us a call)')


def inprocess(r: Bench) -> str:
    ip = r['inprocess']
    return (f'({target("inprocess_real_time_factor")} x real time): '
            f'{verdict(met("inprocess_real_time_factor", r["inprocess_real_time_factor"]))}, '
            f'{r["inprocess_real_time_factor"]:.0f} x ({r["inprocess_us_per_step"]:.1f} us a step), the best of '
            f'{ip["runs"]} runs of {listing(ip["runs_s"])} s, {apart(ip["runs_s"]):.0f} % apart')


def composed(r: Bench) -> str:
    c, key = r['composed'], 'composed_real_time_factor'
    h_ms, goal = 1e3 * r['control_period_s'], TARGETS[key][1]
    cores_ms = 1e-3 * r['inprocess_us_per_step']
    budget = h_ms / goal - r['composed_graph_floor_ms_per_step'] - cores_ms  # the glue the target allows
    raw_left = h_ms / goal - r['composed_raw_graph_floor_ms_per_step'] - cores_ms
    glue = r['composed_glue_ms_per_step']
    head = (f'(`--layout composed`, {target(key)} x real time): '
            f'**{"met" if met(key, r[key]) else "not met"}: {r[key]:.1f} x real time**, '
            f'{r["composed_ms_per_step"]:.3f} ms a step (the best of {len(c["runs_ms_per_step"])} untraced runs: '
            f'{listing(c["runs_ms_per_step"])} ms); ')
    head += ('its bag equals the lockstep\'s message for message (`composed_bag_differences` 0).'
             if r['composed_bag_differences'] == 0 else
             f'its bag differs from the lockstep\'s (`composed_bag_differences` {r["composed_bag_differences"]}).')
    floor = r['composed_graph_floor']
    leaves = (f'that leaves the nodes\' Python glue {budget:.3f} ms a step if the run is to reach {goal:g} x'
              if budget > 0 else
              f'that leaves the nodes\' Python glue nothing: even without it no run reaches {goal:g} x')
    needs = (f'the target needs {100.0 * (glue - budget) / glue:.0f} % of it gone' if glue > max(budget, 0.0)
             else 'within what the target leaves')
    raw = (f'which would leave {raw_left:.3f} ms for the rest' if raw_left > 0 else 'which would leave nothing')
    lines = [head + ' The floors say what is possible, all measured in this bench:',
             (f'  - the composed graph floor (the graph\'s {r["graph_processes"]} nodes in one process, typed '
              f'messages, nothing computed) is {r["composed_graph_floor_ms_per_step"]:.3f} ms a step (best of '
              f'{listing(floor["runs_ms_per_step"])}); with the in-process step for the cores ({cores_ms:.3f} ms) '
              f'{leaves} (`composed_bound_real_time_factor` {r["composed_bound_real_time_factor"]:.1f} x: the most '
              'with no glue at all);'),
             f'  - the nodes spend {glue:.3f} ms a step beyond that bound (`composed_glue_ms_per_step`): {needs};',
             (f'  - taking and publishing CDR bytes with no conversion, the same graph costs '
              f'{r["composed_raw_graph_floor_ms_per_step"]:.3f} ms a step (`composed_raw_bound_real_time_factor` '
              f'{r["composed_raw_bound_real_time_factor"]:.1f} x), {raw}.')]
    return '\n'.join(lines)


def composed_where(r: Bench) -> str:
    tl = r['composed']['timeline']
    pubs = [us for _, _, us in publish_costs(tl)]
    deliveries, callbacks = composed_step(tl)
    start = tl['events'][0]['node']
    calls = ', '.join(f'{node} {us:.0f}' for node, us in callbacks if node != start)
    plant = next(us for node, us in callbacks if node == start)
    return (f'(the composed timeline above, traced, median step {tl["step_us"]:.0f} us): '
            f'{len(pubs)} publishes of {min(pubs):.0f} to {max(pubs):.0f} us each (building the C message, '
            f'serialising, handing it to every reader\'s queue), {len(deliveries)} deliveries within the step of '
            f'{min(deliveries):.0f} to {max(deliveries):.0f} us after the event before them (the executor, the take, '
            'the deserialisation into Python message objects, admission), and the callbacks, from a node\'s last '
            f'input to its first publish: {calls} us, and the {start} from the command to the next step '
            f'{plant:.0f} us, each its core plus building its messages.')


def processes(r: Bench) -> str:
    key, bound = 'lockstep_over_floor', TARGETS['lockstep_over_floor'][1]
    ok, node, ring = met(key, r[key]), r['lockstep'], r['floor']['typed']
    ex = r['executors'][r['executor']]
    ex_ratio = ex['lockstep_ms_per_step'] / ex['floor_ms_per_round']
    text = (f'(`{key}` {target(key)}): **{"met" if ok else "not met"}: {r[key]:.2f}** '
            f'({r["lockstep_ms_per_step"]:.3f} ms a step, {r["lockstep_real_time_factor"]:.1f} x real time, best of '
            f'{listing(node["runs_ms_per_step"])}; the ring {r["floor_ms_per_round"]:.3f} ms, best of '
            f'{listing(ring["runs_ms_per_round"])}). The same bench\'s {r["executors_sim_s"]:g} s run on the same '
            f'executor (the executor table) gave {ex["lockstep_ms_per_step"]:.3f} ms on a '
            f'{ex["floor_ms_per_round"]:.3f} ms ring, {ex_ratio:.2f}')
    text += (': the target sits inside this VM\'s run-to-run spread. ' if met(key, ex_ratio) != ok else '. ')
    mean_ok = met(key, r['lockstep_over_floor_mean'])
    text += ('The ratio as the target defines it sets a mean (the lockstep\'s wall time over its steps, slow steps '
             'included) against a median (the ring\'s); against the same ring\'s mean round '
             f'({r["floor_mean_ms_per_round"]:.3f} ms) the lockstep is {r["lockstep_over_floor_mean"]:.2f} x '
             '(`lockstep_over_floor_mean`). ')
    text += ('The target is judged on the defined ratio: met. ' if ok else
             'The target is judged on the defined ratio, so it stays not met. ' if mean_ok else
             'Neither ratio meets the target. ')
    left, took = bound - r['graph_floor_over_floor'], r[key] - r['graph_floor_over_floor']
    text += (f'The graph floor alone is {r["graph_floor_over_floor"]:.2f} x the ring floor ({r["graph_processes"]} '
             f'processes, {r["graph_topics"]} topics to {r["graph_readers"]} readers), ')
    text += (f'so the nodes\' own work had {left:.2f} ring floors left and took {took:.2f}' if left > 0 else
             'more than the target allows before the nodes do anything')
    cpus, cpu = r['machine']['cpus'], r['lockstep_cpu_ms_per_step']
    text += (f' (the lockstep is {r["lockstep_over_graph_floor"]:.2f} x its graph floor). CPU time bounds it from '
             f'below: the processes use {cpu:.3f} ms of CPU a step, which on {cpus} cores is at least '
             f'{cpu / cpus:.3f} ms of wall time, {r["lockstep_cpu_bound_over_floor"]:.2f} ring floors '
             '(`lockstep_cpu_bound_over_floor`); the skeleton\'s processes already use '
             f'{sum(r["graph_floor"]["cpu_ms_per_step"].values()):.3f} ms of it with nothing computed.')
    return text


def alone(part: dict[str, Any], option: str) -> str:
    """' (measured by itself ...)' for a part that `bench --OPTION --doc` re-measured after the rest."""
    when = part.get('measured_alone')
    return f' (measured by itself on {when} with `bench {option} --doc`, after the rest of this bench)' if when else ''


def scene(r: Bench) -> str:
    s, key = r['scene'], 'scene_slowdown'
    margin = 100.0 * (TARGETS[key][1] - 1.0)
    same = max(apart(s['with_ms_per_step']), apart(s['without_ms_per_step']))
    text = (f'(a run with the scene at most {margin:.0f} % slower than without, `{key}` {target(key)}): '
            f'{verdict(met(key, r[key]))}, `{key}` {r[key]:.3f} in this bench (processes, best of {s["pairs"]} runs '
            f'of {s["sim_s"]:g} s each: with {min(s["with_ms_per_step"]):.3f}, without '
            f'{min(s["without_ms_per_step"]):.3f} ms a step)')
    if r[key] < 1.0:
        text += ': the runs with the scene were the faster ones'
    text += (f'; runs of the same kind spread by up to {same:.0f} %, so {s["pairs"]} pairs do not resolve '
             f'{margin:.0f} %.' if same > margin else
             f'; runs of the same kind spread by at most {same:.0f} %, within the {margin:.0f} %.')
    every = 1.0 / (s['rate_hz'] * r['control_period_s'])
    return text + f' The scene is drawn once every {every:g} steps ({s["rate_hz"]:g} Hz of sim time)' \
        + alone(s, '--scene-only') + '.'


def death(r: Bench) -> str:
    key = 'death_exit_max_s'
    head = f'(within {TARGETS[key][1]:g} s, `{key}` {target(key)}): '
    if 'death' not in r:
        return head + ('not in this bench\'s JSON: its run predates the measurement (`bench --death-only` measures '
                       'it alone; the next `--doc` run has it). The suite\'s fault test checks only that the '
                       'launcher does not hang: the target is a benchmark figure.')
    d = r['death']
    return head + (f'{verdict(met(key, r[key]))}, {r[key]:.3f} s, the longest of {d["runs"]} runs '
                   f'({listing(d["runs_s"])} s){alone(d, "--death-only")}. The suite\'s fault test checks only '
                   'that the launcher does not hang: the target is a benchmark figure.')


def hosts(r: Bench) -> str:
    head = '(`--layout hosts`): '
    if 'hosts_ms_per_step' not in r:
        return head + f'not run in this bench: {r["hosts"]["skipped"]}.'
    same = ('its bag equals the lockstep\'s message for message (`hosts_bag_differences` 0)'
            if r['hosts_bag_differences'] == 0 else
            f'its bag differs from the lockstep\'s (`hosts_bag_differences` {r["hosts_bag_differences"]})')
    runs = r['lockstep']['runs_ms_per_step']
    return head + (f'the {r["hosts"]["sim_s"]:g} s {r["scenario"]} run on three network namespaces took '
                   f'{r["hosts_ms_per_step"]:.3f} ms a step, {r["hosts_real_time_factor"]:.1f} x real time (one '
                   f'untraced run, against the processes\' {min(runs):.3f} to {max(runs):.3f} ms in the same '
                   f'bench), and {same}.')


def layers(r: Bench) -> str:
    more_topics, more_processes = r['graph_topics'] - r['floor_hops'], r['graph_processes'] - r['floor_hops']
    return block('\n'.join([
        '| layer | ms a step | what it adds |', '|---|---:|---|',
        f'| ring floor | {r["floor_ms_per_round"]:.3f} | {r["floor_hops"]} hops of one message, the chain alone |',
        (f'| graph floor | {r["graph_floor_ms_per_step"]:.3f} | the rest of the graph\'s traffic: {more_topics} more '
         'topics (the other per-step topics and the scene\'s), /clock to every sim-time node, the recorder on every '
         f'topic, {more_processes} more processes |'),
        (f'| lockstep | {r["lockstep_ms_per_step"]:.3f} | what the nodes do: the maths, validation of every message, '
         'building the messages, writing the bag |')]))


def graph_share(r: Bench) -> str:
    graph, nodes = r['graph_floor_ms_per_step'], r['lockstep_ms_per_step'] - r['graph_floor_ms_per_step']
    larger = 'The graph\'s traffic is the larger share' if graph >= nodes else 'The nodes\' work is the larger share'
    node, topic, us = max(publish_costs(r['lockstep']['timeline']), key=lambda p: p[2])
    cores, cpus = graph_cores(r), r['machine']['cpus']
    full = ': the cores are nearly full before anything is computed' if cores >= 0.75 * cpus else ''
    return block(
        f'**{larger}** (the graph floor {graph:.3f} of the lockstep\'s {r["lockstep_ms_per_step"]:.3f} ms a step, the '
        f'nodes {nodes:.3f}). The graph carries {r["graph_topics"]} topics to {r["graph_readers"]} readers (the ring: '
        f'{r["floor_hops"]} to {r["floor_hops"]}). A publish costs wall time per reader (an earlier session\'s probe '
        'of `publish()` with idle subscriber processes took longer with every reader added); the longest publish of '
        f'the lockstep timeline above is the {node}\'s `{topic}`, {us:.0f} us. Every delivery wakes a process (the '
        f'DDS receive thread, then the executor), and the graph floor\'s processes already keep {cores:.2f} of the '
        f'{cpus} cores busy on average (CPU table above){full}.')


def nodes_share(r: Bench) -> str:
    g, n = r['graph_floor']['cpu_ms_per_step'], r['lockstep']['cpu_ms_per_step']
    extra = {name: n[name] - g[name] for name in n}
    low, high = min(extra, key=extra.__getitem__), max(extra, key=extra.__getitem__)
    return (f'The lockstep\'s processes use {sum(n.values()):.3f} ms of CPU a step against the graph floor\'s '
            f'{sum(g.values()):.3f}; per node the extra is {extra[low]:.3f} ({low}) to {extra[high]:.3f} ms ({high})')


def chain_line(r: Bench) -> str:
    nodes, _ = chain(r)
    hops, dwell = chain_costs(r)
    return (f'in the step timeline ({" -> ".join([*nodes, nodes[0]])}), each hop costs '
            f'{1e-3 * min(hops):.3f} to {1e-3 * max(hops):.3f} ms from one node\'s `publish` to the next node\'s '
            f'`received`, against {r["floor_ms_per_round"] / r["floor_hops"]:.3f} ms a hop in the ring (its round '
            f'over its {r["floor_hops"]} hops), and each node spends {1e-3 * min(dwell):.3f} to '
            f'{1e-3 * max(dwell):.3f} ms between receiving and publishing.')


def scaling_rows(r: Bench) -> tuple[list[Bench], list[Bench]]:
    """The scaling table's rows by the control rate (leading, fixed sim time) and by the run
    length (the rest, at the scenario's rate), as bench.scaling lists them."""
    rows: list[Bench] = r['scaling']['rows']
    by_rate: list[Bench] = []
    for row in rows:
        if any(row['control_hz'] == seen['control_hz'] for seen in by_rate):
            break
        by_rate.append(row)
    return by_rate, rows[len(by_rate):]


def growth(r: Bench) -> str:
    _, by_length = scaling_rows(r)
    runs = apart(r['lockstep']['runs_ms_per_step'])
    length_ms = [row['lockstep_ms_per_step'] for row in by_length]
    within = ('within' if apart(length_ms) <= runs else 'more than')
    return (f'({listing([row["sim_s"] for row in by_length], "g")} s in the scaling table: {listing(length_ms)} ms '
            f'a step, {apart(length_ms):.0f} % apart, {within} the {runs:.0f} % between this bench\'s repeated '
            f'{r["lockstep"]["sim_s"]:g} s runs)')


def rates(r: Bench) -> str:
    by_rate, _ = scaling_rows(r)
    base = 1.0 / r['control_period_s']
    ms = [row['lockstep_ms_per_step'] for row in by_rate]
    runs = apart(r['lockstep']['runs_ms_per_step'])
    text = (f'the lockstep cost {listing(ms)} ms at {listing([row["control_hz"] for row in by_rate], "g")} '
            f'Hz ({by_rate[0]["sim_s"]:g} s runs), {apart(ms):.0f} % apart: ')
    text += (f'within the {runs:.0f} % between this bench\'s repeated runs, so flat in the rate: it is bound by the '
             'messages, not the maths.' if apart(ms) <= runs else
             f'more than the {runs:.0f} % between this bench\'s repeated runs, so this bench does not show the cost '
             'flat in the rate.')
    fast = [row for row in by_rate if row['control_hz'] > base]
    at_base = [row['inprocess_us_per_step'] for row in r['scaling']['rows'] if row['control_hz'] == base]
    if fast:
        hi = [row['inprocess_us_per_step'] for row in fast]
        more = 'more' if min(hi) > statistics.median(at_base) else 'no more'
        text += (f' In-process, a step cost {more} at higher control rates: {listing(hi, ".1f")} us at '
                 f'{listing([row["control_hz"] for row in fast], "g")} Hz against a median of '
                 f'{statistics.median(at_base):.1f} us over the {base:g} Hz rows.')
    return text


def performance_blocks(r: Bench) -> dict[str, str]:
    return {'spread': spread(r), 'tables': tables(r), 'allocation': allocation(r), 'inprocess': inprocess(r),
            'composed': composed(r), 'composed-step': composed_where(r), 'processes': processes(r),
            'scene': scene(r), 'death': death(r), 'hosts': hosts(r), 'layers': layers(r),
            'graph-share': graph_share(r), 'nodes-share': nodes_share(r), 'chain': chain_line(r),
            'growth': growth(r), 'rates': rates(r)}


# ---- docs/usage.md ----------------------------------------------------------------------------

def run_time(r: Bench) -> str:
    node, comp = r['lockstep'], r['composed']
    walls, cwalls = walls_s(node), walls_s(comp)
    factors = [node['sim_s'] / w for w in walls]
    return (f'in the bench\'s runs on this VM the lockstep of the {node["sim_s"]:g} s run took {min(walls):.0f} to '
            f'{max(walls):.0f} s ({min(factors):.1f} to {max(factors):.1f} x real time) on rclpy\'s '
            f'{EXECUTORS.get(r["executor"], r["executor"])}, and {min(cwalls):.0f} to {max(cwalls):.0f} s with '
            '`--layout composed`')


def death_exit(r: Bench) -> str:
    bound = TARGETS['death_exit_max_s'][1]
    if 'death' not in r:
        return (f'promptly (`scripts/tugdp bench --death-only` measures it against the {bound:g} s target; the '
                'doc\'s bench JSON does not hold it yet)')
    d = r['death']
    return (f'within {r["death_exit_max_s"]:.2f} s in the bench (the longest of {d["runs"]} runs from a `kill -9` '
            f'of the {d["node"]} to the launcher\'s exit; the target is {bound:g} s)')


def speed(r: Bench) -> str:
    cpus, repeats = r['machine']['cpus'], r['repeats']
    parts = [f'separate processes {r["lockstep_real_time_factor"]:.1f} x real time, '
             f'{r["lockstep_over_floor"]:.2f} x the ring floor',
             f'composed {r["composed_real_time_factor"]:.1f} x real time ({r["composed_ms_per_step"]:.3f} ms a step)']
    composed_same = r['composed_bag_differences'] == 0
    if 'hosts_ms_per_step' in r:
        parts.append(f'hosts {r["hosts_real_time_factor"]:.1f} x (one run)')
        hosts_same = r['hosts_bag_differences'] == 0
        same = (['its bag'] if hosts_same else []) + (
            [('the composed one' if hosts_same else 'the composed bag')] if composed_same else [])
    else:
        same = ['its bag'] if composed_same else []
    if same:
        parts[-1] += f', {" and ".join(same)} equal to the processes\' message for message'
    parts.append(f'the in-process loop {r["inprocess_real_time_factor"]:.0f} x')
    judged = [(f'the composed layout\'s {TARGETS["composed_real_time_factor"][1]:g} x real time',
               met('composed_real_time_factor', r['composed_real_time_factor'])),
              (f'the processes\' {TARGETS["lockstep_over_floor"][1]:g} x of the floor',
               met('lockstep_over_floor', r['lockstep_over_floor']))]
    missed, kept = [name for name, ok in judged if not ok], [name for name, ok in judged if ok]
    verdicts = ('Both targets are met' if not missed else
                f'Neither {missed[0]} nor {missed[1]} is met' if len(missed) == 2 else
                f'{missed[0][0].upper()}{missed[0][1:]} is not met, {kept[0]} is')
    return (f'on this {cpus}-core VM (the doc\'s run, {r["graph_processes"]} processes, {r["graph_topics"]} topics; '
            f'the layouts\' figures the best of {repeats} runs): {"; ".join(parts)}. {verdicts}; the bench also '
            'measures the floors that bound them (the composed graph alone allows '
            f'{r["composed_bound_real_time_factor"]:.1f} x with typed messages, '
            f'{r["composed_raw_bound_real_time_factor"]:.1f} x taking and publishing raw CDR)')


def flush_cost(r: Bench) -> str:
    if 'flush' not in r:
        return 'the bench measures what it costs (`scripts/tugdp bench --flush-only`)'
    f = r['flush']
    ratio = f.get('recorder_cpu_ratio')
    cpu = f'the recorder\'s own CPU per step {ratio:.2f} x' if ratio is not None else ''
    return (f'in the bench {cpu + ", " if cpu else ""}the lockstep\'s wall time per step {r["flush_slowdown"]:.2f} x '
            f'(best of {f["pairs"]} alternating {f["sim_s"]:g} s runs each way; run to run it varies more than '
            f'that here), the bag {f["with_bytes"] / f["without_bytes"]:.2f} x as large, against flushing once'
            + alone(f, '--flush-only'))


def usage_blocks(r: Bench) -> dict[str, str]:
    return {'run-time': run_time(r), 'death-exit': death_exit(r), 'speed': speed(r), 'flush-cost': flush_cost(r)}


DOCUMENTS: dict[Path, Callable[[Bench], dict[str, str]]] = {DOC: performance_blocks, USAGE: usage_blocks}


# ---- the markers --------------------------------------------------------------------------------

MARK = re.compile(r'<!-- bench:(?P<name>[a-z][a-z0-9-]*) -->(?P<body>.*?)<!-- /bench:(?P=name) -->', re.S)


def found(text: str, where: str = 'document') -> dict[str, str]:
    """The generated blocks of a document: name -> what stands between its markers."""
    matches = list(MARK.finditer(text))
    names = [m['name'] for m in matches]
    if len(set(names)) != len(names) or text.count('<!-- bench:') != len(names) \
            or text.count('<!-- /bench:') != len(names):
        raise DocError(f'{where}: bench markers unpaired, nested or repeated ({names})')
    for m in matches:
        line_start = text.rfind('\n', 0, m.start()) + 1
        if not m['body'].startswith('\n') and not text[line_start:m.start()].strip():
            raise DocError(f'{where}: the inline block {m["name"]} opens a line (Markdown would show it as raw HTML)')
    return {m['name']: m['body'] for m in matches}


def fill(text: str, blocks: dict[str, str], where: str = 'document') -> str:
    """`text` with every generated block replaced by its rendering; DocError if the document's
    blocks are not exactly those rendered."""
    names = found(text, where)
    if set(names) != set(blocks):
        raise DocError(f'{where}: blocks {sorted(set(blocks) - set(names))} missing, '
                       f'{sorted(set(names) - set(blocks))} unknown')
    return MARK.sub(lambda m: f'<!-- bench:{m["name"]} -->{blocks[m["name"]]}<!-- /bench:{m["name"]} -->', text)


def rewrite(path: Path, blocks: dict[str, str], check: bool = False) -> bool:
    """Document `path` with its generated `blocks` rendered (fill), written unless `check`;
    whether it differed."""
    text = path.read_text()
    new = fill(text, blocks, str(path))
    if new != text and not check:
        path.write_text(new)
    return new != text


def write_docs(r: Bench, check: bool = False) -> list[Path]:
    """Render every document's blocks from `r`; write those that changed (none with `check`).
    The documents that differed from their rendering."""
    texts = {path: path.read_text() for path in DOCUMENTS}
    new = {path: fill(text, DOCUMENTS[path](r), str(path)) for path, text in texts.items()}  # all, then write
    changed = [path for path in DOCUMENTS if new[path] != texts[path]]
    for path in [] if check else changed:
        path.write_text(new[path])
    return changed


# ---- the printed table ------------------------------------------------------------------------

def table(r: Bench) -> str:
    fields = dict(r, steps=r['lockstep']['steps'])
    lines = [f'tugdp bench: {r["machine"]["cpus"]} CPUs, Python {r["machine"]["python"]}, executor {r["executor"]}'
             + (' (--quick: a check of the tool, not the benchmark)' if r['quick'] else '')]
    lines += [f'  {key:<30} {format(r[key], fmt):>10}  {what.format(**fields)}' for key, fmt, what in ROWS
              if key in r]
    if 'skipped' in r.get('hosts', {}):
        lines.append(f'  hosts: not run: {r["hosts"]["skipped"]}')
    if 'scaling' in r:
        lines.append('  scaling:   Hz   sim s   steps   lockstep ms/step   x real time   in-process us/step')
        lines += [f'            {s["control_hz"]:4.0f} {s["sim_s"]:7.0f} {s["steps"]:7d} '
                  f'{s["lockstep_ms_per_step"]:18.3f} '
                  f'{s["lockstep_real_time_factor"]:13.1f} {s["inprocess_us_per_step"]:20.1f}'
                  for s in r['scaling']['rows']]
    lines.append('  CPU ms per step of each process:')
    lines += [f'  {row}' for row in cpu_table(r)]
    lines.append(steptrace.table(r['lockstep']['timeline']))
    if 'scene' in r:
        lines.append(scene_line(r))
    if 'flush' in r:
        lines.append(flush_line(r))
    return '\n'.join(lines)


def scene_line(r: Bench) -> str:
    sc = r['scene']
    return (f'  scene_slowdown {r["scene_slowdown"]:.3f}: {min(sc["with_ms_per_step"]):.3f} ms/step with the scene at '
            f'{sc["rate_hz"]:g} Hz, {min(sc["without_ms_per_step"]):.3f} without (best of {sc["pairs"]} runs of '
            f'{sc["sim_s"]:g} s each)')


def flush_line(r: Bench) -> str:
    f = r['flush']
    return (f'  flush_slowdown {r["flush_slowdown"]:.3f}: {min(f["with_ms_per_step"]):.3f} ms/step with the recorder '
            f'flushing every {f["period_s"]:g} s, {min(f["without_ms_per_step"]):.3f} flushing once (best of '
            f'{f["pairs"]} runs of {f["sim_s"]:g} s each)'
            + (f'; the recorder\'s own CPU per step {f["recorder_cpu_ratio"]:.2f} x (median), the less noisy figure'
               if 'recorder_cpu_ratio' in f else '')
            + f'; the bag {f["with_bytes"] / f["without_bytes"]:.2f} x as large (compression per chunk)')


def death_line(r: Bench) -> str:
    d = r['death']
    return (f'  death_exit_max_s {r["death_exit_max_s"]:.3f}: kill -9 of the {d["node"]} to the launcher\'s exit, '
            f'{d["runs"]} runs: {", ".join(f"{t:.3f}" for t in d["runs_s"])} s')


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='python -m tugdp_dev.bench_doc', description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--json', type=Path, default=DOC_JSON, help=f'the bench JSON (default: {DOC_JSON})')
    ap.add_argument('--check', action='store_true', help='write nothing; exit 1 if a document differs')
    args = ap.parse_args(argv)
    try:
        changed = write_docs(json.loads(args.json.read_text()), check=args.check)
    except (DocError, OSError, ValueError, KeyError) as exc:
        print(f'tugdp bench_doc: {exc!r}' if isinstance(exc, KeyError) else f'tugdp bench_doc: {exc}',
              file=sys.stderr)
        return 2
    for path in changed:
        print(f'tugdp bench_doc: {path} {"differs from" if args.check else "rewritten from"} {args.json}',
              file=sys.stderr)
    return 1 if args.check and changed else 0


if __name__ == '__main__':
    sys.exit(main())
