"""Capture the DDS locators participants announce on one interface (started inside a host's
network namespace by tests/test_hosts.py): `rtps_sniffer.py IFACE OUT`.

An AF_PACKET socket sees every frame in and out of IFACE; each RTPS DATA submessage with a
parameter-list payload (SPDP and SEDP announcements) is searched for locator parameters, and
each new one is appended to OUT as a JSON line at once (the sniffer is killed, not stopped:
the run's cleanup kills every process left in its namespaces). Standard library only.
"""
from __future__ import annotations

import json
import socket
import struct
import sys
from collections.abc import Iterator

ETH_P_ALL = 0x0003
DATA = 0x15  # RTPS submessage id
LOCATOR_PIDS = {0x0031: 'default_unicast', 0x0032: 'metatraffic_unicast', 0x0033: 'metatraffic_multicast',
                0x0048: 'default_multicast'}
PL_CDR = {b'\x00\x02': '>', b'\x00\x03': '<'}  # encapsulation id: parameter list, big / little endian


def udp_payload(frame: bytes) -> bytes | None:
    """The UDP payload of an Ethernet/IPv4 frame (unfragmented or the first fragment), else None."""
    if len(frame) < 14 + 20 or frame[12:14] != b'\x08\x00':
        return None
    ip = frame[14:]
    ihl = (ip[0] & 0x0F) * 4
    if ip[9] != 17 or struct.unpack('>H', ip[6:8])[0] & 0x1FFF:  # not UDP, or a later fragment
        return None
    return ip[ihl + 8:]


def parameter_list(buf: bytes, start: int, end: str) -> tuple[list[tuple[int, bytes]], int]:
    """The (pid, value) pairs of a parameter list at `start`, and where it ends (after
    PID_SENTINEL, or the buffer's end when cut short)."""
    found, i = [], start
    while i + 4 <= len(buf):
        pid, length = struct.unpack(end + 'HH', buf[i:i + 4])
        i += 4
        if pid == 0x0001:
            break
        found.append((pid, buf[i:i + length]))
        i += length
    return found, i


def locators(rtps: bytes) -> Iterator[dict[str, object]]:
    if len(rtps) < 20 or rtps[:4] != b'RTPS':
        return
    i = 20
    while i + 4 <= len(rtps):
        sub_id, flags = rtps[i], rtps[i + 1]
        end = '<' if flags & 0x01 else '>'
        length = struct.unpack(end + 'H', rtps[i + 2:i + 4])[0]
        body = i + 4
        nxt = len(rtps) if length == 0 else body + length
        if sub_id == DATA and flags & 0x04:  # serialized payload present
            to_inline_qos = struct.unpack(end + 'H', rtps[body + 2:body + 4])[0]
            j = body + 4 + to_inline_qos
            if flags & 0x02:  # inline QoS first: skip it
                j = parameter_list(rtps[:nxt], j, end)[1]
            pl_end = PL_CDR.get(rtps[j:j + 2])
            if pl_end is not None:
                for pid, value in parameter_list(rtps[:nxt], j + 4, pl_end)[0]:
                    if pid in LOCATOR_PIDS and len(value) >= 24:
                        kind, port = struct.unpack(pl_end + 'iI', value[:8])
                        yield {'pid': LOCATOR_PIDS[pid], 'kind': kind, 'port': port,
                               'address': socket.inet_ntoa(value[20:24]), 'raw': value[8:24].hex()}
        i = nxt


def main(iface: str, out: str) -> None:
    s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_ALL))
    s.bind((iface, 0))
    seen: set[str] = set()
    with open(out, 'a') as fh:
        fh.write(json.dumps({'listening': iface}) + '\n')
        fh.flush()
        while True:
            payload = udp_payload(s.recv(1 << 16))
            if payload is None:
                continue
            for loc in locators(payload):
                key = json.dumps(loc, sort_keys=True)
                if key not in seen:
                    seen.add(key)
                    fh.write(key + '\n')
                    fh.flush()


if __name__ == '__main__':
    main(sys.argv[1], sys.argv[2])
