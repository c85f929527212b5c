"""The live view: the run's topics served on the Foxglove WebSocket protocol while it runs, for
Foxglove or Lichtblick to connect to (`ws://127.0.0.1:8765`), as `foxglove_bridge` serves a
ROS graph on a full install.

    ros2 run tugdp_analysis live --ros-args -p port:=8765 -p tugs:=4
    scripts/tugdp run --live [PORT]          # starts it before the nodes, paces the run at x1

The server is the Foxglove SDK's (`foxglove-sdk` on PyPI), bound to 127.0.0.1 only; it speaks
the protocol as `foxglove.sdk.v1` (the SDK's name for `foxglove.websocket.v1`, the same
messages). Each recorded topic of the graph with a fleet of `tugs` (from the start), and any
other topic discovery finds (every 0.5 s; /rosout, /parameter_events and the plant's
wall-clock progress aside), is a channel with the bag's own schema (`ros2msg`, the text
rosbag2 writes) and message encoding `cdr`: each message is passed through as the bytes DDS
delivered (a raw subscription, never deserialised), logged at its stamp (sim time; an
unstamped one at the last /clock, the scene's errors at the latest scene stamp served: their
step's, unless they overtook its other scene messages), as the bag logs it. /clock is also
the server's time (capability Time). Off the lockstep: nothing waits for it, and a viewer
that connects late sees the run from then on.

Unless `until_end` is false it ends by itself once the recorder's exit (on system/exit, the
run's last message) have been served, after `linger_s` for the viewers to take the rest.
"""
from __future__ import annotations

import asyncio
import contextlib
import os
import re
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, cast

from tugdp_core import graph
from tugdp_sim import bag

SDK = 'foxglove-sdk==0.30.3'  # the version tested (requirements.lock)
HOST = '127.0.0.1'  # loopback only: the network rule of every tugdp run
DEFAULT_PORT = 8765  # Foxglove's default for a WebSocket connection
NOT_SERVED = ('/rosout', '/parameter_events', '/' + graph.PROGRESS)
DISCOVERY_S = 0.5  # wall time between two looks at the graph's topics
SERVING = 'serving'  # the word of its first line once the server listens
SUBPROTOCOL = 'foxglove.sdk.v1'  # what the SDK's server speaks (foxglove.websocket.v1 renamed)
OLD_SUBPROTOCOL = b'foxglove.websocket.v1'  # the same protocol's first name, which older viewers offer


USAGE = f"""usage: live [--ros-args -p port:=PORT -p tugs:=N -p until_end:=true|false -p linger_s:=S]

Serves a tugdp run's topics on the Foxglove WebSocket protocol at ws://{HOST}:PORT (default
{DEFAULT_PORT}): every recorded topic of a fleet of N tugs (default 4) from the start, others as
they appear; ends once the recorder's exit (system/exit) is served (until_end, default true),
linger_s (default 1 s) later, or at SIGINT/SIGTERM."""


class LiveError(RuntimeError):
    """The live view could not start (its port, its process)."""


