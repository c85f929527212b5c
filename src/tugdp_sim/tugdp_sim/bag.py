"""rosbag2 folders with one MCAP file, written and read without rosbag2.

What rosbag2 (Jazzy) writes and reads: profile `ros2`; per type a `ros2msg` schema whose text
is the .msg definition followed by each dependency, each after a line of 80 `=` and
`MSG: pkg/Type`; channels with encoding `cdr` and metadata `offered_qos_profiles` (YAML) and
`topic_type_hash`; a Statistics record; an MCAP metadata record `rosbag2`; and a
metadata.yaml (version 9) beside the file.

Nothing is lost to a crash but the last moments: the writer closes its chunk and hands it to
the OS (flush, no fsync) on the first message of `clock_topic` in each new window of
`flush_every_ns` of log time, so a process killed at any moment leaves every message it had
been given before that window began in complete chunks; metadata.yaml is written at the start
(no messages yet, custom_data `tugdp.bag_state: recording`) and made true on close (`complete`),
each time replacing a temporary copy atomically. A file that was never finished is read up to
its last complete chunk (tugdp_sim.bagscan), with a warning, and `recover` rewrites it whole.
"""
from __future__ import annotations

import contextlib
import json
import re
import struct
import sys
from collections import Counter
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

import yaml
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.writer import Writer

from tugdp_sim import bagscan

BUILTIN = {'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16', 'int32', 'uint32',
           'int64', 'uint64', 'string', 'wstring'}
SEPARATOR = '=' * 80
INFINITE = {'sec': 9223372036, 'nsec': 854775807}


class BagError(Exception):
    """A bag that cannot be written or read; the message names the file and the problem."""


def _share(pkg: str) -> Path:
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
    try:
        return Path(get_package_share_directory(pkg))
    except (PackageNotFoundError, LookupError, ValueError):
        raise BagError(f'message package {pkg!r} is not installed (ament index)') from None


def _split(type_name: str) -> tuple[str, str]:
    parts = type_name.split('/')
    if len(parts) == 3 and parts[1] == 'msg':
        return parts[0], parts[2]
    if len(parts) == 2:
        return parts[0], parts[1]
    raise BagError(f'bad message type name {type_name!r} (want pkg/msg/Type)')


def _msg_text(pkg: str, name: str) -> str:
    path = _share(pkg) / 'msg' / f'{name}.msg'
    try:
        return path.read_text()
    except OSError:
        raise BagError(f'{path}: no definition of {pkg}/msg/{name}') from None


def _field_types(pkg: str, text: str) -> list[tuple[str, str]]:
    """(pkg, Type) of every non-builtin field of a .msg text, in order."""
    out = []
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        tok = line.split()[0]  # constants and defaults only have builtin types
        base = re.sub(r'\[.*\]$', '', tok)
        base = re.sub(r'<=\d+$', '', base)
        if base in BUILTIN:
            continue
        if base == 'Header':
            out.append(('std_msgs', 'Header'))
        elif '/' in base:
            p, n = _split(base)
            out.append((p, n))
        else:
            out.append((pkg, base))
    return out


def message_definition(type_name: str) -> str:
    """The ros2msg schema text of a type, as rosbag2 writes it (dependencies appended)."""
    pkg, name = _split(type_name)
    main = _msg_text(pkg, name)
    parts = [main]
    seen: set[tuple[str, str]] = set()

    def visit(p: str, text: str) -> None:
        for dep in _field_types(p, text):
            if dep in seen:
                continue
            seen.add(dep)
            dep_text = _msg_text(*dep)
            parts.append(f'{SEPARATOR}\nMSG: {dep[0]}/{dep[1]}\n{dep_text}')
            visit(dep[0], dep_text)

    visit(pkg, main)
    return '\n'.join(p.rstrip('\n') for p in parts) + '\n'


def type_hash(type_name: str) -> str:
    """The RIHS01 type description hash from the installed <Type>.json ('' if absent)."""
    pkg, name = _split(type_name)
    try:
        data = json.loads((_share(pkg) / 'msg' / f'{name}.json').read_text())
        return str(data['type_hashes'][0]['hash_string'])
    except (OSError, KeyError, IndexError, ValueError):
        return ''


