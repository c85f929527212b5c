"""`scripts/tugdp chaos --runs N --seed S`: kill one node per run with SIGKILL and see what is left.

Each run is a `scripts/tugdp run` of a short `paper` (`--duration`, 60 s of sim by default)
whose scenario sets the launcher's own process fault (faults.kill_node, faults.kill_s): every
node of the run in turn, each tug too, in a seeded random order each round, killed at a step
drawn at random, in a layout drawn from `--layouts` (processes; hosts needs root). A tug's
death is survived (the run goes on): its row says how soon the plant counted it lost, from
which step the fleet reallocates. For each run it records the outcome
(survived, or ended by an exit that names the killed node), the wall time from the kill to
the launcher's exit (logs/launcher.json) and to the command's, whether the bag was finished
(readable by every tool without `recover`) or else recovered by `recover` and read back by
rosbags, how many steps the bag lost against what the plant had sent, and whatever was left
behind: a process of the run, a network namespace, a held domain lock, a temporary file, a
dead Fast DDS shared-memory segment or a port nobody holds in /dev/shm.
With --doc the figures go to docs/data/chaos.json and docs/reliability.md.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from tugdp_core import graph
from tugdp_dev import checkout, reliability
from tugdp_env import bootstrap
from tugdp_ros import launcher, shm
from tugdp_sim import bag, bagscan

ROOT = checkout.ROOT
DATA = ROOT / 'docs' / 'data' / 'chaos.json'
EXIT_TARGET_S = 2.0  # every run ends within this of the kill (but a tug's, which the run survives)
COUNTED_LOST_TARGET_S = 2.5  # a killed tug is counted lost within the step deadline (2 s) + 0.5 s
H_NS = 100_000_000  # paper's control period (0.1 s)
# Where the time from a kill to the launcher's exit goes (wall, s): the launcher seeing the death
# and interrupting the others; from then, the last of them (not the recorder) stopped; the recorder
SPLIT = ('kill_to_interrupt_s', 'interrupt_to_nodes_stopped_s', 'interrupt_to_recorder_stopped_s')


def netns() -> set[str]:
    p = subprocess.run(['ip', 'netns', 'list'], capture_output=True, text=True)
    return {line.split()[0] for line in p.stdout.splitlines() if line.strip()} if p.returncode == 0 else set()


def held_locks() -> set[int]:
    """Domain ids some live tugdp process holds now (any role)."""
    return {domain for domain, _pid in bootstrap.active_domains(None)}


def tmp_entries() -> set[str]:
    return {p.name for p in Path(tempfile.gettempdir()).iterdir()}


def scenario_file(folder: Path, node: str, kill_s: float) -> Path:
    f = folder / 'scenario.yaml'
    f.write_text(f'extends: {ROOT / "src/tugdp_sim/scenarios/paper.yaml"}\n'
                 'meta:\n  name: {value: chaos, source: ours, reason: "scripts/tugdp chaos"}\n'
                 f'  description: {{value: "{node} killed at {kill_s:g} s", source: ours, reason: "chaos"}}\n'
                 f'overrides:\n  faults.kill_node: {{value: {node}, source: ours, reason: "chaos"}}\n'
                 f'  faults.kill_s: {{value: {kill_s}, source: ours, reason: "chaos"}}\n')
    return f


@dataclass(frozen=True)
class Traces:
    """What a run can leave behind, as found at one moment: network namespaces, held domain
    locks, entries of the temporary directory, dead Fast DDS segments and unheld ports."""
    netns: set[str]
    locks: set[int]
    tmp: set[str]
    shm: set[str]

    @staticmethod
    def now() -> Traces:
        return Traces(netns(), held_locks(), tmp_entries(), dds_leftovers())


NAMES = graph.start_order(4)  # paper's nodes, each of its four tugs among them


def victims(rng: np.random.Generator, runs: int) -> list[str]:
    """The node each run kills: every node of the run in turn (each tug too), in a fresh
    random order each round, so N runs kill each node N / 12 times (give or take one)."""
    out: list[str] = []
    while len(out) < runs:
        out += [str(n) for n in rng.permutation(list(NAMES))]
    return out[:runs]


def dds_leftovers() -> set[str]:
    """Dead Fast DDS segments, and ports of tugdp's domains and the unique-flow pool that no process holds."""
    used = shm.shm_in_use()
    domains = range(shm.domain_ports(bootstrap.DOMAIN_RANGE[0]).start,
                    shm.domain_ports(bootstrap.DOMAIN_RANGE[-1]).stop)  # theirs are contiguous
    ports = shm.unheld_ports(domains, used=used) + shm.unheld_ports(shm.UNIQUE_FLOW_PORTS, used=used)
    return set(shm.dead_segments()) | set(ports)


