"""The benchmark tool, its doc writer and the step trace: they run and measure what they say,
and the documents show exactly the bench JSON's figures. The numbers are benchmark figures
(docs/performance.md), not asserted here (no wall-clock bound); the properties are."""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tugdp_core import graph as topics
from tugdp_sim import bundled

ROOT = Path(__file__).resolve().parent.parent


def write_trace(folder: Path, node: str, events: list[tuple[int, str, str]]) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f'{node}.trace.json').write_text(json.dumps(events))


def test_steptrace_places_events_against_the_step_start(tmp_path: Path) -> None:
    from tugdp_dev import steptrace
    step, n = 5_000_000, 50  # 5 ms steps (ns)
    plant = [(k * step, 'publish', '/ship/state') for k in range(n)]
    plant += [(k * step + 4_000_000 + (k % 3) * 1000, 'received', '/tugs/command') for k in range(n)]
    plant += [(10, 'publish', '/system/ready')]  # not per step: ignored
    write_trace(tmp_path, 'plant', plant)
    write_trace(tmp_path, 'sensors', [(k * step + 700_000, 'received', '/ship/state') for k in range(n)])
    tl = steptrace.timeline(tmp_path)
    assert tl['step_us'] == pytest.approx(5000.0)
    got = [(r['node'], r['event'], r['topic'], round(r['t_us'])) for r in tl['events']]
    assert got == [('plant', 'publish', '/ship/state', 0), ('sensors', 'received', '/ship/state', 700),
                   ('plant', 'received', '/tugs/command', 4001)]
    with pytest.raises(FileNotFoundError, match=r'no \*\.trace\.json'):
        steptrace.timeline(tmp_path / 'missing')


