"""Fast DDS shared memory in /dev/shm that dead processes left: found, and removed before and
after each run on the domain it holds (the launcher's clean_domain), so that every run starts
from fresh shared memory."""
from __future__ import annotations

import contextlib
import fcntl
import os
import re
import time
from pathlib import Path

SHM = Path('/dev/shm')
SEGMENT = re.compile(r'fastrtps_([0-9a-f]{16}|port\d+)')
PORT = re.compile(r'fastrtps_port(\d+)')


def dead_segments(min_age_s: float = 0.0) -> list[str]:
    """Fast DDS shared-memory segments and ports in /dev/shm that no process holds: a
    participant keeps an exclusive flock on the `<name>_el` file of its segment and of the
    port it listens on for their life, and a process killed with SIGKILL leaves them behind
    (a port with its `sem.<name>_mutex`). One whose lock file we can lock is dead (Fast DDS's
    own zombie test); one younger than `min_age_s` is not counted (its owner may be between
    creating the file and locking it)."""
    dead = []
    for el in sorted(SHM.glob('fastrtps_*_el')) if SHM.is_dir() else []:
        name = el.name.removesuffix('_el')
        try:
            if not SEGMENT.fullmatch(name) or time.time() - el.stat().st_mtime < min_age_s:
                continue
            with el.open('rb') as fh:
                fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)  # OSError: held, alive
            dead.append(name)
        except OSError:
            continue
    return dead


def remove_segments(names: list[str]) -> list[str]:
    """Remove Fast DDS segments or ports `names` with their lock and mutex files; `names`."""
    for name in names:
        for f in (name, f'sem.{name}_mutex', f'{name}_el'):
            (SHM / f).unlink(missing_ok=True)
    return names


def remove_stale_segments(min_age_s: float = 0.5) -> list[str]:
    """Remove the dead segments and ports of dead_segments (older than `min_age_s`); their names."""
    return remove_segments(dead_segments(min_age_s))


def domain_ports(domain: int) -> range:
    """The port numbers of ROS domain `domain`: Fast DDS numbers its shared-memory ports as its
    UDP ports, 250 from 7400 + 250 domain (RTPS's PB + DG domain)."""
    return range(7400 + 250 * domain, 7400 + 250 * (domain + 1))


# The ports Fast DDS takes one from for an endpoint that asks for a network flow of its own
# (rmw_fastrtps asks for some): portBase - 400 up to portBase, whatever the domain.
UNIQUE_FLOW_PORTS = range(7000, 7400)


def shm_in_use() -> set[str]:
    """Names of the /dev/shm files that a live process has mapped or open (any process: /proc)."""
    used: set[str] = set()
    for proc in Path('/proc').iterdir():
        if not proc.name.isdigit():
            continue
        with contextlib.suppress(OSError):  # gone meanwhile, or not ours to read
            with (proc / 'maps').open() as maps:
                used.update(line.rsplit('/', 1)[-1].rstrip('\n') for line in maps if ' /dev/shm/' in line)
            for fd in (proc / 'fd').iterdir():
                with contextlib.suppress(OSError):
                    target = os.readlink(fd)
                    if target.startswith('/dev/shm/'):
                        used.add(target[len('/dev/shm/'):])
    return used


def unheld_ports(numbers: range, min_age_s: float = 0.0, used: set[str] | None = None) -> list[str]:
    """Fast DDS shared-memory ports numbered in `numbers` (domain_ports, UNIQUE_FLOW_PORTS)
    that no live process maps or holds open, nor locks (`<name>_el`), older than `min_age_s`.
    A port is removed by the last process that closes it, counted in the port itself; a
    writer to it killed with SIGKILL is never uncounted, so the port outlives its listener
    with whatever that writer left in it (Fast DDS: "when a process crashes with a port
    opened the port can be left inoperative"), and the next listener of that number, the same
    node of the next run, opens it as it is. `used`: shm_in_use(), if already known."""
    used = shm_in_use() if used is None else used
    names = os.listdir(SHM) if SHM.is_dir() else []
    unheld = []
    for number in sorted(int(m[1]) for n in names if (m := PORT.fullmatch(n)) and int(m[1]) in numbers):
        name = f'fastrtps_port{number}'
        port, el = SHM / name, SHM / f'{name}_el'
        try:
            if name in used or time.time() - port.stat().st_mtime < min_age_s:
                continue
        except OSError:  # no such port
            continue
        try:
            with el.open('rb') as fh:
                fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)  # OSError: held, alive
        except FileNotFoundError:
            pass
        except OSError:
            continue
        unheld.append(name)
    return unheld


def clean_domain(env: dict[str, str], min_age_s: float = 0.5) -> list[str]:
    """Before and after a run on the domain it holds: remove the dead segments (dead_segments)
    and the unheld ports (unheld_ports) of its domain and of the unique-flow pool, so that
    every run starts from fresh shared memory. The segments and ports it removed."""
    domain = env.get('ROS_DOMAIN_ID', '')
    used = shm_in_use()
    ports = unheld_ports(UNIQUE_FLOW_PORTS, min_age_s, used)
    if domain.isdigit():
        ports += unheld_ports(domain_ports(int(domain)), min_age_s, used)
    return remove_segments(ports) + remove_stale_segments(min_age_s)
