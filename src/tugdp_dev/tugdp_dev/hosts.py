"""`scripts/tugdp run --layout hosts`: the node graph on "hosts", each a Linux network
namespace of its own, joined through one more namespace holding a Linux bridge (the switch):
the ship's two, the shore, and a vessel per tug.

    host (namespace tugdp<pid>-<host>)                        link                switch (tugdp<pid>-switch)
    ship    plant, sensors (or drivers)                       eth0 .1 --veth-- port ship    -+
    bridge  (navsat,) observer, guidance, smc, allocator,     eth0 .2 --veth-- port bridge  -+
            consequence
    shore   recorder (and the launcher's progress relay)      eth0 .3 --veth-- port shore   -+- br0
    tug_1   tug_1                                             eth0 .4 --veth-- port tug_1   -+
    ...     (one per tug of the scenario)                                                    -+

A scenario can put tc netem delay and loss on a tug's link (links.netem_delay_ms,
links.netem_loss_pct: every packet its vessel sends) and cut it mid-run (links.cut_from_s,
links.cut_until_s: its veth down, then up, at those sim times, played by the launcher on
/clock): the plant counts the tug lost, and it joins again once its link is back.

The hosts share a private /24 (10.192.0.0/10 space, picked from the launcher's pid) that
exists only inside them: each host has loopback, its veth `eth0` with one address, the
subnet's own route and the multicast route (discovery), nothing else; the switch has no
address at all. No namespace is joined to the root namespace, none has a default route, and
no real interface ever enters one: the root namespace and everything in it stay on loopback.

Each host's nodes discover over UDPv4 only (a Fast DDS profile written for the run: no
shared-memory transport, no data sharing, which would cross namespaces on one machine),
bound to the host's veth address. Loopback is not needed: a datagram to a host's own address
is delivered inside that host, as on a real machine. ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET
and the run's ROS_DOMAIN_ID inside.

Namespaces are named `tugdp<pid>-<role>` (pid: the launcher's), so that a later start
removes those of a launcher that died without cleaning up. Leaving the context (normally,
on an exception, KeyboardInterrupt, or SIGTERM when nobody else handles it) kills every
process left in the namespaces and deletes them.

The same machinery makes hosts for processes that are not nodes (`Hosts(..., ros=False)`):
the sweep bench's two-node Dask cluster, a head and a worker joined by one veth pair
(`switch=False`), under the same names, subnet, isolation and cleanup.
"""
from __future__ import annotations

import contextlib
import functools
import ipaddress
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import FrameType
from typing import Any, TypedDict

from tugdp_core import graph, scenario
from tugdp_dev import checkout
from tugdp_dev.procs import alive
from tugdp_ros import launcher, relay, transport
from tugdp_ros.faults import ClockAction

# Which nodes run on which host; every node of the graph on exactly one, and each tug on a
# vessel of its own (host tug_i, `fleet_hosts`). The sensors' drivers (sensors.output
# navsatfix) sit with the receivers on the ship, their converter on the bridge's DP computer.
HOSTS: dict[str, tuple[str, ...]] = {
    'ship': ('plant', 'sensors', 'drivers'),
    'bridge': ('navsat', 'observer', 'guidance', 'smc', 'allocator', 'consequence'),
    'shore': ('recorder',),
}
SWITCH = 'switch'  # the namespace holding the Linux bridge, not a host
LISTENER_HOST = 'shore'  # where the launcher's progress relay listens
PREFIX = 'tugdp'
LINK = 'eth0'  # each host's veth, inside its namespace (interface names are per namespace)
BRIDGE_DEVICE = 'br0'
MULTICAST = '224.0.0.0/4'
SPACE = ipaddress.IPv4Network('10.192.0.0/10')  # 16384 /24s to pick a run's subnet from
FASTDDS_NS = transport.FASTDDS_NS
_NAME = re.compile(rf'^{PREFIX}(\d+)-([a-z0-9_]+)$')

Progress = Callable[[float, float, float, int], None]


class HostsError(RuntimeError):
    """The hosts layout cannot be set up here; the message says why in one line."""


def ns_name(pid: int, role: str) -> str:
    return f'{PREFIX}{pid}-{role}'


def parse_ns_name(name: str) -> tuple[int, str] | None:
    """(launcher pid, role) of one of our namespace names, None for any other name."""
    m = _NAME.match(name)
    return (int(m.group(1)), m.group(2)) if m else None