@pytest.mark.slow
@pytest.mark.heavy
@pytest.mark.system
def test_bench_quick_measures_every_key(tmp_path: Path) -> None:
    out = tmp_path / 'bench.json'
    r = subprocess.run([sys.executable, '-m', 'tugdp_dev.bench', '--quick', '--out', str(out)], cwd=ROOT,
                       env=dict(os.environ), capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    b = json.loads(out.read_text())
    keys = ('floor_ms_per_round', 'lockstep_ms_per_step', 'lockstep_real_time_factor', 'lockstep_over_floor',
            'inprocess_us_per_step', 'inprocess_real_time_factor', 'alloc_median_us', 'alloc_p99_us',
            'alloc_lsq_median_us', 'alloc_max_cost_gap', 'composed_floor_ms_per_round', 'composed_ms_per_step',
            'composed_real_time_factor', 'composed_over_floor', 'composed_graph_floor_ms_per_step',
            'composed_over_graph_floor', 'composed_bound_real_time_factor', 'scene_slowdown', 'death_exit_max_s')
    for key in keys:
        assert isinstance(b[key], float) and b[key] >= 0.0, key
        assert key.split('_')[0] in r.stdout  # in the printed table too
    assert b['floor_hops'] == len(topics.CHAIN) and b['floor_message_bytes'] >= max(b['chain_message_bytes'].values())
    assert b['lockstep_over_floor'] == pytest.approx(b['lockstep_ms_per_step'] / b['floor_ms_per_round'])
    assert b['floor_mean_ms_per_round'] == b['floor']['typed']['mean_ms']
    assert b['lockstep_over_floor_mean'] == pytest.approx(b['lockstep_ms_per_step'] / b['floor_mean_ms_per_round'])
    assert b['graph_floor_over_floor'] == pytest.approx(b['graph_floor_ms_per_step'] / b['floor_ms_per_round'])
    assert b['lockstep_over_graph_floor'] == pytest.approx(b['lockstep_ms_per_step'] / b['graph_floor_ms_per_step'])
    cpu = sum(b['lockstep']['cpu_ms_per_step'].values())
    assert b['lockstep_cpu_ms_per_step'] == pytest.approx(cpu)
    assert b['lockstep_cpu_bound_over_floor'] == pytest.approx(cpu / b['machine']['cpus'] / b['floor_ms_per_round'])
    assert b['composed_over_floor'] == pytest.approx(b['composed_ms_per_step'] / b['composed_floor_ms_per_round'])
    assert b['composed']['steps'] == b['lockstep']['steps'] and b['composed']['timeline']['events']
    assert b['composed_over_graph_floor'] == pytest.approx(b['composed_ms_per_step']
                                                           / b['composed_graph_floor_ms_per_step'])
    # the bound: the composed graph floor plus the in-process step, nothing for the glue
    bound_ms = b['composed_graph_floor_ms_per_step'] + 1e-3 * b['inprocess_us_per_step']
    assert b['composed_bound_real_time_factor'] == pytest.approx(b['control_period_s'] * 1e3 / bound_ms)
    assert b['composed_glue_ms_per_step'] == pytest.approx(b['composed_ms_per_step'] - bound_ms)
    raw_bound_ms = b['composed_raw_graph_floor_ms_per_step'] + 1e-3 * b['inprocess_us_per_step']
    assert b['composed_raw_bound_real_time_factor'] == pytest.approx(b['control_period_s'] * 1e3 / raw_bound_ms)
    for floor in (b['composed_graph_floor'], b['composed_raw_graph_floor']):  # the best of full runs
        assert floor['steps'] == 300 + 1 and floor['cpu_ms_per_step']['composed'] > 0
        assert floor['ms_per_step'] == min(floor['runs_ms_per_step']) and len(floor['runs_ms_per_step']) == b['repeats']
    # the ratios take the best of the repeated runs of each side (--quick: one of each)
    assert b['repeats'] == 1 and b['floor']['typed']['ms_per_round'] == min(b['floor']['typed']['runs_ms_per_round'])
    for run in (b['lockstep'], b['composed']):
        assert len(run['runs_ms_per_step']) == b['repeats'] and run['ms_per_step'] == min(run['runs_ms_per_step'])
        assert run['traced_ms_per_step'] > 0.0
    # the layouts' bags are the lockstep's, message for message; hosts runs here as root, or says why not
    assert b['composed_bag_differences'] == 0 and b['composed']['bag_problems'] == []
    if os.geteuid() == 0 and shutil.which('ip'):
        assert b['hosts_bag_differences'] == 0 and b['hosts']['steps'] == b['lockstep']['steps'], b['hosts']
        assert b['hosts_real_time_factor'] == pytest.approx(b['control_period_s'] * 1e3 / b['hosts_ms_per_step'],
                                                            rel=1e-6)
    else:
        assert 'hosts_ms_per_step' not in b and 'needs' in b['hosts']['skipped']
    # every step of the skeleton ran, and every process of both systems used CPU time for it
    assert b['graph_floor']['steps'] == 300 + 1
    for cpu in (b['graph_floor']['cpu_ms_per_step'], b['lockstep']['cpu_ms_per_step']):
        assert set(cpu) == set(topics.start_order(4)) and all(v > 0.0 for v in cpu.values()), cpu
    assert b['lockstep_real_time_factor'] == pytest.approx(
        b['control_period_s'] * 1e3 / b['lockstep_ms_per_step'], rel=1e-6)
    # the allocator solved every recorded demand to lsq_linear's optimum, and reproduced the recorded forces
    assert b['allocation']['calls'] == b['lockstep']['steps'] + 1
    assert b['alloc_max_cost_gap'] <= 1e-4 and b['allocation']['max_force_vs_recorded_n'] <= 1e-12
    # the trace saw the whole chain, in order
    seen = [(e['node'], e['event'], e['topic']) for e in b['lockstep']['timeline']['events']]
    chain = [('tug_1', 'publish', '/' + topics.fleet_topic(topics.CHAIN_TOPICS[i], 1)) if node == topics.TUG
             else (node, 'publish', '/' + topics.CHAIN_TOPICS[i]) for i, node in enumerate(topics.CHAIN)]
    assert [seen.index(c) for c in chain] == sorted(seen.index(c) for c in chain)


def test_performance_doc_tables_are_those_of_its_bench_json(monkeypatch: pytest.MonkeyPatch) -> None:
    """docs/performance.md shows exactly the numbers of docs/data/bench.json (a full --doc run),
    which measured the executor the nodes spin by default, and found it the faster one."""
    from tugdp_dev import bench_doc
    from tugdp_ros import lifecycle
    data = json.loads(bench_doc.DOC_JSON.read_text())
    assert not data['quick'] and 'scaling' in data and set(data['executors']) == {'events', 'single'}
    blocks = bench_doc.found(bench_doc.DOC.read_text())
    assert blocks['tables'] == bench_doc.tables(data)
    # the executor tugdp_ros.lifecycle gives a node without TUGDP_EXECUTOR is the one that
    # run measured, and the faster one in it
    monkeypatch.delenv('TUGDP_EXECUTOR', raising=False)
    default = type(lifecycle.make_executor()).__name__  # EventsExecutor needs no rclpy.init
    ex = data['executors']
    assert default == bench_doc.EXECUTORS[data['executor']]
    assert min(ex, key=lambda name: ex[name]['lockstep_ms_per_step']) == data['executor']


@pytest.mark.parametrize('doc', ['performance.md', 'usage.md'])
def test_every_generated_block_is_rendered_from_the_bench_json(doc: str) -> None:
    """Every block between bench markers, in both documents, equals its rendering from
    docs/data/bench.json: a hand-edited figure, a stale block or a lost marker fails."""
    from tugdp_dev import bench_doc
    path = next(p for p in bench_doc.DOCUMENTS if p.name == doc)
    data = json.loads(bench_doc.DOC_JSON.read_text())
    blocks, rendered = bench_doc.found(path.read_text(), doc), bench_doc.DOCUMENTS[path](data)
    assert sorted(blocks) == sorted(rendered)
    for name, text in rendered.items():
        assert blocks[name] == text, f'{doc}: block {name} is not its rendering (python -m tugdp_dev.bench_doc)'


# a figure: a number with a unit, a ratio or a factor of real time
FIGURE = re.compile(r'\d(?:[\d.,]*\d)?\s*(?:ms|us|s|x|%|B|Hz|min|minutes|seconds?|cores?|CPUs?|times|fps)\b'
                    r'|\d-core|\d+x\b')


def test_no_figure_outside_the_generated_blocks() -> None:
    """docs/performance.md and docs/usage.md's "How fast is it?" hold no figure the bench JSON does
    not render: outside the blocks, no number with a unit."""
    from tugdp_dev import bench_doc
    perf = bench_doc.MARK.sub('', bench_doc.DOC.read_text())
    fast = bench_doc.MARK.sub('', bench_doc.USAGE.read_text()).split('## How fast is it?', 1)[1].split('\n## ', 1)[0]
    for doc, text in (('performance.md', perf), ('usage.md "How fast is it?"', fast)):
        found = [(line, m.group()) for line in text.splitlines() for m in FIGURE.finditer(line)]
        assert not found, f'{doc}: figures outside the bench blocks: {found}'


def test_bench_doc_renders_a_json_without_measuring(tmp_path: Path) -> None:
    """python -m tugdp_dev.bench_doc --json FILE --check: the committed JSON renders the
    committed documents (exit 0); another JSON's figures differ (exit 1) and nothing is
    written; unpaired markers are refused."""
    from tugdp_dev import bench_doc
    before = {p: p.read_text() for p in bench_doc.DOCUMENTS}
    assert bench_doc.main(['--check']) == 0
    data = json.loads(bench_doc.DOC_JSON.read_text())
    data['lockstep']['runs_ms_per_step'][0] *= 1.5
    other = tmp_path / 'bench.json'
    other.write_text(json.dumps(data))
    assert bench_doc.main(['--json', str(other), '--check']) == 1
    assert {p: p.read_text() for p in bench_doc.DOCUMENTS} == before
    with pytest.raises(bench_doc.DocError, match='unpaired'):
        bench_doc.found('a <!-- bench:x -->b')
    with pytest.raises(bench_doc.DocError, match='opens a line'):
        bench_doc.found('<!-- bench:x -->b<!-- /bench:x -->')


def test_one_part_with_doc_replaces_only_that_part_of_the_bench_data(tmp_path: Path,
                                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    """--death-only --doc (and --scene-only, --flush-only): the part and its figure replace
    theirs in the documents' bench data, every other figure stays, the blocks are rendered
    from it; without a full bench there it fails before measuring."""
    from tugdp_dev import bench, bench_doc
    rendered: list[list[str]] = []
    monkeypatch.setattr(bench_doc, 'main', lambda argv: rendered.append(argv) or 0)
    data = json.loads(bench_doc.DOC_JSON.read_text())
    doc = tmp_path / 'bench.json'
    doc.write_text(json.dumps(data))
    part = {'node': 'observer', 'runs': 2, 'runs_s': [0.5, 0.7], 'max_s': 0.7, 'median_s': 0.6}
    measured: list[Path] = []

    def measure(work: Path) -> dict[str, object]:
        measured.append(work)
        return part

    assert bench.alone('paper', doc, 'death', measure, bench_doc.death_line, doc=True) == 0
    got = json.loads(doc.read_text())
    when = got['death'].pop('measured_alone')  # the doc says it was measured after the rest
    assert got == {**data, 'death_exit_max_s': 0.7, 'death': part} and re.fullmatch(r'\d{4}-\d\d-\d\d', when)
    assert rendered == [['--json', str(doc)]]
    assert f'measured by itself on {when} with `bench --death-only --doc`' in bench_doc.death(
        {**got, 'death': {**part, 'measured_alone': when}})
    for bad in ('{}', 'not json'):  # not a full bench's data: nothing measured, nothing written
        doc.write_text(bad)
        assert bench.alone('paper', doc, 'death', measure, bench_doc.death_line, doc=True) == 2
        assert doc.read_text() == bad
    assert len(measured) == 1 and len(rendered) == 1
    assert bench.alone('paper', tmp_path / 'alone.json', 'death', measure,
                       bench_doc.death_line) == 0  # without --doc: the part by itself
    assert json.loads((tmp_path / 'alone.json').read_text()) == {'scenario': 'paper', 'death_exit_max_s': 0.7,
                                                                 'death': part}


@pytest.mark.slow
@pytest.mark.heavy
@pytest.mark.system
def test_the_bench_measures_the_scenes_slowdown(tmp_path: Path) -> None:
    """The default run with the scene (2 Hz) against the same run with none (0 Hz), three
    alternating pairs of node runs, best of each; the scene runs drew their scenes."""
    from tugdp_core import scene as scene_core
    out = tmp_path / 'scene.json'
    r = subprocess.run([sys.executable, '-m', 'tugdp_dev.bench', '--scene-only', '--quick', '--out', str(out)],
                       cwd=ROOT,
                       env=dict(os.environ), capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr[-2000:]
    b = json.loads(out.read_text())
    sc = b['scene']
    scenes = scene_core.from_values(bundled.load('paper').with_values(run__duration_s=sc['sim_s'])).count()
    assert sc['rate_hz'] == 2.0 and sc['pairs'] == 3 and sc['with_scenes'] == [scenes] * 3
    assert sc['without_scenes'] == [0, 0, 0]
    assert b['scene_slowdown'] == pytest.approx(min(sc['with_ms_per_step']) / min(sc['without_ms_per_step']))
    assert 'scene_slowdown' in r.stdout
    # the bound (<= 1.10) is a benchmark figure (docs/performance.md): on this VM identical runs
    # spread by more than 10 %, so a suite that asserted it would fail at random


@pytest.mark.system
def test_the_bench_measures_the_exit_after_a_node_death(tmp_path: Path) -> None:
    """kill -9 of the observer mid-run to the launcher's exit, timed by the bench (the 2 s exit
    target is a benchmark figure, docs/performance.md); each run failed naming the node."""
    out = tmp_path / 'death.json'
    r = subprocess.run([sys.executable, '-m', 'tugdp_dev.bench', '--death-only', '--quick', '--out', str(out)],
                       cwd=ROOT, env=dict(os.environ), capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    b = json.loads(out.read_text())
    d = b['death']
    assert d['node'] == 'observer' and d['runs'] == len(d['runs_s']) == 1
    assert b['death_exit_max_s'] == max(d['runs_s']) > 0.0 and 'death_exit_max_s' in r.stdout


@pytest.mark.system
def test_the_graph_floor_without_time_sources_runs_every_step(tmp_path: Path) -> None:
    """The skeleton with --no-sim-time (the tugs bench's measure of what the time sources on
    /clock cost): every process runs every step, /clock matched by its two step readers alone
    (the skeleton starts once each writer has as many readers as it expects: it counts no time
    source, and had it counted them it would never start)."""
    from tugdp_dev import benchrun, skeleton
    assert set(topics.readers(topics.CLOCK, skeleton.TUGS)) == {'guidance', 'recorder'}
    assert skeleton.readers(topics.CLOCK, sim_time=False) == 2
    assert skeleton.readers(topics.CLOCK) == 2 + len(topics.sim_time_nodes(skeleton.TUGS)) == 9
    r = benchrun.graph_floor(50, tmp_path, sim_time=False)
    assert r['steps'] == 50 + 1 and r['runs_ms_per_step'] == [r['ms_per_step']]
    assert set(r['cpu_ms_per_step']) == set(topics.start_order(skeleton.TUGS))
    assert all(v > 0.0 for v in r['cpu_ms_per_step'].values()), r['cpu_ms_per_step']
