"""Fast DDS profiles of a process that must not share memory with the others: a host of the
hosts layout, or a tug (a vessel of its own, on a radio link: never shared memory).

A tug process killed mid-run must not hold up the ones that keep running. Over Fast DDS's
shared-memory transport it does: the writers that were delivering to its ports stall on the
dead port (about 1 s, Fast DDS's port health check) and its readers keep the others' writers
waiting for acknowledgements. Over UDPv4 a datagram to a dead port is dropped by the kernel,
and the dead participant is removed once its discovery lease runs out.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

FASTDDS_NS = 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'
LOOPBACK = '127.0.0.1'


def udp_profile(base: Path | None, address: str) -> str:
    """Fast DDS profile of a host (or a vessel): the base profile's (tugdp's writer and
    discovery defaults; None: none) plus UDPv4 only, whitelisted to `address`, and data
    sharing off. ValueError naming a base that is not a Fast DDS profile."""
    ET.register_namespace('', FASTDDS_NS)
    if base is None:
        root = ET.Element(f'{{{FASTDDS_NS}}}profiles')
    else:
        try:
            root = ET.parse(base).getroot()
        except (OSError, ET.ParseError) as exc:
            raise ValueError(f'{base}: cannot read the Fast DDS profile: {exc}') from exc
    if root.tag != f'{{{FASTDDS_NS}}}profiles':
        raise ValueError(f'{base}: expected a <profiles> root in the Fast DDS namespace')

    def sub(parent: ET.Element, tag: str, text: str | None = None, **attrs: str) -> ET.Element:
        e = ET.SubElement(parent, f'{{{FASTDDS_NS}}}{tag}', attrs)
        e.text = text
        return e

    descriptors = ET.Element(f'{{{FASTDDS_NS}}}transport_descriptors')
    root.insert(0, descriptors)
    udp = sub(descriptors, 'transport_descriptor')
    sub(udp, 'transport_id', 'tugdp_host_udp')
    sub(udp, 'type', 'UDPv4')
    sub(sub(udp, 'interfaceWhiteList'), 'address', address)
    # the base's default participant (its discovery lease) gains the host's transport
    participant = next((e for e in root if e.tag == f'{{{FASTDDS_NS}}}participant'
                        and e.get('is_default_profile') == 'true'), None)
    if participant is None:
        participant = sub(root, 'participant', profile_name='tugdp_host', is_default_profile='true')
    rtps = participant.find(f'{{{FASTDDS_NS}}}rtps')
    if rtps is None:
        rtps = sub(participant, 'rtps')
    sub(sub(rtps, 'userTransports'), 'transport_id', 'tugdp_host_udp')
    sub(rtps, 'useBuiltinTransports', 'false')
    endpoints = {e.tag.split('}')[1]: e for e in root if e.get('is_default_profile') == 'true'}
    for kind in ('data_writer', 'data_reader'):
        e = endpoints.get(kind)
        if e is None:
            e = sub(root, kind, profile_name=f'tugdp_host_{kind}', is_default_profile='true')
        qos = e.find(f'{{{FASTDDS_NS}}}qos')
        if qos is None:
            qos = ET.Element(f'{{{FASTDDS_NS}}}qos')
            e.insert(0, qos)
        sub(sub(qos, 'data_sharing'), 'kind', 'OFF')
    ET.indent(root)
    return ET.tostring(root, encoding='unicode', xml_declaration=True) + '\n'
