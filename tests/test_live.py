"""The live view (`scripts/tugdp run --live`): a Foxglove WebSocket client (live.watch: JSON
advertise and subscribe, binary message frames; subprotocol foxglove.sdk.v1, the Foxglove
SDK's name for foxglove.websocket.v1) takes the run's topics while it runs, and what arrives
is the bag of the same run."""
from __future__ import annotations

import asyncio
import socket
import subprocess
from collections import Counter, defaultdict
from pathlib import Path

import pytest

from tugdp_analysis import live
from tugdp_core import graph

ROOT = Path(__file__).resolve().parent.parent
TUGDP = ROOT / 'scripts' / 'tugdp'
# Written by one node each: the live view must give them in the bag's order
MULTI_WRITER = {'/' + graph.EXIT, '/' + graph.READY}
UNSTAMPED = {'/' + graph.READY, *('/' + t for t in graph.SCENE_ERROR)}


def recorder_ready() -> bytes:
    """The recorder's readiness on system/ready as a raw reader gets it (CDR, padded)."""
    from rclpy.serialization import serialize_message

    from tugdp_msgs.msg import Handshake
    return cdr(serialize_message(Handshake(kind=Handshake.READY, node=graph.RECORDER)))


def cdr(data: bytes) -> bytes:
    """A CDR payload padded with zero bytes to a multiple of 4, as DDS delivers it to a raw
    reader (the recorder writes the bytes it serialised, unpadded)."""
    return data + b'\x00' * (-len(data) % 4)


def bag_messages(bag_dir: Path) -> tuple[dict[str, list[tuple[int, bytes]]], dict[str, tuple[str, str, str]]]:
    from mcap.reader import make_reader
    msgs: dict[str, list[tuple[int, bytes]]] = defaultdict(list)
    schemas: dict[str, tuple[str, str, str]] = {}
    (path,) = bag_dir.glob('*.mcap')
    with path.open('rb') as f:
        for schema, channel, message in make_reader(f).iter_messages(log_time_order=False):
            msgs[channel.topic].append((message.log_time, cdr(message.data)))
            schemas[channel.topic] = (schema.name, schema.encoding, schema.data.decode())
    return msgs, schemas


