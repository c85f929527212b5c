"""The sweep layer's bench (tugdp_dev.bench_sweep, `scripts/tugdp bench --sweep-only`): the
stage timers change no result and account for the task's whole wall time; docs/sweeps.md's
block is the rendering of docs/data/sweep_bench.json; the bench measures every figure with
results bit for bit equal across engines; the two-node Dask cluster in network namespaces
gives the local runs' results bit for bit and leaves no namespace or process behind. No
figure is asserted (no wall-clock bound): they are benchmark figures (docs/sweeps.md)."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import psutil
import pytest
from conftest import ROOT

from tugdp_dev import bench_doc, bench_sweep, hosts, montecarlo

needs_root = pytest.mark.skipif(os.geteuid() != 0 or shutil.which('ip') is None,
                                reason='the two-node cluster makes network namespaces: it needs root and iproute2')


def short(tmp_path: Path, seconds: float) -> Path:
    """paper, shortened to `seconds` of sim time, as a scenario file."""
    from tugdp_core import scenario
    from tugdp_sim import bundled
    f = tmp_path / f'paper-{seconds:g}s.yaml'
    f.write_text(scenario.dump(bundled.load('paper').with_values(run__duration_s=seconds)))
    return f


def test_the_stage_timers_change_nothing_and_account_for_the_whole_task(tmp_path: Path) -> None:
    from tugdp_core import scenario
    from tugdp_sim import bundled, metrics, scheduler
    from tugdp_sim.system import STAGES
    sc = bundled.load(str(short(tmp_path, 60.0)))
    text = scenario.dump(sc)
    before = (*(cls.__dict__['step'] for cls in STAGES.values()), scheduler.build, metrics.compute)
    alone = montecarlo.one(text, sc.name, 3)
    r = bench_sweep.staged(text, sc.name, 3)
    assert json.dumps(r['result']) == json.dumps(alone)  # bit for bit
    assert set(r['s']) == set(bench_sweep.STAGES)
    assert all(v > 0.0 for v in r['s'].values()), r['s']  # every stage was reached and timed
    assert sum(r['s'].values()) == pytest.approx(r['wall_s'])  # the loop's share is the rest: >= 0
    assert (*(cls.__dict__['step'] for cls in STAGES.values()), scheduler.build, metrics.compute) == before  # restored
    assert montecarlo.one(text, sc.name, 3) == alone


def test_the_sweeps_doc_block_is_the_rendering_of_its_bench_json() -> None:
    """docs/sweeps.md's generated block is docs/data/sweep_bench.json rendered (a full
    --sweep-only --doc run: the 40-seed cluster, 8 seeds on the workers, results identical)."""
    data = json.loads(bench_sweep.DATA.read_text())
    assert not data['quick'] and data['workers']['seeds'] == 8 and data['workers']['identical']
    assert data['cluster']['seeds'] == bench_sweep.CLUSTER_SEEDS and data['cluster']['identical']
    assert bench_doc.found(bench_sweep.DOC.read_text(), 'sweeps.md') == {'sweep': bench_sweep.render(data)}
    assert bench_sweep.write_doc(data, check=True) is False


@pytest.mark.slow
@pytest.mark.heavy
def test_the_sweep_bench_quick_measures_every_figure(tmp_path: Path) -> None:
    """`scripts/tugdp bench --sweep-only --quick` on a shortened paper: every figure, its
    ratios computed as the doc says, every engine's results identical, rendered."""
    out = tmp_path / 'sweep.json'
    r = subprocess.run([sys.executable, '-m', 'tugdp_dev.bench', '--sweep-only', '--quick', '--scenario',
                        str(short(tmp_path, 250.0)), '--out', str(out)], cwd=ROOT, env=dict(os.environ),
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    b = json.loads(out.read_text())
    t, w = b['task'], b['workers']
    assert t['steps'] == 2500 and t['wall_s'] == min(t['runs_s']) and len(t['runs_s']) == 2
    assert t['real_time_factor'] == pytest.approx(250.0 / t['wall_s'])
    assert sum(s['share'] for s in t['stages'].values()) == pytest.approx(1.0)
    assert set(t['stages']) == set(bench_sweep.STAGES)
    rows = {(x['engine'], x['workers']): x for x in w['rows']}
    assert set(rows) == {('sweep', 1), ('sweep', 2), ('pool', 1), ('pool', 2)} and w['identical']
    for x in rows.values():
        assert x['tasks_per_s'] == pytest.approx(w['seeds'] / x['wall_s']) and x['startup_s'] > 0.0
    rate = {n: rows['sweep', n]['tasks_per_s'] for n in (1, 2)}
    assert w['sweep_efficiency'] == pytest.approx(rate[2] / (2 * rate[1]))
    for n in (1, 2):
        o = w['overhead'][str(n)]
        per = (rows['sweep', n]['wall_s'] - rows['pool', n]['wall_s']) / w['seeds']
        assert o['per_task_s'] == pytest.approx(per)
        assert o['share'] == pytest.approx(per / rows['sweep', n]['task_wall_s_median'])
    c = b['cluster']
    if os.geteuid() == 0 and shutil.which('ip'):
        assert c['identical'] and c['seeds'] == 4 and c['cluster']['engine'].startswith('cluster tcp://10.')
    else:
        assert 'needs root' in c['skipped']
    assert 'sweep: the task' in r.stdout
    bench_sweep.render(b)  # a quick JSON renders too


@pytest.mark.slow
@pytest.mark.heavy
@needs_root
def test_a_two_node_cluster_in_namespaces_gives_the_local_results_and_leaves_nothing(tmp_path: Path) -> None:
    """The head (scheduler, the Monte Carlo's client) and the worker each in a namespace of
    its own, one veth pair: three short seeds equal the same seeds run locally, bit for bit;
    every socket listens on a namespace's own address; after, no namespace and no process of
    it is left, also when the job inside fails."""
    r = bench_sweep.cluster_bench(str(short(tmp_path, 250.0)), 3, tmp_path / 'work')
    assert r['identical'] and r['seeds'] == 3, r
    assert r['cluster']['engine'] == f'cluster {r["address"]} (1 workers)'
    assert r['worker'].startswith(f'tcp://{r["addresses"]["worker"]}:')
    for host, socks in r['listening'].items():
        assert socks and all(s.startswith(r['addresses'][host] + ':') for s in socks), r['listening']
    assert r['traffic']['worker']['tx_bytes'] > 0 and r['namespaces_left'] == [] == r['processes_left']
    assert not hosts_of(os.getpid())
    # an exception inside: the scheduler and the worker killed, the namespaces deleted
    with pytest.raises(RuntimeError, match='job failed'), bench_sweep.two_node_cluster(tmp_path / 'failing') as c:
        inside = [p for host in c.hosts.hosts for p in c.hosts.pids(c.hosts.ns(host))]
        assert len(inside) >= 3  # scheduler, nanny, worker
        raise RuntimeError('job failed')
    assert not hosts_of(os.getpid())
    _, alive = psutil.wait_procs([psutil.Process(p) for p in inside if psutil.pid_exists(p)], timeout=10)
    assert not alive, [p.cmdline() for p in alive]


def hosts_of(pid: int) -> list[str]:
    out = subprocess.run(['ip', 'netns', 'list'], capture_output=True, text=True).stdout.split()
    return [n for n in out if (p := hosts.parse_ns_name(n)) is not None and p[0] == pid]