def qos_profiles(depth: int) -> list[dict[str, Any]]:
    """rosbag2 v9 offered_qos_profiles of a tugdp publisher (reliable, transient local, keep last)."""
    return [{'history': 'keep_last', 'depth': depth, 'reliability': 'reliable', 'durability': 'transient_local',
             'deadline': dict(INFINITE), 'lifespan': dict(INFINITE), 'liveliness': 'automatic',
             'liveliness_lease_duration': dict(INFINITE), 'avoid_ros_namespace_conventions': False}]


def cdr_stamp_ns(data: bytes, offset: int = 4) -> int:
    """The builtin_interfaces/Time at `offset` of a CDR payload, in ns: 4 (after the
    encapsulation header) for a message that opens with it, 8 for the first element of a
    sequence of stamped messages (after its length)."""
    if len(data) < offset + 8:
        raise BagError(f'CDR payload of {len(data)} bytes is too short for a stamp at byte {offset}')
    order = '<' if data[1] & 1 else '>'
    sec, nsec = struct.unpack_from(f'{order}iI', data, offset)
    return int(sec) * 1_000_000_000 + int(nsec)


# A message's stamp by its first field's type: a header or a time first (at byte 4), or a
# sequence of stamped messages first (the scene's MarkerArray: its first element's, at byte 8)
STAMPED_FIRST = ('std_msgs/Header', 'builtin_interfaces/Time')
STAMPED_SEQUENCE_FIRST = ('sequence<visualization_msgs/Marker>',)


def first_field(msg_type: Any) -> str:
    """The type of a ROS message class's first field (`get_fields_and_field_types()` order; ''
    for none): what cdr_log_time_ns reads a stamp by."""
    return next(iter(msg_type.get_fields_and_field_types().values()), '')


def cdr_log_time_ns(data: bytes, first_field: str) -> int | None:
    """The stamp (ns) a message is logged at, from its CDR payload and its first field's type
    (`get_fields_and_field_types()` order); None for an unstamped message (or an empty
    sequence of stamped ones)."""
    if first_field in STAMPED_FIRST:
        return cdr_stamp_ns(data)
    if first_field in STAMPED_SEQUENCE_FIRST and cdr_sequence_length(data):
        return cdr_stamp_ns(data, offset=8)
    return None


def cdr_sequence_length(data: bytes) -> int:
    """The length of the sequence that opens a CDR payload."""
    if len(data) < 8:
        raise BagError(f'CDR payload of {len(data)} bytes is too short for a sequence')
    return int(struct.unpack_from('<I' if data[1] & 1 else '>I', data, 4)[0])


@dataclass(frozen=True)
class Topic:
    name: str  # fully qualified, e.g. /ship/state
    type: str  # pkg/msg/Type
    qos: list[dict[str, Any]]
    hash: str | None = None  # RIHS01 type hash (None: from the installed type)


BAG_STATE = 'tugdp.bag_state'  # custom_data key: recording, complete or recovered
SCENARIO_ATTACHMENT = 'scenario.yaml'  # the run's complete scenario, attached to its MCAP


def metadata_yaml(folder: Path, meta: dict[str, Any]) -> None:
    """Write a bag's metadata.yaml through a temporary copy, replaced atomically."""
    tmp = folder / 'metadata.yaml.tmp'
    tmp.write_text(yaml.safe_dump(meta, sort_keys=False))
    tmp.replace(folder / 'metadata.yaml')


def bag_information(files: Sequence[str], topics: Sequence[Topic], counts: dict[str, int], t_min: int | None,
                    t_max: int, custom_data: dict[str, str]) -> dict[str, Any]:
    """The rosbag2 v9 metadata of a one-file bag."""
    start = t_min or 0
    duration = max(0, t_max - start)
    total = sum(counts.get(t.name, 0) for t in topics)
    return {'rosbag2_bagfile_information': {
        'version': 9,
        'storage_identifier': 'mcap',
        'duration': {'nanoseconds': duration},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': total,
        'topics_with_message_count': [
            {'topic_metadata': {'name': t.name, 'type': t.type, 'serialization_format': 'cdr',
                                'offered_qos_profiles': t.qos,
                                'type_description_hash': type_hash(t.type) if t.hash is None else t.hash},
             'message_count': counts.get(t.name, 0)} for t in topics],
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': list(files),
        'files': [{'path': f, 'starting_time': {'nanoseconds_since_epoch': start},
                   'duration': {'nanoseconds': duration}, 'message_count': total} for f in files],
        'custom_data': dict(custom_data),
        'ros_distro': 'jazzy',
    }}