class LiveBridge:
    """The server and one raw subscription per served topic, on `node` (an rclpy Node)."""

    def __init__(self, node: Any, port: int, topics: tuple[str, ...] = ()) -> None:
        """Serve `topics` (graph names) from the start: their channels exist before the server
        does, so a viewer gets them all when it connects (a channel advertised while a viewer
        subscribes can be lost to it: seen with the SDK here); discovery adds others later."""
        try:
            import foxglove
            from foxglove.websocket import Capability
        except ImportError:
            raise OSError(f'the live view needs the Python package foxglove-sdk: pip install {SDK}') from None
        self.node = node
        self.foxglove = foxglove
        self.channels: dict[str, Any] = {}
        self.first_field: dict[str, str] = {}
        self.subs: list[Any] = []
        self.clock_ns = 0  # the last /clock (ns of sim time)
        self.scene_ns = 0  # the latest scene step's stamp (its odometry, reference, markers)
        self.served: dict[str, int] = {}  # topic -> messages logged
        self.ended_at: float | None = None  # wall time the recorder's exit was served
        for name in topics:
            self.serve(name if name.startswith('/') else '/' + name, graph.type_of(name))
        try:
            self.relay = Relay(port)  # the public port first: one in use is named before anything starts
        except OSError as exc:
            raise OSError(f'parameter port: cannot serve ws://{HOST}:{port}: {exc.strerror or exc}') from None
        try:  # the SDK's server on a port of its own, behind the relay
            self.server = foxglove.start_server(name='tugdp', host=HOST, port=0, capabilities=[Capability.Time])
        except Exception as exc:  # the SDK's error type is not public
            self.relay.close()
            raise OSError(f'cannot start the Foxglove server: {exc}') from None
        self.relay.start(int(self.server.port))
        self.port = self.relay.port

    def discover(self) -> None:
        """A channel and a subscription for each new topic of the graph."""
        for name, types in self.node.get_topic_names_and_types():
            if name not in self.channels and not name.startswith(NOT_SERVED) and len(types) == 1:
                self.serve(name, types[0])

    def serve(self, name: str, type_name: str) -> None:
        """Topic `name` (fully qualified) of type `type_name` as a channel, from now on."""
        from tugdp_ros import qos
        from tugdp_ros.convert import message_class
        try:
            cls = message_class(type_name)
            schema = bag.message_definition(type_name)
        except (ValueError, OSError, bag.BagError) as exc:
            self.node.get_logger().warning(f'{name}: not served ({exc})')
            self.channels[name] = None
            return
        self.channels[name] = self.foxglove.Channel(
            name, message_encoding='cdr',
            schema=self.foxglove.Schema(name=type_name, encoding='ros2msg', data=schema.encode()))
        self.first_field[name] = bag.first_field(cls)
        self.served[name] = 0
        # the graph's reader QoS (the plant starts no run beside a reader of another): a reader
        # that joins late gets the writers' last samples first
        profile = qos.FLEET_SUB if graph.base_topic(name) in graph.FLEET_TOPICS else qos.SUB
        self.subs.append(self.node.create_subscription(cls, name, self._on(name), profile, raw=True))

    def _on(self, name: str) -> Any:
        from rclpy.serialization import deserialize_message

        from tugdp_msgs.msg import NodeExit
        channel, first = self.channels[name], self.first_field[name]
        clock, scene = name == graph.CLOCK, name.lstrip('/') in graph.AT_SCENE_RATE
        exits, error = name == '/' + graph.EXIT, name.lstrip('/') in graph.SCENE_ERROR

        def log(data: bytes) -> None:
            t = bag.cdr_log_time_ns(data, first)
            if t is None:
                t = self.scene_ns if error else self.clock_ns
            if clock:
                self.clock_ns = t
                self.server.broadcast_time(t)
            elif scene and not error:
                self.scene_ns = max(self.scene_ns, t)
            channel.log(data, log_time=t)
            self.served[name] += 1
            if exits and deserialize_message(data, NodeExit).node == graph.RECORDER:
                self.ended_at = time.monotonic()
        return log

    def close(self) -> None:
        self.relay.close()
        self.server.stop()


