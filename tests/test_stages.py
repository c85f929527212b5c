"""A stage of one's own, one file (tests/peers/lowpass_observer.py, built on tugdp_core.stage
alone), runs in process, as the sweep's task and as a node through --replace, unchanged,
and the three agree: the node run's bag holds, topic by topic, the very messages the
in-process run's stage outputs encode to."""
from __future__ import annotations

import os
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tugdp_core import graph, scenario
from tugdp_core.maths import ssa
from tugdp_sim import bundled, closed_loop, metrics

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / 'tests' / 'peers'))
from lowpass_observer import LowPassObserverStage  # noqa: E402

USER = {'observer': LowPassObserverStage}


@pytest.mark.slow
def test_a_users_stage_runs_in_process_and_as_the_sweeps_task() -> None:
    from tugdp_dev import montecarlo
    sc = bundled.load('dp-tuned').with_values(run__duration_s=300.0)
    run = closed_loop.simulate(sc, seed=7, stages=USER)
    s = run.series
    assert not s['b_hat'].any() and not s['xi_hat'].any()  # the user's observer estimates no bias, no waves
    # its pose is the low-pass filter of the measurement, recomputed here step by step
    wc, h, eta = np.array(sc['observer.omega_c']), float(sc['run.control_period_s']), s['y'][0].copy()
    for k in range(1, 200):
        e = s['y'][k] - eta
        e[2] = ssa(float(e[2]))
        mask = np.array([s['position_valid'][k], s['position_valid'][k], s['heading_valid'][k]], dtype=float)
        eta = eta + (1.0 - np.exp(-wc * h)) * e * mask
        eta[2] = ssa(float(eta[2]))
        assert np.allclose(s['eta_hat'][k], eta, rtol=0.0, atol=1e-12), k
    # the SMC ran on it: the run differs from the bundled observer's
    assert not np.array_equal(s['tau_c'], closed_loop.simulate(sc, seed=7).series['tau_c'])
    # the sweep's task runs the same stage class and gives this run's metrics
    text = scenario.dump(sc)
    assert montecarlo.one(text, sc.name, 7, USER) == {'seed': 7, **metrics.compute(s, sc)}
    assert montecarlo.user_stages(['observer=lowpass_observer:LowPassObserverStage']) == USER
    with pytest.raises(ValueError, match='not a stage class'):
        montecarlo.user_stages(['smc=lowpass_observer:LowPassObserverStage'])


def test_a_stage_reading_what_no_stage_writes_is_refused_naming_it() -> None:
    class Orphan(LowPassObserverStage):
        INPUTS = {'nowhere/topic': object}  # noqa: RUF012
    with pytest.raises(ValueError, match='observer reads nowhere/topic, which no stage of the run writes'):
        closed_loop.simulate(bundled.load('paper'), duration_s=1.0, stages={'observer': Orphan})


@pytest.mark.system
def test_a_users_stage_runs_as_a_node_and_equals_its_in_process_run(tmp_path: Path) -> None:
    from rclpy.serialization import deserialize_message

    from tugdp_ros import codecs
    from tugdp_ros.convert import message_class
    from tugdp_sim import bag
    out = tmp_path / 'node'
    peer = ROOT / 'tests' / 'peers' / 'lowpass_observer.py'
    command = (f'exec {shlex.quote(sys.executable)} {shlex.quote(str(peer))} --ros-args -r __node:=$TUGDP_NODE '
               '--params-file $TUGDP_PARAMS_FILE')
    r = subprocess.run([sys.executable, '-m', 'tugdp_dev.run', '--scenario', 'dp-tuned', '--seed', '7',
                        '--duration', '20', '--no-plots', '--out', str(out), '--replace',
                        f'observer=sh -c {shlex.quote(command)}'], cwd=ROOT, env=dict(os.environ), text=True,
                       capture_output=True, timeout=240)
    assert r.returncode == 0, r.stderr[-3000:]
    run = closed_loop.simulate(bundled.load('dp-tuned'), seed=7, duration_s=20.0, stages=USER, keep=True)
    assert run.values is not None
    h_ns = graph.period_ns(0.1)
    for topic in closed_loop.DATA:
        got = [deserialize_message(m.data, message_class(m.type)) for m in bag.read(out / 'bag', ['/' + topic])]
        want = [codecs.codec(topic).encode(k * h_ns, v) for k, v in enumerate(run.values[topic])]
        assert len(got) == len(want), topic
        for k, (a, b) in enumerate(zip(got, want, strict=True)):
            assert repr(a) == repr(b), (topic, k)