class BagWriter:
    """Writes one rosbag2 folder: <folder>/<folder name>_0.mcap and metadata.yaml."""

    def __init__(self, folder: Path, topics: Sequence[Topic], custom_data: dict[str, str] | None = None,
                 attachments: dict[str, bytes] | None = None, flush_every_ns: int = 0,
                 clock_topic: str = '/clock') -> None:
        self.folder = Path(folder)
        if self.folder.exists() and any(self.folder.iterdir()):
            raise BagError(f'{self.folder}: bag folder exists and is not empty')
        self.folder.mkdir(parents=True, exist_ok=True)
        self.path = self.folder / f'{self.folder.name}_0.mcap'
        self._file: BinaryIO = self.path.open('wb')
        self._w = Writer(self._file)
        self._w.start(profile='ros2', library='tugdp')
        self.topics = list(topics)
        self.custom_data = dict(custom_data or {})
        self.counts: Counter[str] = Counter()
        self._channel: dict[str, int] = {}
        self._seq: Counter[str] = Counter()
        schema_ids: dict[str, int] = {}
        for t in self.topics:
            if t.type not in schema_ids:
                schema_ids[t.type] = self._w.register_schema(name=t.type, encoding='ros2msg',
                                                             data=message_definition(t.type).encode())
            self._channel[t.name] = self._w.register_channel(
                topic=t.name, message_encoding='cdr', schema_id=schema_ids[t.type],
                metadata={'offered_qos_profiles': yaml.safe_dump(t.qos, sort_keys=False).strip(),
                          'topic_type_hash': type_hash(t.type)})
        for name, data in (attachments or {}).items():
            self._w.add_attachment(create_time=0, log_time=0, name=name, media_type='application/yaml', data=data)
        self.t_min: int | None = None
        self.t_max = 0
        self.closed = False
        self.flush_every_ns = int(flush_every_ns)
        self.clock_topic = clock_topic
        self._flush_at = 0  # log time (ns) whose clock message starts the next window
        self.flushes = 0
        self._file.flush()  # the header and attachments are on disk before any message
        metadata_yaml(self.folder, self.metadata(state='recording'))

    def write(self, topic: str, data: bytes, log_time_ns: int) -> None:
        if self.flush_every_ns and topic == self.clock_topic and log_time_ns >= self._flush_at:
            self._w.flush()  # everything before this window: a complete chunk, handed to the OS
            self.flushes += 1
            self._flush_at = (log_time_ns // self.flush_every_ns + 1) * self.flush_every_ns
        self._w.add_message(channel_id=self._channel[topic], log_time=log_time_ns, data=data,
                            publish_time=log_time_ns, sequence=self._seq[topic])
        self._seq[topic] += 1
        self.counts[topic] += 1
        self.t_min = log_time_ns if self.t_min is None else min(self.t_min, log_time_ns)
        self.t_max = max(self.t_max, log_time_ns)

    def metadata(self, state: str = 'complete') -> dict[str, Any]:
        return bag_information([self.path.name], self.topics, self.counts, self.t_min, self.t_max,
                               {**self.custom_data, BAG_STATE: state})

    def close(self) -> None:
        """Finish the MCAP (summary, statistics) and make metadata.yaml true; idempotent.
        OSError (a full disk) leaves the file as it is: every complete chunk readable."""
        if self.closed:
            return
        self.closed = True
        try:
            meta = self.metadata()
            self._w.add_metadata('rosbag2', {'serialized_metadata': yaml.safe_dump(
                meta['rosbag2_bagfile_information'], sort_keys=False)})
            self._w.finish()
            self._file.close()
            metadata_yaml(self.folder, meta)
        finally:
            self.abandon()

    def abandon(self) -> None:
        """Close the file without finishing it (after a write failed): what is on disk stays."""
        self.closed = True
        with contextlib.suppress(OSError):  # the buffer could not be written out either (disk still full)
            self._file.close()


@dataclass(frozen=True)
class Message:
    topic: str
    type: str
    log_time_ns: int
    data: bytes
    schema: str = ''  # the ros2msg definition the bag stores for the type ('' if none)


def mcap_file(bag: Path) -> Path:
    """The .mcap of a bag folder (or the file itself); BagError naming what is missing."""
    bag = Path(bag)
    if bag.is_file():
        return bag
    if not bag.is_dir():
        raise BagError(f'{bag}: no such bag folder or file')
    files = sorted(bag.glob('*.mcap'))
    if len(files) != 1:
        raise BagError(f'{bag}: expected one .mcap file, found {len(files)}')
    return files[0]


_warned: set[tuple[Path, int]] = set()


def condition(bag: Path) -> bagscan.Condition:
    """How much of a bag's MCAP is readable (finished, or up to its last complete chunk)."""
    path = mcap_file(bag)
    try:
        return bagscan.condition(path)
    except OSError as exc:
        raise BagError(f'{path}: cannot read ({exc.strerror})') from None


def _unfinished(path: Path) -> bagscan.Salvage | None:
    """The complete part of a file that was never finished (a warning on stderr, once per
    file and size), or None for a finished file."""
    try:
        if bagscan.is_finished(path):
            return None
        size = path.stat().st_size
        got = bagscan.salvage(path)
    except OSError as exc:
        raise BagError(f'{path}: cannot read ({exc.strerror})') from None
    if not got.messages:  # nothing to take: an error, not a warning
        raise BagError(f'{path}: unreadable MCAP: {got.condition.cut}, and no complete chunk before it')
    if (path, size) not in _warned:
        _warned.add((path, size))
        print(f'warning: {got.condition.describe()}; `scripts/tugdp recover {path.parent}` writes a complete bag',
              file=sys.stderr, flush=True)
    return got


def read(bag: Path, topics: Sequence[str] | None = None) -> Iterator[Message]:
    """Every message of a bag in log-time order; from a file that was never finished, those of
    its complete chunks (warning on stderr); BagError naming the file if it is damaged."""
    path = mcap_file(bag)
    wanted = None if topics is None else set(topics)
    partial = _unfinished(path)
    if partial is not None:
        texts_: dict[int, str] = {i: s.data.decode(errors='replace') for i, s in partial.schemas.items()}
        for m in sorted(partial.messages, key=lambda m: m.log_time):  # stable: file order within a time
            channel = partial.channels.get(m.channel_id)
            if channel is None or (wanted is not None and channel.topic not in wanted):
                continue
            schema = partial.schemas.get(channel.schema_id)
            yield Message(channel.topic, schema.name if schema else '', m.log_time, m.data,
                          texts_[schema.id] if schema else '')
        return
    texts: dict[int, str] = {}  # schema id -> its definition, decoded once
    try:
        with path.open('rb') as f:
            for schema, channel, message in make_reader(f).iter_messages(topics=None if wanted is None else
                                                                           list(wanted)):
                if schema is not None and schema.id not in texts:
                    texts[schema.id] = schema.data.decode(errors='replace')
                yield Message(channel.topic, schema.name if schema else '', message.log_time, message.data,
                              texts[schema.id] if schema else '')
    except (McapError, struct.error, EOFError, ValueError) as exc:
        raise BagError(f'{path}: unreadable MCAP ({type(exc).__name__}: {exc})') from None


def attachment(bag: Path, name: str) -> bytes:
    path = mcap_file(bag)
    partial = _unfinished(path)
    if partial is not None:
        for a in partial.attachments:
            if a.name == name:
                return bytes(a.data)
        raise BagError(f'{path}: no attachment {name!r} in its complete part')
    try:
        with path.open('rb') as f:
            for a in make_reader(f).iter_attachments():
                if a.name == name:
                    return bytes(a.data)
    except (McapError, struct.error, EOFError, ValueError) as exc:
        raise BagError(f'{path}: unreadable MCAP ({type(exc).__name__}: {exc})') from None
    raise BagError(f'{path}: no attachment {name!r}')