class Relay:
    """The live view's public port: 127.0.0.1:`port` relayed to the SDK's server, which speaks
    the protocol under its new name only (`foxglove.sdk.v1`). A viewer that offers only the old
    name (`foxglove.websocket.v1`: Foxglove Studio up to its last open release, Lichtblick
    before December 2025) has it renamed in its handshake and back in the answer, and is served
    too; the two names stand for the same messages. Everything after the handshake passes as is
    (the relay never reads the protocol). Its own thread and asyncio loop."""

    def __init__(self, port: int) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            self.sock.bind((HOST, port))
            self.sock.listen(16)
        except OSError:
            self.sock.close()
            raise
        self.port = int(self.sock.getsockname()[1])
        self.loop = asyncio.new_event_loop()
        self.thread: threading.Thread | None = None
        self.inner = 0

    def start(self, inner: int) -> None:
        self.inner = inner
        ready = threading.Event()

        def run() -> None:
            asyncio.set_event_loop(self.loop)
            self.server = self.loop.run_until_complete(asyncio.start_server(self._client, sock=self.sock))
            ready.set()
            self.loop.run_forever()

        self.thread = threading.Thread(target=run, name='live-relay', daemon=True)
        self.thread.start()
        ready.wait(10.0)

    async def _client(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        upstream: asyncio.StreamWriter | None = None
        try:
            head = await reader.readuntil(b'\r\n\r\n')
            offered = re.search(rb'(?im)^sec-websocket-protocol:(.*)$', head)
            names = {n.strip() for n in offered[1].split(b',')} if offered else set()
            renamed = OLD_SUBPROTOCOL in names and SUBPROTOCOL.encode() not in names
            if renamed:
                head = head[:offered.start(1)] + b' ' + SUBPROTOCOL.encode() + head[offered.end(1):]  # type: ignore[union-attr]
            up_reader, upstream = await asyncio.open_connection(HOST, self.inner)
            upstream.write(head)
            answer = await up_reader.readuntil(b'\r\n\r\n')
            writer.write(answer.replace(SUBPROTOCOL.encode(), OLD_SUBPROTOCOL) if renamed else answer)
            await asyncio.gather(_pipe(reader, upstream), _pipe(up_reader, writer))
        except (OSError, asyncio.IncompleteReadError, asyncio.LimitOverrunError):
            pass
        finally:
            for w in (writer, upstream):
                if w is not None:
                    w.close()

    def close(self) -> None:
        if self.thread is None:
            self.sock.close()
            return

        def stop() -> None:
            self.server.close()
            self.loop.stop()

        self.loop.call_soon_threadsafe(stop)
        self.thread.join(5.0)


async def _pipe(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
    """Bytes from `reader` to `writer` until the end of the stream; then end the writer's side."""
    try:
        while data := await reader.read(1 << 16):
            writer.write(data)
            await writer.drain()
    finally:
        if writer.can_write_eof():
            writer.write_eof()


def main(args: list[str] | None = None) -> int:
    """`ros2 run tugdp_analysis live`: serve until SIGINT/SIGTERM (or the run's end)."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from tugdp_ros.lifecycle import cpu_s, make_executor, teardown
    argv = list(args if args is not None else sys.argv)
    own = argv[1:argv.index('--ros-args')] if '--ros-args' in argv else argv[1:]
    if own:  # its settings are ROS parameters; anything else is a question
        print(USAGE + ('' if set(own) <= {'-h', '--help'} else f'\nlive: unknown arguments {own}'))
        return 0 if set(own) <= {'-h', '--help'} else 2
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node('live')
    port = int(node.declare_parameter('port', DEFAULT_PORT).value)
    tugs = int(node.declare_parameter('tugs', 4).value)  # the fleet whose topics are served from the start
    until_end = bool(node.declare_parameter('until_end', True).value)
    linger_s = float(node.declare_parameter('linger_s', 1.0).value)
    stop: list[int] = []
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, lambda signum, _frame: stop.append(signum))
    executor = make_executor()  # the nodes' (EventsExecutor by default)
    executor.add_node(node)
    bridge: LiveBridge | None = None
    try:
        if not 0 < port < 65536:
            print(f'live: parameter port: {port} is not a TCP port (1 to 65535)', file=sys.stderr, flush=True)
            return 2
        try:
            bridge = LiveBridge(node, port, graph.expand(graph.RECORDED, max(tugs, 0)))
        except OSError as exc:
            print(f'live: {exc}', file=sys.stderr, flush=True)
            return 2
        print(f'live: {SERVING} ws://{HOST}:{bridge.port} (Foxglove WebSocket protocol)', flush=True)
        looked = 0.0
        while not stop:
            if time.monotonic() - looked > DISCOVERY_S:
                bridge.discover()
                looked = time.monotonic()
            executor.spin_once(timeout_sec=0.05)
            if until_end and bridge.ended_at is not None and time.monotonic() - bridge.ended_at > linger_s:
                break
        served = ', '.join(f'{t} {n}' for t, n in sorted(bridge.served.items()) if n)
        print(f'live: served {sum(bridge.served.values())} messages ({served}); cpu_s {cpu_s():.3f}', flush=True)
        return 0
    finally:
        if bridge is not None:
            bridge.close()
        teardown(executor, node, 5.0)


@contextlib.contextmanager
def serving(port: int, tugs: int, log: Path, env: dict[str, str], timeout_s: float = 30.0) -> Iterator[str]:
    """The live view in a process of its own while the block runs (`scripts/tugdp run --live`),
    its output in `log`; yields its URL once it serves. LiveError naming the port (and the log)
    if it cannot serve. At the end it ends by itself (the run's end), or is stopped."""
    from tugdp_ros.launcher import executable
    log.parent.mkdir(parents=True, exist_ok=True)
    cmd = [str(executable('tugdp_analysis', 'live')), '--ros-args', '-p', f'port:={port}', '-p', f'tugs:={tugs}']
    with log.open('wb') as out:
        proc = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, env=dict(env, PYTHONUNBUFFERED='1'),
                                start_new_session=True)
    try:
        end = time.monotonic() + timeout_s
        while SERVING not in log.read_text(errors='replace'):
            if proc.poll() is not None:
                last = log.read_text(errors='replace').strip().splitlines()[-1:] or ['no output']
                raise LiveError(f'--live {port}: the live view exited with code {proc.returncode}: {last[0]} '
                              f'(log: {log})')
            if time.monotonic() > end:
                raise LiveError(f'--live {port}: the live view did not serve within {timeout_s:g} s (log: {log})')
            time.sleep(0.05)
        yield f'ws://{HOST}:{port}'
    finally:
        try:
            proc.wait(timeout=3.0 if proc.poll() is None else 0)
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout=8.0)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()


MESSAGE_DATA, TIME = 0x01, 0x02  # binary opcodes: u32 subscription, u64 log time (ns), payload; u64 time (ns)


async def watch(port: int, alive: Callable[[], bool], connect_s: float = 60.0) -> dict[str, Any]:
    """A viewer of the live view, from the protocol: connect (retrying while `alive()`, at
    most connect_s), subscribe to every channel as it is advertised, and collect until the
    server closes the connection (the run's end). Returns the server's info, the channels by
    id, per topic the (log time (ns), payload) of each message, and the server's times (ns)."""
    import json

    import websockets
    channels: dict[int, dict[str, Any]] = {}
    got: dict[str, list[tuple[int, bytes]]] = {}
    times: list[int] = []
    info: dict[str, Any] = {}
    loop = asyncio.get_running_loop()
    end = loop.time() + connect_s
    while True:
        try:
            ws = await websockets.connect(f'ws://{HOST}:{port}', subprotocols=[cast(Any, SUBPROTOCOL)], max_size=None)
            break
        except OSError:
            if loop.time() > end or not alive():
                raise
            await asyncio.sleep(0.1)
    async with ws:
        try:
            async for frame in ws:
                if isinstance(frame, str):
                    msg = json.loads(frame)
                    if msg['op'] == 'serverInfo':
                        info = msg
                    elif msg['op'] == 'advertise':
                        channels.update({ch['id']: ch for ch in msg['channels']})
                        await ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
                            {'id': ch['id'], 'channelId': ch['id']} for ch in msg['channels']]}))
                elif frame[0] == MESSAGE_DATA:
                    sub, t = struct.unpack_from('<IQ', frame, 1)
                    got.setdefault(channels[sub]['topic'], []).append((t, bytes(frame[13:])))
                elif frame[0] == TIME:
                    times.append(struct.unpack_from('<Q', frame, 1)[0])
        except websockets.ConnectionClosed:
            pass
    return {'info': info, 'channels': channels, 'got': got, 'times': times, 'subprotocol': ws.subprotocol}


def free_port() -> int:
    """A TCP port free on 127.0.0.1 now (for a live view of one's own: the bench, the tests)."""
    with socket.socket() as s:
        s.bind((HOST, 0))
        return int(s.getsockname()[1])


def port_of(text: str) -> int:
    """A --live PORT argument: a TCP port (ValueError naming it otherwise)."""
    if not re.fullmatch(r'\d{1,5}', text) or not 0 < int(text) < 65536:
        raise ValueError(f'--live {text}: not a TCP port (1 to 65535)')
    return int(text)


if __name__ == '__main__':
    sys.exit(main())
