"""`scripts/tugdp run --layout hosts`: the node graph on three network namespaces as hosts
(tugdp_dev.hosts). The run's bag equals the processes layout's; the nodes announce only
addresses of the hosts' private subnet; every namespace is gone after the run, after SIGINT,
after a node is killed and after SIGTERM; stale ones of a dead launcher are removed."""
from __future__ import annotations

import contextlib
import ipaddress
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from conftest import ROOT
from waits import Lines, until

from tugdp_core import graph
from tugdp_dev import hosts

TUGDP = ROOT / 'scripts' / 'tugdp'
SNIFFER = Path(__file__).parent / 'peers' / 'rtps_sniffer.py'
ROOT_AND_IP = os.geteuid() == 0 and shutil.which('ip') is not None
needs_root = pytest.mark.skipif(not ROOT_AND_IP, reason='network namespaces need root and iproute2')


def namespaces() -> list[str]:
    out = subprocess.run(['ip', 'netns', 'list'], capture_output=True, text=True, check=True).stdout
    return [line.split()[0] for line in out.splitlines() if line.strip()]


def of_launcher(pid: int) -> list[str]:
    return [ns for ns in namespaces() if (p := hosts.parse_ns_name(ns)) is not None and p[0] == pid]


def dead_pid() -> int:
    p = subprocess.Popen(['true'])
    p.wait()
    return p.pid


# -- without namespaces --------------------------------------------------------------------

def test_namespace_names_carry_the_launchers_pid_and_interface_names_fit() -> None:
    pid_max = int(Path('/proc/sys/kernel/pid_max').read_text())
    for role in (*hosts.HOSTS, hosts.SWITCH):
        name = hosts.ns_name(pid_max, role)
        assert hosts.parse_ns_name(name) == (pid_max, role)
        assert role in name and str(pid_max) in name
    assert hosts.parse_ns_name('other-ship') is None and hosts.parse_ns_name('tugdpx-ship') is None
    # interface names live in the namespaces (host veths, switch ports, the bridge): <= 15 chars (IFNAMSIZ - 1)
    assert all(len(n) <= 15 for n in (hosts.LINK, hosts.BRIDGE_DEVICE, *hosts.HOSTS))


def test_every_node_is_on_exactly_one_host(tmp_path: Path) -> None:
    placed = [n for names in {**hosts.HOSTS, **hosts.fleet_hosts(6)}.values() for n in names]
    assert sorted(placed) == sorted(set(graph.start_order(6)) | set(graph.start_order(6, 'navsatfix')))
    assert hosts.fleet_hosts(2) == {'tug_1': ('tug_1',), 'tug_2': ('tug_2',)}  # a vessel each
    with pytest.raises(hosts.HostsError, match=r"unplaced: \['recorder'\]"):
        hosts.Hosts(tmp_path, hosts={'ship': ('plant', 'sensors'), 'shore': hosts.HOSTS['bridge']})
    with pytest.raises(hosts.HostsError, match=r"unknown or placed twice: \['tug_2'\]"):
        hosts.Hosts(tmp_path, hosts={**hosts.HOSTS, 'spare': ('tug_2',)}, tugs=2)


def test_the_subnet_is_private_follows_the_pid_and_avoids_networks_in_use() -> None:
    a, b = hosts.pick_subnet(4242, []), hosts.pick_subnet(4243, [])
    assert a.prefixlen == b.prefixlen == 24 and a != b
    assert a.is_private and a.subnet_of(hosts.SPACE) and b.subnet_of(hosts.SPACE)
    assert hosts.pick_subnet(4242, []) == a  # deterministic
    default = ipaddress.IPv4Network('0.0.0.0/0')
    moved = hosts.pick_subnet(4242, [a, default])
    assert moved != a and not moved.overlaps(a)
    with pytest.raises(hosts.HostsError, match='in use'):  # a real 10/8 leaves no room
        hosts.pick_subnet(1, [ipaddress.IPv4Network('10.0.0.0/8')])


