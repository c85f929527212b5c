"""The launcher's progress listener is a relay process (tugdp_ros.relay): whatever its DDS
participant does at the end, closing it ends within a bound, so the launcher never hangs."""
from __future__ import annotations

import os
import signal
import sys
import time
from pathlib import Path

import pytest

from tugdp_ros import relay

ROOT = Path(__file__).resolve().parent.parent


def wait_for(path: Path, text: str, timeout_s: float = 60.0) -> None:
    end = time.monotonic() + timeout_s
    while not (path.exists() and text in path.read_text()):
        assert time.monotonic() < end, f'{text!r} not in {path} within {timeout_s:g} s'
        time.sleep(0.05)


@pytest.mark.system
def test_a_relay_whose_node_hangs_at_close_is_ended_by_its_guard(tmp_path: Path) -> None:
    """The node's close spins holding the GIL: the relay's SIGALRM guard dumps its stacks and
    ends it (status -SIGALRM) within CLOSE_S of the launcher's SIGINT, before any kill."""
    log = tmp_path / 'relay.log'
    listener = relay.RelayedProgress([sys.executable, str(ROOT / 'tests' / 'peers' / 'hang_relay.py')],
                                     dict(os.environ), log, None)
    wait_for(log, 'LISTENING')
    t0 = time.monotonic()
    listener.close()
    took_s = time.monotonic() - t0
    assert listener.proc.returncode == -signal.SIGALRM, log.read_text()[-2000:]
    assert relay.CLOSE_S - 0.1 <= took_s < relay.CLOSE_S + 1.0, took_s
    text = log.read_text()
    assert 'most recent call first' in text and 'in close' in text and 'in relay' in text, text[-2000:]


@pytest.mark.slow
def test_a_relay_that_ignores_sigint_is_killed_a_second_after_its_bound(tmp_path: Path) -> None:
    log = tmp_path / 'relay.log'
    stubborn = ('import signal, sys, time; signal.signal(signal.SIGINT, signal.SIG_IGN); '
                'print("UP", file=sys.stderr, flush=True); time.sleep(600)')
    listener = relay.RelayedProgress([sys.executable, '-c', stubborn], dict(os.environ), log, None)
    wait_for(log, 'UP')
    t0 = time.monotonic()
    listener.close()
    took_s = time.monotonic() - t0
    assert listener.proc.returncode == -signal.SIGKILL
    assert relay.CLOSE_S + 1.0 <= took_s < relay.CLOSE_S + 3.0, took_s


def test_a_relay_that_ends_early_is_named_with_its_log(tmp_path: Path) -> None:
    log = tmp_path / 'relay.log'
    listener = relay.RelayedProgress([sys.executable, '-c', 'raise SystemExit(3)'], dict(os.environ), log, None,
                                     'on host shore')
    with pytest.raises(relay.RelayError, match=rf'progress relay \(on host shore\) exited with code 3 \(log: '
                                               rf'{log}\)'):
        for _ in range(100):
            listener.spin(0.1)
    listener.close()