def check_usable(euid: int | None = None, path: str | None = None) -> str:
    """The `ip` executable; HostsError unless we are root and iproute2 is installed."""
    euid = os.geteuid() if euid is None else euid
    if euid != 0:
        raise HostsError(f'--layout hosts makes network namespaces and needs root (running as uid {euid})')
    ip = shutil.which('ip', path=path)
    if ip is None:
        raise HostsError('--layout hosts needs iproute2: no `ip` executable on PATH')
    return ip


def pick_subnet(pid: int, taken: Iterable[ipaddress.IPv4Network]) -> ipaddress.IPv4Network:
    """The run's /24: the one of SPACE its pid points at, or the next that overlaps nothing taken."""
    taken = [t for t in taken if t.prefixlen > 0]  # a default route overlaps everything
    n = SPACE.num_addresses // 256
    for k in range(n):
        index = (pid + k) % n
        net = ipaddress.IPv4Network((int(SPACE.network_address) + 256 * index, 24))
        if not any(net.overlaps(t) for t in taken):
            return net
    raise HostsError(f'every /24 of {SPACE} is in use on this machine')


def host_profile(base: Path, address: str) -> str:
    """Fast DDS profile of one host (tugdp_ros.transport.udp_profile); HostsError naming a bad base."""
    try:
        return transport.udp_profile(base, address)
    except ValueError as exc:
        raise HostsError(str(exc)) from None


@dataclass(frozen=True)
class NetLink:
    """The network under a tug's radio link in this layout (its veth): tc netem delay and
    loss, and a cut (link down at cut_from_s of sim time, up at cut_until_s; none if not after)."""

    delay_ms: float = 0.0
    loss_pct: float = 0.0
    cut_from_s: float = 0.0
    cut_until_s: float = 0.0

    @property
    def netem(self) -> bool:
        return self.delay_ms > 0.0 or self.loss_pct > 0.0

    @property
    def cut(self) -> bool:
        return self.cut_until_s > self.cut_from_s


def net_links(v: scenario.Scenario) -> dict[str, NetLink]:
    """Each tug's NetLink from scenario values (links.netem_*, links.cut_*), by host name, if any is set."""
    def entry(values: Sequence[float], i: int) -> float:
        return float(values[0] if len(values) == 1 else values[i - 1])
    out = {}
    for i in range(1, len(v['tugs.contact_x_m']) + 1):
        link = NetLink(entry(v['links.netem_delay_ms'], i), entry(v['links.netem_loss_pct'], i),
                       entry(v['links.cut_from_s'], i), entry(v['links.cut_until_s'], i))
        if link.netem or link.cut:
            out[f'tug_{i}'] = link
    return out


def fleet_hosts(n: int) -> dict[str, tuple[str, ...]]:
    """A host (a vessel) per tug: host tug_i runs tug_i."""
    return {name: (name,) for name in graph.fleet_names(n)}