@pytest.mark.system
def test_the_live_view_serves_the_runs_topics_as_the_bag_records_them(tmp_path: Path) -> None:
    """A paced 30 s `paper` run with --live: every recorded topic is advertised with the bag's
    ros2msg schema and cdr encoding; each topic's messages arrive byte for byte as the bag has
    them, at the bag's log times (stamped types), in the bag's order, with none missing from
    the first that arrived to the end of the run; the server's time follows /clock; and the
    client got most of the run (it connected before the nodes started)."""
    port = live.free_port()
    out = tmp_path / 'run'
    run = subprocess.Popen([str(TUGDP), 'run', '--scenario', 'paper', '--duration', '30', '--live', str(port),
                            '--real-time-factor', '6', '--no-plots', '--out', str(out)],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        seen = asyncio.run(asyncio.wait_for(live.watch(port, lambda: run.poll() is None), timeout=400))
        stdout, err = run.communicate(timeout=120)
    finally:
        if run.poll() is None:
            run.kill()
            run.wait()
    assert run.returncode == 0, stdout + err
    assert f'live view on ws://127.0.0.1:{port}' in err
    bag, schemas = bag_messages(out / 'bag')
    advertised = {ch['topic']: ch for ch in seen['channels'].values()}
    assert set(bag) <= set(advertised), set(bag) - set(advertised)
    for topic, (name, encoding, text) in schemas.items():
        ch = advertised[topic]
        assert (ch['encoding'], ch['schemaName'], ch['schemaEncoding'], ch['schema']) == \
            ('cdr', name, encoding, text), topic
    assert seen['subprotocol'] == live.SUBPROTOCOL
    got = {topic: [(t, cdr(d)) for t, d in msgs] for topic, msgs in seen['got'].items()}
    for topic, messages in bag.items():
        arrived = got.get(topic, [])
        assert arrived, f'{topic}: nothing arrived'
        if topic in MULTI_WRITER:  # every arrival is one of the bag's
            extra = Counter(d for _, d in arrived) - Counter(d for _, d in messages)
            extra.pop(recorder_ready(), None)  # the recorder's own readiness: once (of 5 runs) missing from its own bag
            assert not extra, (topic, list(extra))
            continue
        tail = messages[-len(arrived):]
        if topic in UNSTAMPED:
            assert [d for _, d in arrived] == [d for _, d in tail], topic
        else:
            assert arrived == tail, topic
    steps = len(bag['/' + graph.SHIP_STATE])
    assert steps == 301 and len(got['/' + graph.SHIP_STATE]) >= 0.9 * steps
    clock = [t for t, _ in bag[graph.CLOCK]]
    assert seen['times'] and set(seen['times']) <= set(clock) and seen['times'][-1] == clock[-1]
    assert seen['info'].get('name') == 'tugdp'


@pytest.mark.slow
def test_a_bad_live_port_is_refused_before_any_node_starts(tmp_path: Path) -> None:
    """--live with a port that is not one, or with no nodes on this host's loopback: one line, exit 2."""
    for extra, says in ((['--live', '70000'], '--live 70000: not a TCP port'),
                        (['--live', '--in-process'], '--live serves the topics of nodes')):
        r = subprocess.run([str(TUGDP), 'run', '--duration', '1', '--out', str(tmp_path / 'x'), *extra],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 2 and says in r.stderr, r.stderr
        assert not (tmp_path / 'x' / 'logs').exists()


@pytest.mark.system
def test_a_live_port_in_use_ends_the_run_with_one_line_before_the_nodes(tmp_path: Path) -> None:
    with socket.socket() as busy:
        busy.bind(('127.0.0.1', 0))
        busy.listen()
        port = busy.getsockname()[1]
        r = subprocess.run([str(TUGDP), 'run', '--duration', '1', '--live', str(port), '--no-plots',
                            '--out', str(tmp_path / 'x')], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stderr
    assert f'--live {port}: the live view exited with code 2' in r.stderr and 'cannot serve' in r.stderr, r.stderr
    assert not (tmp_path / 'x' / 'bag').exists()


@pytest.mark.system
def test_a_viewer_offering_the_protocols_old_name_is_served_under_it(tmp_path: Path) -> None:
    """The live node alone (`ros2 run tugdp_analysis live`): a client that offers only
    foxglove.websocket.v1 (Foxglove Studio 1.48, older Lichtblick) gets that name back and the
    server's info and channels; one offering foxglove.sdk.v1 gets that; SIGINT ends it with 0."""
    import json
    import signal

    import websockets

    from tugdp_ros.launcher import executable
    port = live.free_port()
    log = (tmp_path / 'live.log').open('w')
    proc = subprocess.Popen([str(executable('tugdp_analysis', 'live')), '--ros-args', '-p', f'port:={port}'],
                            stdout=log, stderr=subprocess.STDOUT, text=True)

    async def hello(name: str) -> tuple[str | None, list[str]]:
        for _ in range(300):
            try:
                ws = await websockets.connect(f'ws://127.0.0.1:{port}', subprotocols=[name])
                break
            except OSError:
                await asyncio.sleep(0.1)
        async with ws:
            ops = [json.loads(await asyncio.wait_for(ws.recv(), 10))['op'] for _ in range(2)]
            return ws.subprotocol, ops

    try:
        for name in ('foxglove.websocket.v1', live.SUBPROTOCOL):
            assert asyncio.run(hello(name)) == (name, ['serverInfo', 'advertise'])
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=20) == 0, (tmp_path / 'live.log').read_text()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        log.close()


def test_the_docs_give_the_live_views_cost_as_the_bench_measured_it() -> None:
    """docs/visualisation.md's live-view block is its rendering of docs/data/live_bench.json
    (`scripts/tugdp bench --live-only --doc` writes both)."""
    import json

    from tugdp_dev import bench_live
    r = json.loads(bench_live.DATA.read_text())
    assert r['with_ms_per_step'] and r['without_ms_per_step'] and min(r['viewer_ship_states']) > 0
    assert not bench_live.render(r, check=True), 'stale: scripts/tugdp bench --live-only --doc (or render it)'