def launch(cmd: list[str], stderr: Path) -> tuple[int, float, float]:
    """Run `cmd` to its end (600 s at most), its stderr to a file: its exit code, and the wall
    clock (epoch s) at its start and end. Interrupted or hung, it gets SIGINT to stop cleanly
    (SIGKILL after 60 s more), and the interruption goes on."""
    t0 = time.time()
    with stderr.open('w') as err:
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err, text=True)
        try:
            proc.wait(timeout=600)
        except BaseException:  # interrupted (SIGINT, SIGTERM) or hung: the run stops cleanly first
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout=60)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
            raise
    return proc.returncode, t0, time.time()


def outcome(node: str, code: int, stderr: str, kill: dict[str, Any]) -> str:
    """What became of a run whose launcher was to kill `node` (`kill`: its record of the kill)."""
    if not kill.get('sent_wall'):
        return 'no kill (the run ended first or failed to start)'
    if code == 0:
        return 'survived'  # a tug's death is survived: the plant counts it lost
    named = f'node {node} died' in stderr or f'node {node}:' in stderr or f'{node}: exited' in stderr
    return f'ended naming {node}' if named else 'ended without naming it'


def kill_times(node: str, events: dict[str, Any], kill: dict[str, Any], ended: float, out: Path) -> dict[str, Any]:
    """From the launcher's events (logs/launcher.json) of a run that killed `node`: the step of
    the kill and the wall time (s) from it to the launcher's exit, the command's (`ended`), the
    death seen, the others interrupted, and from that to the nodes and the recorder stopped;
    for a tug, to the plant counting it lost (logs/plant.json) and how it was seen."""
    row: dict[str, Any] = {}
    row['killed_at_step'] = int(kill['clock_ns']) // H_NS
    row['kill_to_launcher_exit_s'] = float(events['stopped_wall']) - float(kill['sent_wall'])
    row['kill_to_command_exit_s'] = ended - float(kill['sent_wall'])
    if events.get('death'):
        row['kill_to_death_seen_s'] = float(events['death']['seen_wall']) - float(kill['sent_wall'])
    if events.get('interrupted_wall'):  # SIGINT to every node left
        row['kill_to_interrupt_s'] = float(events['interrupted_wall']) - float(kill['sent_wall'])
    walls = events.get('stop_walls') or {}
    if walls and events.get('interrupted_wall'):  # the last node other than the recorder, then the recorder
        others = [t for n, t in walls.items() if n not in (graph.RECORDER, node)]
        if others:
            row['interrupt_to_nodes_stopped_s'] = max(others) - float(events['interrupted_wall'])
        if graph.RECORDER in walls and node != graph.RECORDER:
            row['interrupt_to_recorder_stopped_s'] = walls[graph.RECORDER] - float(events['interrupted_wall'])
    plant_report = launcher.read_report(out / 'logs' / 'plant.json') or {}
    lost = [e for e in plant_report.get('fleet_events', []) if e['event'] == 'lost' and f'tug_{e["tug"]}' == node]
    if lost:  # the fleet reallocates from the next step: the time to count the tug lost
        row['kill_to_counted_lost_s'] = float(lost[0]['epoch_s']) - float(kill['sent_wall'])
        row['lost_detected_by'] = lost[0]['detected_by']
    return row


def bag_of(out: Path, folder: Path) -> tuple[dict[str, Any], Path | None]:
    """Whether the run's bag was finished, else what `recover` made of it (into folder/recovered,
    read back by rosbags); and the bag to read the run's steps from (None: none readable)."""
    row: dict[str, Any] = {}
    try:
        path = bag.mcap_file(out / 'bag')
        row['bag_finished'] = bagscan.is_finished(path)
    except (bag.BagError, OSError):
        path, row['bag_finished'] = None, False
    if path is None:
        return row, None
    if row['bag_finished']:
        return row, out / 'bag'
    from tugdp_analysis import recover
    try:
        rec = recover.recover(out / 'bag', folder / 'recovered')
        row['recovered_messages'] = rec.kept
        if rec.out is not None:
            from rosbags.highlevel import AnyReader
            with AnyReader([rec.out]) as r:
                row['recovered_readable'] = r.message_count == rec.kept
        else:
            row['recovered_readable'] = False
    except bag.BagError as exc:
        row['recovered_readable'], row['recover_error'] = False, str(exc)
    return row, folder / 'recovered' if row.get('recovered_readable') else None