class Hosts:
    """The namespaces of one run (a context manager); `placement` says how to start a node
    on its host, `progress_listener` makes the launcher's listener (a relay on a host).

    With `ros` False the hosts are for processes other than the graph's nodes (a Dask
    scheduler and worker: tugdp_dev.bench_sweep): no node is placed, no Fast DDS profile
    or multicast route is made, no host must be the listener's; `exec_prefix` starts a
    process on one. With `switch` False exactly two hosts are joined by one veth pair, with
    no switch namespace between them."""

    def __init__(self, out: Path, env: Mapping[str, str] | None = None, pid: int | None = None,
                 hosts: Mapping[str, tuple[str, ...]] = HOSTS, tugs: int = 0,
                 links: Mapping[str, NetLink] | None = None, ros: bool = True, switch: bool = True,
                 output: str = graph.DEFAULT_OUTPUT) -> None:
        self.ros, self.switch = ros, switch
        if ros:  # the rows of this run's sensors.output only (and its tugs)
            rows = graph.nodes(output)
            hosts = {h: tuple(n for n in names if n in rows or graph.tug_of(n))
                     for h, names in {**hosts, **fleet_hosts(tugs)}.items()}
        elif tugs or any(hosts.values()):
            raise HostsError('hosts not for the ROS graph place no node and no tug')
        self.links = dict(links or {})
        if set(self.links) - set(hosts):
            raise HostsError(f'hosts layout: network faults for hosts it lacks: {sorted(set(self.links) - set(hosts))}')
        if ros:
            placed = [n for names in hosts.values() for n in names]
            nodes = graph.start_order(tugs, output)
            missing = sorted(set(nodes) - set(placed))
            extra = sorted({n for n in placed if n not in nodes or placed.count(n) > 1})
            if missing or extra:
                raise HostsError(f'hosts layout: nodes unplaced: {missing or "none"}; unknown or placed twice: '
                                 f'{extra or "none"}')
        if SWITCH in hosts or (ros and LISTENER_HOST not in hosts):
            raise HostsError(f'hosts layout: a host may not be called {SWITCH!r}, and {LISTENER_HOST!r} must exist')
        if not switch and len(hosts) != 2:
            raise HostsError(f'hosts without a switch: one veth pair joins exactly two hosts, not {len(hosts)}')
        if bad := sorted(h for h in hosts if not re.fullmatch(r'[a-z0-9_]{1,15}', h)):
            raise HostsError(f'hosts: names of lower-case letters, digits and _, at most 15 (an interface name): {bad}')
        self.out = out
        self.env = dict(os.environ if env is None else env)
        self.pid = os.getpid() if pid is None else pid
        self.hosts = dict(hosts)
        self.host_of = {n: h for h, names in hosts.items() for n in names}
        self.ip = 'ip'
        self.subnet = ipaddress.IPv4Network('0.0.0.0/32')
        self.addresses: dict[str, str] = {}
        self.profiles: dict[str, Path] = {}
        self.created: list[str] = []
        self._old_sigterm: Callable[[int, FrameType | None], Any] | int | None = None  # signal.signal's

    # -- names and placement --------------------------------------------------------------

    def ns(self, role: str) -> str:
        return ns_name(self.pid, role)

    def host_env(self, host: str) -> dict[str, str]:
        """What changes in a process's environment on `host`."""
        return {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET', 'FASTRTPS_DEFAULT_PROFILES_FILE': str(self.profiles[host]),
                'ROS_DOMAIN_ID': self.env.get('ROS_DOMAIN_ID', '0'), 'TUGDP_HOST': host}

    def exec_prefix(self, host: str) -> list[str]:
        """The command prefix that runs a process on `host` (inside its namespace, this environment)."""
        return [self.ip, 'netns', 'exec', self.ns(host)]

    def placement(self, node: str) -> tuple[list[str], dict[str, str]]:
        """Command prefix and environment changes that start `node` on its host."""
        host = self.host_of.get(node)
        if host is None:
            raise HostsError(f'hosts layout: node {node!r} is on no host')
        return self.exec_prefix(host), self.host_env(host)

    def progress_listener(self, progress: Progress | None, clock: bool = False) -> relay.RelayedProgress:
        prefix, extra = [self.ip, 'netns', 'exec', self.ns(LISTENER_HOST)], self.host_env(LISTENER_HOST)
        log = self.out / 'logs' / 'progress-relay.log'
        log.parent.mkdir(parents=True, exist_ok=True)
        return relay.RelayedProgress([*prefix, *relay.command(clock)], dict(self.env, **extra), log, progress,
                                     f'on host {LISTENER_HOST}')

    def describe(self) -> str:
        if not self.ros:
            hosts = '; '.join(f'{h} {self.addresses[h]}' for h in self.hosts)
            return f'hosts on {self.subnet} (network namespaces {PREFIX}{self.pid}-*): {hosts}'
        hosts = '; '.join(f'{h} {self.addresses[h]} ({", ".join(names)})' for h, names in self.hosts.items())
        return (f'hosts on {self.subnet} (network namespaces {PREFIX}{self.pid}-*, UDPv4 only, '
                f'ROS_DOMAIN_ID={self.env.get("ROS_DOMAIN_ID")}): {hosts}')

    # -- life -----------------------------------------------------------------------------

    def __enter__(self) -> Hosts:
        self.ip = check_usable()
        if threading.current_thread() is threading.main_thread() and \
                signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:  # `kill <launcher>` still cleans up
            self._old_sigterm = signal.signal(signal.SIGTERM, _raise_interrupt)
        try:
            self.remove_stale()
            self.subnet = pick_subnet(self.pid, self._taken())
            self._create()
        except BaseException:
            self._leave()
            raise
        return self

    def __exit__(self, *_exc: object) -> None:
        self._leave()

    def _leave(self) -> None:
        main = threading.current_thread() is threading.main_thread()  # only it may set handlers
        old = {s: signal.signal(s, signal.SIG_IGN) for s in (signal.SIGINT, signal.SIGTERM) if main}  # finish cleaning
        try:
            self._record_traffic()
            for ns in reversed(self.created):
                self._delete(ns)
            self.created.clear()
        finally:
            for s, h in old.items():
                signal.signal(s, h)
            if self._old_sigterm is not None:
                signal.signal(signal.SIGTERM, self._old_sigterm)
                self._old_sigterm = None

    def _run(self, *args: str, check: bool = True) -> str:
        p = subprocess.run([self.ip, *args], capture_output=True, text=True)
        if check and p.returncode != 0:
            raise HostsError(f'`ip {" ".join(args)}` failed: {p.stderr.strip() or p.returncode}')
        return p.stdout

    def namespaces(self) -> list[str]:
        return [line.split()[0] for line in self._run('netns', 'list').splitlines() if line.strip()]

    def remove_stale(self) -> list[str]:
        """Delete the namespaces of launchers no longer alive; returns their names."""
        stale = [ns for ns in self.namespaces()
                 if (p := parse_ns_name(ns)) is not None and p[0] != self.pid and not alive(p[0])]
        for ns in stale:
            self._delete(ns)
        if stale:
            print(f'tugdp run: removed {len(stale)} namespaces of launchers no longer running: {" ".join(stale)}',
                  file=sys.stderr, flush=True)
        return stale

    def _taken(self) -> list[ipaddress.IPv4Network]:
        """Networks in use: the root namespace's addresses and routes, other runs' subnets."""
        taken = []
        for line in self._run('-4', '-o', 'addr', 'show').splitlines():
            fields = line.split()
            if 'inet' in fields:
                taken.append(ipaddress.IPv4Interface(fields[fields.index('inet') + 1]).network)
        for line in self._run('-4', 'route', 'show', 'table', 'all').splitlines():
            fields = line.split()
            dest = fields[1] if fields and fields[0] in ('local', 'broadcast', 'unicast', 'multicast') else fields[0]
            with contextlib.suppress(ValueError, IndexError):
                taken.append(ipaddress.IPv4Network(dest, strict=False))
        for ns in self.namespaces():
            if parse_ns_name(ns) is not None:
                for line in self._run('-n', ns, '-4', '-o', 'addr', 'show', check=False).splitlines():
                    fields = line.split()
                    if 'inet' in fields:
                        taken.append(ipaddress.IPv4Interface(fields[fields.index('inet') + 1]).network)
        return taken

    def _create(self) -> None:
        hosts = list(self.hosts)
        for role in [SWITCH, *hosts] if self.switch else hosts:
            self._run('netns', 'add', self.ns(role))
            self.created.append(self.ns(role))
        for host in hosts:
            self._run('-n', self.ns(host), 'link', 'set', 'lo', 'up')
        sw = self.ns(SWITCH)
        if self.switch:
            # no IGMP snooping: the bridge floods discovery multicast to every port, as a plain switch
            self._run('-n', sw, 'link', 'add', BRIDGE_DEVICE, 'type', 'bridge', 'mcast_snooping', '0')
            self._run('-n', sw, 'link', 'set', BRIDGE_DEVICE, 'addrgenmode', 'none')
        else:  # one pair, an end in each host: it never exists in the root namespace
            self._run('-n', self.ns(hosts[0]), 'link', 'add', LINK, 'type', 'veth', 'peer', 'name', LINK,
                      'netns', self.ns(hosts[1]))
        self.profiles_dir().mkdir(parents=True, exist_ok=True)
        base = Path(self.env.get('FASTRTPS_DEFAULT_PROFILES_FILE')
                    or checkout.ROOT / 'scripts' / 'tugdp_env' / 'fastdds_profile.xml')
        for i, host in enumerate(hosts, start=1):
            ns = self.ns(host)
            address = str(self.subnet.network_address + i)
            if self.switch:
                # both ends made inside their namespaces: the pair never exists in the root namespace
                self._run('-n', sw, 'link', 'add', host, 'type', 'veth', 'peer', 'name', LINK, 'netns', ns)
                self._run('-n', sw, 'link', 'set', host, 'addrgenmode', 'none')
            self._run('-n', ns, 'link', 'set', LINK, 'addrgenmode', 'none')  # no IPv6 link-local
            if self.switch:
                self._run('-n', sw, 'link', 'set', host, 'master', BRIDGE_DEVICE)
                self._run('-n', sw, 'link', 'set', host, 'up')
            self._run('-n', ns, 'addr', 'add', f'{address}/{self.subnet.prefixlen}', 'dev', LINK)
            self._run('-n', ns, 'link', 'set', LINK, 'up')
            self.addresses[host] = address
            if self.ros:  # DDS discovery: the multicast route and a profile bound to the host's address
                self._run('-n', ns, 'route', 'add', MULTICAST, 'dev', LINK)
                self.profiles[host] = self.profiles_dir() / f'{host}.xml'
                self.profiles[host].write_text(host_profile(base, address))
        if self.switch:
            self._run('-n', sw, 'link', 'set', BRIDGE_DEVICE, 'up')
        for host, link in self.links.items():
            if link.netem:
                self._netem(host, link)
        (self.profiles_dir() / 'layout.json').write_text(json.dumps(
            {'subnet': str(self.subnet), 'pid': self.pid,
             'hosts': {h: {'namespace': self.ns(h), 'address': self.addresses[h], 'nodes': list(names)}
                       for h, names in self.hosts.items()}}, indent=2) + '\n')

    def _netem(self, host: str, link: NetLink) -> None:
        """tc netem on a tug's veth, inside its namespace (delay and loss of every packet it sends)."""
        tc = shutil.which('tc') or '/usr/sbin/tc'
        cmd = [self.ip, 'netns', 'exec', self.ns(host), tc, 'qdisc', 'add', 'dev', LINK, 'root', 'netem']
        cmd += ['delay', f'{link.delay_ms:g}ms'] if link.delay_ms > 0.0 else []
        cmd += ['loss', f'{link.loss_pct:g}%'] if link.loss_pct > 0.0 else []
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            raise HostsError(f'hosts layout: {host}: `{" ".join(cmd[4:])}` failed: {p.stderr.strip()} (tc netem needs '
                             "the kernel's sch_netem qdisc)")

    def set_link(self, host: str, up: bool) -> None:
        """A tug's link down (cut) or up again (with its multicast route, which went with it)."""
        ns = self.ns(host)
        self._run('-n', ns, 'link', 'set', LINK, 'up' if up else 'down')
        if up:
            self._run('-n', ns, 'route', 'replace', MULTICAST, 'dev', LINK)
        print(f'tugdp run: hosts: {host}\'s link {"up again" if up else "cut (down)"}', file=sys.stderr, flush=True)

    def actions(self) -> list[ClockAction]:
        """The cuts of the run: each tug's link down, then up, at their sim times."""
        out = []
        for host, link in sorted(self.links.items()):
            if link.cut:
                down, up = functools.partial(self.set_link, host, False), functools.partial(self.set_link, host, True)
                out += [ClockAction(link.cut_from_s, f'{host} link down', down),
                        ClockAction(link.cut_until_s, f'{host} link up', up)]
        return out

    def profiles_dir(self) -> Path:
        return self.out / 'hosts'

    def pids(self, ns: str) -> list[int]:
        return [int(p) for p in self._run('netns', 'pids', ns, check=False).split() if p.isdigit()]

    def _delete(self, ns: str) -> None:
        """Kill every process in `ns`, then delete it (its veths go with it)."""
        end = time.monotonic() + 5.0
        while (pids := self.pids(ns)) and time.monotonic() < end:
            for pid in pids:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(pid, signal.SIGKILL)
            time.sleep(0.05)
        p = subprocess.run([self.ip, 'netns', 'delete', ns], capture_output=True, text=True)
        if p.returncode != 0 and ns in self.namespaces():
            print(f'tugdp run: warning: could not delete network namespace {ns}: {p.stderr.strip()}',
                  file=sys.stderr, flush=True)

    def _record_traffic(self) -> None:
        """Bytes and packets through each host's link, into hosts/traffic.json."""
        if not self.addresses:
            return
        traffic = {}
        for host in self.hosts:
            out = self._run('-n', self.ns(host), '-s', '-j', 'link', 'show', LINK, check=False)
            with contextlib.suppress(ValueError, IndexError, KeyError):
                stats = json.loads(out)[0]['stats64']
                traffic[host] = {f'{d}_{k}': int(stats[d][k]) for d in ('rx', 'tx') for k in ('bytes', 'packets')}
        with contextlib.suppress(OSError):
            (self.profiles_dir() / 'traffic.json').write_text(json.dumps(traffic, indent=2) + '\n')


def _raise_interrupt(_signum: int, _frame: FrameType | None) -> None:
    raise KeyboardInterrupt


class Placed(TypedDict, total=False):
    """What a layout that places the nodes elsewhere adds to launcher.run_nodes' arguments."""
    placement: launcher.Placement
    make_listener: launcher.MakeListener
    actions: list[ClockAction]


@contextlib.contextmanager
def layout(out: Path) -> Iterator[Placed]:
    """run.py's layout hook: the keyword arguments of launcher.run_nodes for this layout."""
    from tugdp_sim import launching
    sc = launching.load(str(out / 'scenario.yaml'))
    with Hosts(out, tugs=launcher.fleet_of(out / 'params.yaml'), links=net_links(sc),
               output=sc['sensors.output']) as hosts:
        print(f'tugdp run: {hosts.describe()}; progress relayed from {LISTENER_HOST}; `scripts/tugdp topics` '
              'cannot join from the root namespace', file=sys.stderr, flush=True)
        yield {'placement': hosts.placement, 'make_listener': hosts.progress_listener, 'actions': hosts.actions()}