def test_not_root_or_no_ip_is_one_line_and_exit_2(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(hosts.HostsError, match=r'needs root \(running as uid 1000\)'):
        hosts.check_usable(euid=1000)
    with pytest.raises(hosts.HostsError, match='no `ip` executable'):
        hosts.check_usable(euid=0, path=str(tmp_path))
    from tugdp_dev import run
    monkeypatch.setattr(hosts.os, 'geteuid', lambda: 1000)
    assert run.main(['--layout', 'hosts', '--duration', '1', '--no-plots', '--out', str(tmp_path / 'r')]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count('\n') == 0 and 'needs root' in err, err
    assert run.main(['--layout', 'hosts', '--in-process', '--out', str(tmp_path / 'i')]) == 2
    assert 'run none' in capsys.readouterr().err
    assert run.main(['--layout', 'hosts', '--replace', 'smc=true', '--out', str(tmp_path / 'x')]) == 2
    assert '--replace is not supported with --layout hosts' in capsys.readouterr().err


def test_a_hosts_profile_is_udpv4_only_on_the_hosts_address_and_keeps_the_base() -> None:
    base = ROOT / 'scripts' / 'tugdp_env' / 'fastdds_profile.xml'
    root = ET.fromstring(hosts.host_profile(base, '10.200.3.2'))
    ns = {'f': hosts.FASTDDS_NS}
    (udp,) = root.findall('f:transport_descriptors/f:transport_descriptor', ns)
    assert udp.findtext('f:type', namespaces=ns) == 'UDPv4'
    assert [a.text for a in udp.findall('f:interfaceWhiteList/f:address', ns)] == ['10.200.3.2']
    (participant,) = root.findall("f:participant[@is_default_profile='true']", ns)
    assert participant.findtext('f:rtps/f:useBuiltinTransports', namespaces=ns) == 'false'
    assert [t.text for t in participant.findall('f:rtps/f:userTransports/f:transport_id', ns)] == \
        [udp.findtext('f:transport_id', namespaces=ns)]
    for kind in ('data_writer', 'data_reader'):
        (e,) = root.findall(f"f:{kind}[@is_default_profile='true']", ns)
        assert e.findtext('f:qos/f:data_sharing/f:kind', namespaces=ns) == 'OFF'
    assert root.findtext("f:data_writer/f:times/f:heartbeatPeriod/f:nanosec", namespaces=ns) == '50000000'


# -- namespaces, no ROS --------------------------------------------------------------------

@pytest.mark.slow
@needs_root
def test_the_hosts_are_joined_only_to_each_other(tmp_path: Path) -> None:
    before = subprocess.run(['ip', '-br', 'link'], capture_output=True, text=True).stdout
    with hosts.Hosts(tmp_path) as h:
        assert set(of_launcher(os.getpid())) == {h.ns(r) for r in (*hosts.HOSTS, hosts.SWITCH)}
        assert subprocess.run(['ip', '-br', 'link'], capture_output=True, text=True).stdout == before
        for host in hosts.HOSTS:
            routes = subprocess.run(['ip', '-n', h.ns(host), '-4', 'route', 'show'], capture_output=True,
                                    text=True).stdout.splitlines()
            assert sorted(r.split()[0] for r in routes) == sorted([str(h.subnet), hosts.MULTICAST]), routes
            assert all('via' not in r for r in routes)
            v6 = subprocess.run(['ip', '-n', h.ns(host), '-6', 'addr', 'show', 'dev', hosts.LINK],
                                capture_output=True, text=True).stdout
            assert 'inet6' not in v6
            assert ipaddress.IPv4Address(h.addresses[host]) in h.subnet
        switch = subprocess.run(['ip', '-n', h.ns(hosts.SWITCH), '-o', 'addr', 'show'], capture_output=True,
                                text=True).stdout
        assert 'inet' not in switch, switch  # a switch, not a host
        # a datagram from ship reaches shore through the switch
        shore = h.addresses['shore']
        recv = subprocess.Popen(['ip', 'netns', 'exec', h.ns('shore'), sys.executable, '-c',
                                 'import socket; s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); '
                                 f's.bind(("{shore}", 47000)); print("ready", flush=True); '
                                 'print(s.recvfrom(100)[0].decode(), flush=True)'], stdout=subprocess.PIPE, text=True)
        assert recv.stdout is not None and recv.stdout.readline().strip() == 'ready'
        subprocess.run(['ip', 'netns', 'exec', h.ns('ship'), sys.executable, '-c',
                        'import socket; s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); '
                        f's.sendto(b"across", ("{shore}", 47000))'], check=True)
        assert recv.communicate(timeout=10)[0].strip() == 'across'
    assert of_launcher(os.getpid()) == []
    traffic = json.loads((tmp_path / 'hosts' / 'traffic.json').read_text())
    assert traffic['ship']['tx_packets'] >= 1 and traffic['shore']['rx_packets'] >= 1


@needs_root
def test_namespaces_of_a_dead_launcher_are_removed_at_the_next_start(tmp_path: Path) -> None:
    stale = hosts.ns_name(dead_pid(), 'ship')
    subprocess.run(['ip', 'netns', 'add', stale], check=True)
    sleeper = subprocess.Popen(['ip', 'netns', 'exec', stale, 'sleep', '600'])
    try:
        until(lambda: bool(subprocess.run(['ip', 'netns', 'pids', stale], capture_output=True).stdout),
              f'sleep in {stale}', 10)
        assert hosts.Hosts(tmp_path).remove_stale() == [stale]
        assert stale not in namespaces()
        assert sleeper.wait(timeout=10) == -signal.SIGKILL
    finally:
        sleeper.kill()
        subprocess.run(['ip', 'netns', 'delete', stale], capture_output=True)


@pytest.mark.slow
@needs_root
def test_sigterm_to_a_launcher_holding_hosts_deletes_them(tmp_path: Path) -> None:
    code = ('import signal; from pathlib import Path; from tugdp_dev import hosts\n'
            f'with hosts.Hosts(Path({str(tmp_path)!r})):\n'
            '    print("up", flush=True)\n'
            '    signal.pause()\n')  # until the SIGTERM
    p = subprocess.Popen([sys.executable, '-c', code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert p.stdout is not None and p.stdout.readline().strip() == 'up', p.communicate(timeout=10)
        assert len(of_launcher(p.pid)) == len(hosts.HOSTS) + 1
        p.send_signal(signal.SIGTERM)
        p.wait(timeout=30)
        assert of_launcher(p.pid) == []
    finally:
        p.kill()


# -- the node system on hosts --------------------------------------------------------------

def start_run(out: Path, *args: str, duration: str = '30') -> subprocess.Popen[str]:
    """`scripts/tugdp run` (its pid stays the launcher's: it execs the tool)."""
    return subprocess.Popen([str(TUGDP), 'run', '--scenario', 'paper', '--seed', '7', '--duration', duration,
                             '--no-plots', '--out', str(out), *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def sim_started(out: Path) -> bool:
    log = out / 'logs' / 'plant.log'
    return log.exists() and 'sim time starts' in log.read_text()


@pytest.mark.system
@needs_root
def test_a_hosts_run_equals_the_processes_run_and_announces_only_the_hosts_subnet(tmp_path: Path) -> None:
    from tugdp_analysis.replay import compare_bags
    from tugdp_sim import bag
    run = start_run(tmp_path / 'hosts', '--layout', 'hosts')
    sniffed = tmp_path / 'locators.jsonl'
    bridge = hosts.ns_name(run.pid, 'bridge')
    layout_file = tmp_path / 'hosts' / 'hosts' / 'layout.json'  # written once every link is up
    until(layout_file.exists, str(layout_file), 60, proc=run)
    assert bridge in namespaces()
    sniffer = subprocess.Popen(['ip', 'netns', 'exec', bridge, sys.executable, str(SNIFFER), hosts.LINK,
                                str(sniffed)], stderr=subprocess.PIPE, text=True)
    out, err = run.communicate(timeout=300)
    assert run.returncode == 0, out + err
    sniffer_err = sniffer.communicate(timeout=30)[1]  # the run's cleanup killed it with its namespace
    assert sniffer.returncode == -signal.SIGKILL, sniffer_err
    assert of_launcher(run.pid) == []
    assert 'hosts on 10.' in err and 'progress relayed from shore' in err

    ref = start_run(tmp_path / 'processes')
    out, err = ref.communicate(timeout=300)
    assert ref.returncode == 0, out + err
    assert compare_bags(tmp_path / 'hosts' / 'bag', tmp_path / 'processes' / 'bag') == []

    layout = json.loads(layout_file.read_text())
    subnet = ipaddress.IPv4Network(layout['subnet'])
    lines = [json.loads(line) for line in sniffed.read_text().splitlines()]
    assert lines[0] == {'listening': hosts.LINK}
    found = lines[1:]
    assert any(loc['pid'] == 'metatraffic_unicast' for loc in found), found
    for loc in found:
        assert loc['kind'] == 1, f'not a UDPv4 locator (no shared memory, no UDPv6): {loc}'
        address = ipaddress.IPv4Address(loc['address'])
        assert loc['raw'][:24] == '0' * 24, loc  # IPv4 in the last 4 of the 16 bytes
        if 'multicast' in loc['pid']:
            assert address == ipaddress.IPv4Address('239.255.0.1'), loc
        else:
            assert address in subnet, loc
    assert {loc['address'] for loc in found if 'unicast' in loc['pid']} <= \
        {h['address'] for h in layout['hosts'].values()}

    # every recorded message the ship and the bridge published crossed the shore's link
    payload = sum(len(m.data) for m in bag.read(tmp_path / 'hosts' / 'bag')
                  if not m.topic.startswith('/system/'))
    traffic = json.loads((tmp_path / 'hosts' / 'hosts' / 'traffic.json').read_text())
    assert traffic['shore']['rx_bytes'] >= payload > 0, (traffic, payload)


@contextlib.contextmanager
def progress_heard(out: Path, launcher_pid: int, domain: str, log: Path) -> Iterator[Lines]:
    """The plant's progress as JSON lines ({"t": sim time, ...}), heard by a relay of the test's
    own on the launcher's listener host (`python -m tugdp_ros.relay`, as the launcher starts
    one; its stdin held open, its stderr to `log`): the root namespace hears no node. The run `out` of the
    launcher `launcher_pid` on ROS domain `domain` must have its hosts up."""
    h = hosts.Hosts(out, env={'ROS_DOMAIN_ID': domain}, pid=launcher_pid)
    h.profiles[hosts.LISTENER_HOST] = h.profiles_dir() / f'{hosts.LISTENER_HOST}.xml'
    env = dict(os.environ, **h.host_env(hosts.LISTENER_HOST))
    with log.open('w') as stderr:
        relay = subprocess.Popen(['ip', 'netns', 'exec', h.ns(hosts.LISTENER_HOST), sys.executable, '-m',
                                  'tugdp_ros.relay'], env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                 stderr=stderr, text=True)
    try:
        assert relay.stdout is not None
        yield Lines(relay.stdout)
    finally:  # the run's cleanup would kill it with its host too
        relay.kill()
        relay.wait(timeout=10)


def sim_time_past(t_s: float) -> Callable[[str], bool]:
    return lambda line: line.startswith('{') and json.loads(line).get('t', -1.0) >= t_s


@pytest.mark.system
@needs_root
def test_sigint_mid_run_stops_it_with_130_a_readable_bag_and_no_namespaces(tmp_path: Path) -> None:
    from tugdp_sim import bag
    run = start_run(tmp_path, '--layout', 'hosts', duration='1500')
    assert run.stdout is not None and run.stderr is not None
    out, err = Lines(run.stdout), Lines(run.stderr)
    try:
        # the hosts are up and their profiles written: the launcher says so, with its domain id
        up = err.wait_until(lambda line: 'hosts on' in line and 'ROS_DOMAIN_ID=' in line, 'the hosts to be up', 120)
        domain = re.search(r'ROS_DOMAIN_ID=(\d+)', up)
        assert domain is not None, up
        assert of_launcher(run.pid)
        relay_log = tmp_path / 'test-relay.log'
        with progress_heard(tmp_path, run.pid, domain[1], relay_log) as progress:
            progress.wait_until(sim_time_past(10.0), f'the plant to announce 10 s of sim time, 100 steps (relay '
                                f'log: {relay_log})', 120)
    finally:  # stopped however the waits went
        run.send_signal(signal.SIGINT)
    run.wait(timeout=120)
    assert run.returncode == 130, out.text() + err.text()
    assert sum(1 for m in bag.read(tmp_path / 'bag') if m.topic == '/clock') > 0
    assert of_launcher(run.pid) == []


@pytest.mark.system
@needs_root
def test_a_killed_node_fails_the_run_naming_it_and_leaves_no_namespaces(tmp_path: Path) -> None:
    from tugdp_sim import bag
    run = start_run(tmp_path, '--layout', 'hosts', duration='1500')
    until(lambda: sim_started(tmp_path), 'sim time to start', 120, proc=run)
    bridge = hosts.ns_name(run.pid, 'bridge')
    pids = subprocess.run(['ip', 'netns', 'pids', bridge], capture_output=True, text=True).stdout.split()
    observer = [int(p) for p in pids if b'__node:=observer' in Path(f'/proc/{p}/cmdline').read_bytes()]
    assert len(observer) == 1, pids
    os.kill(observer[0], signal.SIGKILL)
    out, err = run.communicate(timeout=120)
    assert run.returncode == 1, out + err
    assert 'node observer died' in err, err
    assert sum(1 for m in bag.read(tmp_path / 'bag') if m.topic == '/clock') > 0
    assert of_launcher(run.pid) == []


def scenario_with(tmp_path: Path, name: str, **overrides: str) -> Path:
    """A scenario file of ours extending `paper` with these overrides (key__sub: its YAML value)."""
    lines = ['extends: paper', 'meta:', f'  name: {{value: {name}, source: ours, reason: "a test"}}',
             '  description: {value: "a test", source: ours, reason: "a test"}', 'overrides:']
    lines += [f'  {k.replace("__", ".")}: {{value: {v}, source: ours, reason: "a test"}}' for k, v in overrides.items()]
    f = tmp_path / f'{name}.yaml'
    f.write_text('\n'.join(lines) + '\n')
    return f


@pytest.mark.system
@needs_root
def test_a_tugs_link_cut_mid_run_is_survived_and_the_tug_rejoins_once_it_is_up(tmp_path: Path) -> None:
    """tug_2's vessel loses its network link (its veth down) at 10 s of sim time and gets it
    back at 20 s: the plant counts tug_2 lost at about the step of the cut, the others carry
    on, and once the link is up the tug hears it was lost, asks to join again and is granted;
    the run ends well and every namespace is gone."""
    f = scenario_with(tmp_path, 'cut', run__duration_s='60.0', links__cut_from_s='[0.0, 10.0, 0.0, 0.0]',
                      links__cut_until_s='[0.0, 20.0, 0.0, 0.0]')
    out = tmp_path / 'run'
    run = subprocess.Popen([str(TUGDP), 'run', '--scenario', str(f), '--layout', 'hosts', '--no-plots', '--out',
                            str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    stdout, err = run.communicate(timeout=400)
    assert run.returncode == 0, stdout + err
    assert of_launcher(run.pid) == []
    launched = json.loads((out / 'logs' / 'launcher.json').read_text())
    assert [a['what'] for a in launched['actions']] == ['tug_2 link down', 'tug_2 link up']
    assert launched['actions'][0]['clock_ns'] >= 100 * 10**8 and launched['actions'][1]['clock_ns'] >= 200 * 10**8
    events = json.loads((out / 'logs' / 'plant.json').read_text())['fleet_events']
    assert [(e['tug'], e['event']) for e in events] == [(2, 'lost'), (2, 'rejoined')], events
    cut_step = launched['actions'][0]['clock_ns'] // 10**8
    assert cut_step <= events[0]['step'] <= cut_step + 5 and events[0]['detected_by'] in ('liveliness', 'deadline')
    assert events[1]['step'] >= launched['actions'][1]['clock_ns'] // 10**8 and events[1]['detected_by'] == 'handshake'
    summary = json.loads((out / 'summary.json').read_text())
    link = summary['faults']['tug_links'][1]
    assert link['lost_from_s'] is not None and link['back_from_s'] is not None
    assert summary['missed_deadlines'] == 0


@needs_root
@pytest.mark.slow
def test_netem_on_a_tugs_link_is_set_or_named_as_missing_from_the_kernel(tmp_path: Path) -> None:
    """links.netem_* on tug_1's link: where the kernel has sch_netem the qdisc is on its veth
    (the run goes); where it lacks it (this machine's), one line naming it, exit 2, and no
    namespace is left."""
    probe = f'tugdp-netem-probe-{os.getpid()}'
    subprocess.run(['ip', 'netns', 'add', probe], check=True)
    try:
        subprocess.run(['ip', '-n', probe, 'link', 'set', 'lo', 'up'], check=True)
        have = subprocess.run(['ip', 'netns', 'exec', probe, 'tc', 'qdisc', 'add', 'dev', 'lo', 'root', 'netem',
                               'delay', '1ms'], capture_output=True).returncode == 0
    finally:
        subprocess.run(['ip', 'netns', 'delete', probe], check=True)
    f = scenario_with(tmp_path, 'netem', run__duration_s='5.0', links__netem_delay_ms='[20.0, 0.0, 0.0, 0.0]',
                      links__netem_loss_pct='[5.0, 0.0, 0.0, 0.0]')
    run = subprocess.run([str(TUGDP), 'run', '--scenario', str(f), '--layout', 'hosts', '--no-plots', '--out',
                          str(tmp_path / 'run')], capture_output=True, text=True, timeout=300)
    if have:
        assert run.returncode == 0, run.stderr[-3000:]
    else:
        assert run.returncode == 2 and run.stderr.count('\n') == 1, run.stderr
        assert 'tug_1' in run.stderr and 'netem' in run.stderr and 'sch_netem' in run.stderr, run.stderr
    assert [n for n in namespaces() if n.startswith(hosts.PREFIX)] == []


# -- hosts for other processes than the graph's nodes ---------------------------------------

def test_hosts_not_for_the_graph_place_nothing_and_a_pair_joins_exactly_two(tmp_path: Path) -> None:
    pair = hosts.Hosts(tmp_path, hosts={'head': (), 'worker': ()}, ros=False, switch=False)
    assert pair.hosts == {'head': (), 'worker': ()} and pair.host_of == {}
    with pytest.raises(hosts.HostsError, match='place no node'):
        hosts.Hosts(tmp_path, hosts={'head': ('plant',), 'worker': ()}, ros=False)
    with pytest.raises(hosts.HostsError, match='exactly two hosts, not 3'):
        hosts.Hosts(tmp_path, hosts={'a': (), 'b': (), 'c': ()}, ros=False, switch=False)
    with pytest.raises(hosts.HostsError, match='at most 15'):
        hosts.Hosts(tmp_path, hosts={'Head': (), 'worker': ()}, ros=False, switch=False)


@pytest.mark.slow
@needs_root
def test_two_hosts_without_a_switch_are_one_veth_pair_and_only_each_other(tmp_path: Path) -> None:
    before = subprocess.run(['ip', '-br', 'link'], capture_output=True, text=True).stdout
    with hosts.Hosts(tmp_path, hosts={'head': (), 'worker': ()}, ros=False, switch=False) as h:
        assert set(of_launcher(os.getpid())) == {h.ns('head'), h.ns('worker')}  # no switch
        assert subprocess.run(['ip', '-br', 'link'], capture_output=True, text=True).stdout == before
        for host in ('head', 'worker'):
            routes = subprocess.run(['ip', '-n', h.ns(host), '-4', 'route', 'show'], capture_output=True,
                                    text=True).stdout.splitlines()
            assert [r.split()[0] for r in routes] == [str(h.subnet)], routes  # no multicast: not for DDS
            links = subprocess.run(['ip', '-n', h.ns(host), '-br', 'link'], capture_output=True, text=True).stdout
            assert sorted(line.split()[0].split('@')[0] for line in links.splitlines()) == ['eth0', 'lo']
        assert not (tmp_path / 'hosts' / 'head.xml').exists()  # no Fast DDS profile
        worker = h.addresses['worker']
        recv = subprocess.Popen([*h.exec_prefix('worker'), sys.executable, '-c',
                                 'import socket; s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); '
                                 f's.bind(("{worker}", 47001)); print("ready", flush=True); '
                                 'print(s.recvfrom(100)[0].decode(), flush=True)'], stdout=subprocess.PIPE, text=True)
        assert recv.stdout is not None and recv.stdout.readline().strip() == 'ready'
        subprocess.run([*h.exec_prefix('head'), sys.executable, '-c',
                        'import socket; s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); '
                        f's.sendto(b"paired", ("{worker}", 47001))'], check=True)
        assert recv.communicate(timeout=10)[0].strip() == 'paired'
    assert of_launcher(os.getpid()) == []