def steps_lost(bag_dir: Path | None, out: Path, events: dict[str, Any], killed_at_step: int | None) -> dict[str, Any]:
    """The last step in the bag against the last the plant sent (its report, else the step of
    the death the launcher saw): the steps the bag lost, and of those the recorder had been
    sent by the kill at `killed_at_step` (a dead recorder hears nothing after it)."""
    states = [m.log_time_ns // H_NS for m in bag.read(bag_dir, ['/ship/state'])] if bag_dir is not None else []
    plant = {}
    if (out / 'logs' / 'plant.json').is_file():
        plant = json.loads((out / 'logs' / 'plant.json').read_text())
    sent = int(plant['steps']) if 'steps' in plant else (int(events['death']['clock_ns']) // H_NS
                                                         if events.get('death') else None)
    return {'last_step_in_bag': states[-1] if states else None, 'last_step_sent': sent,
            'steps_lost': None if sent is None else max(0, sent - (states[-1] + 1 if states else 0)),
            'steps_lost_by_the_kill': None if killed_at_step is None else
            max(0, killed_at_step - (states[-1] if states else -1))}


def left_behind(before: Traces, out: Path) -> dict[str, Any]:
    """What the run left that was not there `before` it: its processes, network namespaces,
    domain locks, temporary files, DDS segments and ports, partial files in its output."""
    time.sleep(0.2)
    procs = subprocess.run(['pgrep', '-f', str(out)], capture_output=True, text=True).stdout.split()
    now = Traces.now()
    return {
        'processes': len(procs),
        'netns': sorted(now.netns - before.netns),
        'domain_locks': sorted(now.locks - before.locks),
        'tmp_files': sorted(now.tmp - before.tmp),
        'dds_segments': sorted(now.shm - before.shm),
        'partial_files': sorted(str(q.relative_to(out)) for q in out.rglob('*') if q.suffix in ('.tmp', '.recovering')),
    }


def one_run(i: int, node: str, rng: np.random.Generator, work: Path, duration_s: float,
            layouts: list[str]) -> dict[str, Any]:
    """Run `i`: a `paper` run of duration_s in a layout drawn from `layouts`, its launcher
    killing `node` at a step drawn by `rng`; its row (outcome, times, bag, what was left)."""
    steps = round(duration_s / 0.1)
    kill_step = int(rng.integers(20, steps - 20))
    layout = str(rng.choice(layouts))
    folder = work / f'run-{i:03d}'
    folder.mkdir(parents=True)
    out = folder / 'out'
    before = Traces.now()
    cmd = [str(ROOT / 'scripts' / 'tugdp'), 'run', '--no-plots', '--scenario',
           str(scenario_file(folder, node, kill_step / 10)), '--duration', str(duration_s), '--layout', layout,
           '--out', str(out)]
    code, t0, ended = launch(cmd, folder / 'stderr.txt')
    stderr = (folder / 'stderr.txt').read_text()
    events = json.loads((out / 'logs' / 'launcher.json').read_text()) if (out / 'logs' / 'launcher.json').is_file() \
        else {}
    kill = (events.get('kills') or [{}])[0]
    row: dict[str, Any] = {'run': i, 'node': node, 'layout': layout, 'kill_step': kill_step, 'exit_code': code,
                           'wall_s': ended - t0, 'outcome': outcome(node, code, stderr, kill)}
    if kill.get('sent_wall'):
        row.update(kill_times(node, events, kill, ended, out))
    found, bag_dir = bag_of(out, folder)
    row.update(found)
    row.update(steps_lost(bag_dir, out, events, row.get('killed_at_step')))
    row['left'] = left_behind(before, out)
    row['nothing_left'] = not any(row['left'].values())
    return row


def report(rows: list[dict[str, Any]]) -> dict[str, Any]:
    killed = [r for r in rows if 'kill_to_launcher_exit_s' in r]
    fatal = [r for r in killed if not graph.tug_of(r['node'])]  # the run ends on it
    tugs = [r for r in killed if graph.tug_of(r['node'])]  # survived: counted lost, the run goes on
    exits = [r['kill_to_launcher_exit_s'] for r in fatal]
    split = {part: v for part in SPLIT if (v := [r[part] for r in fatal if part in r])}
    return {
        'runs': len(rows),
        'killed': len(killed),
        'fatal_killed': len(fatal),
        'by_node': {n: sum(1 for r in rows if r['node'] == n) for n in NAMES},
        'by_layout': {lay: sum(1 for r in rows if r['layout'] == lay) for lay in sorted({r['layout'] for r in rows})},
        'ended_naming_the_node': sum(1 for r in killed if r['outcome'].startswith('ended naming')),
        'survived': sum(1 for r in killed if r['outcome'] == 'survived'),
        'bags_finished': sum(1 for r in rows if r['bag_finished']),
        'bags_recovered': sum(1 for r in rows if not r['bag_finished'] and r.get('recovered_readable')),
        'bags_lost': sum(1 for r in rows if not r['bag_finished'] and not r.get('recovered_readable')),
        'exit_max_s': max(exits) if exits else None,
        'tugs_killed': len(tugs),
        'tugs_survived': sum(1 for r in tugs if r['outcome'] == 'survived'),
        'counted_lost_max_s': max((r.get('kill_to_counted_lost_s', math.inf) for r in tugs), default=None),
        'counted_lost_within_target': sum(1 for r in tugs if r.get('kill_to_counted_lost_s', math.inf)
                                          <= COUNTED_LOST_TARGET_S),
        'exit_median_s': float(np.median(exits)) if exits else None,
        'exits_within_target': sum(1 for e in exits if e <= EXIT_TARGET_S),
        'exit_split_median_s': {part: float(np.median(v)) for part, v in split.items()},
        'exit_split_max_s': {part: float(max(v)) for part, v in split.items()},
        'command_exit_max_s': max((r['kill_to_command_exit_s'] for r in fatal), default=None),
        'steps_lost_max': max((r['steps_lost'] for r in rows if r['steps_lost'] is not None), default=None),
        'steps_lost_others_max': max((r['steps_lost'] for r in rows if r['node'] != graph.RECORDER
                                      and r['steps_lost'] is not None), default=None),
        'steps_lost_recorder_max': max((r['steps_lost_by_the_kill'] for r in rows if r['node'] == graph.RECORDER
                                        and r['steps_lost_by_the_kill'] is not None), default=None),
        'nothing_left': sum(1 for r in rows if r['nothing_left']),
        'target_s': EXIT_TARGET_S,
        'counted_lost_target_s': COUNTED_LOST_TARGET_S,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='scripts/tugdp chaos', description=__doc__.split('\n\n')[0])
    ap.add_argument('--runs', type=int, default=30, help='runs, one kill each (default 30)')
    ap.add_argument('--seed', type=int, default=2012, help='seed of the nodes, steps and layouts drawn')
    ap.add_argument('--duration', type=float, default=60.0, help='sim time of each run (s; default 60)')
    ap.add_argument('--layouts', default='processes,hosts' if os.geteuid() == 0 else 'processes',
                    help='layouts to draw from (default processes,hosts as root, else processes)')
    ap.add_argument('--out', type=Path, help='keep the runs here (default: a temporary folder, removed)')
    ap.add_argument('--doc', action='store_true', help='write docs/data/chaos.json and docs/reliability.md')
    args = ap.parse_args(argv)
    if args.runs < 1 or args.duration < 5.0:
        ap.error('--runs must be >= 1 and --duration >= 5 s')
    signal.signal(signal.SIGTERM, signal.default_int_handler)  # `kill` stops the run in progress cleanly too
    rng = np.random.default_rng(args.seed)
    layouts = [s.strip() for s in args.layouts.split(',') if s.strip()]
    rows: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory(prefix='tugdp-chaos-') as scratch:
        work = args.out or Path(scratch)
        for i, node in enumerate(victims(rng, args.runs)):
            row = one_run(i, node, rng, work, args.duration, layouts)
            rows.append(row)
            state = 'finished' if row['bag_finished'] else 'recovered' if row.get('recovered_readable') else 'LOST'
            print(f'chaos {i + 1}/{args.runs}: {row["node"]:11s} at step {row.get("killed_at_step", "-")!s:>4s} '
                  f'({row["layout"]}): {row["outcome"]}; exit {row.get("kill_to_launcher_exit_s", float("nan")):.2f} '
                  f's after the kill; bag {state}, {row["steps_lost"]} steps lost; '
                  f'{"nothing left" if row["nothing_left"] else row["left"]}', file=sys.stderr, flush=True)
    result = {'seed': args.seed, 'duration_s': args.duration, 'layouts': layouts, **report(rows), 'rows': rows}
    print(json.dumps({k: v for k, v in result.items() if k != 'rows'}, indent=2))
    if args.out:
        (args.out / 'chaos.json').write_text(json.dumps(result, indent=2) + '\n')
    if args.doc:
        DATA.write_text(json.dumps(result, indent=2) + '\n')
        reliability.DOC.write_text(reliability.render(json.loads(reliability.DATA.read_text())))
        print(f'chaos: wrote {DATA} and {reliability.DOC}', file=sys.stderr)
    ok = (result['bags_lost'] == 0 and result['nothing_left'] == result['runs']
          and result['exits_within_target'] == result['fatal_killed']
          and result['counted_lost_within_target'] == result['tugs_survived'] == result['tugs_killed'])
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
