"""The launcher's clean-up of Fast DDS shared memory around a run: what a killed process left
on the run's domain goes, what a live process maps, opens or locks stays."""
from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tugdp_ros import shm

DOMAIN = 230  # outside tugdp's domains (1..100): no run of the suite owns these port numbers
PORTS = shm.domain_ports(DOMAIN)
HOLD = """
import fcntl, mmap, os, sys, time
mapped = open(sys.argv[1], 'r+b'); m = mmap.mmap(mapped.fileno(), 0)
opened = os.open(sys.argv[2], os.O_RDWR)
locked = open(sys.argv[3], 'rb'); fcntl.flock(locked, fcntl.LOCK_EX)
print('holding', flush=True); time.sleep(60)
"""


def make(*names: str) -> list[Path]:
    paths = [shm.SHM / n for n in names]
    for p in paths:
        p.write_bytes(b'\0' * 4096)
    return paths


def age(*paths: Path, s: float = 5.0) -> None:
    t = time.time() - s
    for p in paths:
        os.utime(p, (t, t))


@pytest.fixture
def shm_files():
    made: list[Path] = []
    yield made
    for p in made:
        p.unlink(missing_ok=True)


def test_unheld_ports_of_the_domain_go_and_held_ones_stay(shm_files: list[Path]) -> None:
    base = PORTS.start
    assert base == 7400 + 250 * DOMAIN and len(PORTS) == 250
    port = {k: f'fastrtps_port{base + k}' for k in (11, 13, 15, 17, 19, 21)}
    other_domain = f'fastrtps_port{base + 250 + 11}'
    dead_segment = 'fastrtps_0123456789abcdef'
    files = make(*port.values(), *(f'sem.{n}_mutex' for n in port.values()), f'{port[19]}_el',
                 f'{port[21]}_el', other_domain, dead_segment, f'{dead_segment}_el')
    shm_files += files
    age(*files)
    young = shm.SHM / port[17]
    os.utime(young)  # just made: its owner may be about to map it
    holder = subprocess.Popen([sys.executable, '-c', HOLD, str(shm.SHM / port[13]),
                               str(shm.SHM / port[15]), str(shm.SHM / f'{port[19]}_el')],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == 'holding'
        # 11: left by its listener, still counted by a killed writer; 21: its lock file free
        assert shm.unheld_ports(PORTS, min_age_s=1.0) == [port[11], port[21]]
        removed = shm.clean_domain({'ROS_DOMAIN_ID': str(DOMAIN)}, min_age_s=1.0)
        assert {port[11], port[21], dead_segment} <= set(removed)
        ours = {n for n in removed if (m := shm.PORT.fullmatch(n)) and int(m[1]) in PORTS}
        assert ours == {port[11], port[21]}
        gone = {port[11], f'sem.{port[11]}_mutex', port[21], f'sem.{port[21]}_mutex', f'{port[21]}_el',
                dead_segment, f'{dead_segment}_el'}
        for p in files:
            assert p.exists() == (p.name not in gone), p.name
        # once nothing holds them, the mapped, opened and locked ones go too (the young one waits)
        holder.kill()
        holder.wait()
        assert shm.unheld_ports(PORTS, min_age_s=1.0) == [port[13], port[15], port[19]]
        assert shm.unheld_ports(PORTS) == [port[13], port[15], port[17], port[19]]
    finally:
        holder.kill()
        holder.wait()


def test_without_a_domain_in_the_environment_no_domain_loses_a_port(shm_files: list[Path]) -> None:
    port = f'fastrtps_port{PORTS.start + 11}'
    shm_files += make(port)
    age(*shm_files)
    assert shm.unheld_ports(PORTS, min_age_s=1.0) == [port]
    removed = shm.clean_domain({}, min_age_s=1.0)  # no ROS_DOMAIN_ID: no port of any domain
    assert (shm.SHM / port).exists() and port not in removed
