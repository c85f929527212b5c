"""What is complete in an MCAP file that was never finished: a recorder killed, a disk that
filled, a copy cut short. No rclpy here.

An MCAP file is a magic, then records, each framed as an opcode (1 byte) and a body length
(u64, little endian), and once finished a summary, a footer and the magic again. A file
without them is read record by record from its start: a record counts when its whole body is
in the file; a chunk counts when, besides, it decompresses and its CRC matches. The first
record that does not count is where the readable part ends; nothing after it is read. So
what is kept is every message of every complete chunk before the damage, and nothing else.
"""
from __future__ import annotations

import io
import struct
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import Attachment, Channel, Chunk, McapRecord, Message, Metadata, Schema
from mcap.stream_reader import breakup_chunk

MAGIC = b'\x89MCAP0\r\n'
FRAME = 9  # opcode (1 byte) and body length (u64)
FOOTER_BODY = 20  # summary start (u64), summary offset start (u64), summary CRC (u32)


@dataclass(frozen=True)
class Condition:
    """How much of an MCAP file can be read."""

    path: Path
    size: int  # bytes in the file
    finished: bool  # footer and closing magic: written to its end
    readable_end: int  # byte offset where the complete records end (the size when finished)
    chunks: int  # complete chunks before readable_end (0 when finished: not scanned)
    t_end_ns: int | None  # latest message time of those chunks (None when finished or none)
    cut: str  # what ends the readable part ('' when finished)
    cut_chunk_ns: tuple[int, int] | None  # (first, last) message time of a chunk cut short, from its header

    @property
    def lost_bytes(self) -> int:
        return self.size - self.readable_end

    def describe(self) -> str:
        """One sentence for a reader's warning."""
        until = f'messages up to t = {self.t_end_ns * 1e-9:.1f} s' if self.t_end_ns is not None else 'no message'
        cut = ''
        if self.cut_chunk_ns is not None:
            cut = f' (a chunk of t = {self.cut_chunk_ns[0] * 1e-9:.1f}-{self.cut_chunk_ns[1] * 1e-9:.1f} s among them)'
        return (f'{self.path} was not finished ({self.cut}): read its {self.chunks} complete chunks, {until}; '
                f'the last {self.lost_bytes} bytes{cut} are not readable')


NO_MAGIC = 'a footer without the closing magic'  # every record complete, the file not closed
TAIL = FRAME + FOOTER_BODY + len(MAGIC)  # a finished file's last bytes: footer record, magic


def finished(data: bytes, size: int | None = None) -> bool:
    """Whether a file ends with a footer record and the closing magic: `data` its bytes, or
    only its last TAIL bytes with `size` the file's."""
    size = len(data) if size is None else size
    tail = data[-TAIL:]
    return (size >= len(MAGIC) + TAIL and len(tail) == TAIL and tail[-len(MAGIC):] == MAGIC
            and tail[0] == Opcode.FOOTER and struct.unpack_from('<Q', tail, 1)[0] == FOOTER_BODY)


def is_finished(path: Path) -> bool:
    """finished() from the file's tail alone."""
    with Path(path).open('rb') as f:
        size = f.seek(0, 2)
        f.seek(max(0, size - TAIL))
        return finished(f.read(), size)


@dataclass(frozen=True)
class Record:
    offset: int  # where its frame starts
    end: int  # where the next record starts
    record: McapRecord | None  # None: an opcode this reader skips (indexes, statistics, unknown)
    inner: tuple[McapRecord, ...] = ()  # a chunk's schemas, channels and messages


class Cut(Exception):
    """Where the complete records of a file end, and why."""

    def __init__(self, offset: int, why: str, chunk_ns: tuple[int, int] | None = None) -> None:
        super().__init__(why)
        self.offset, self.why, self.chunk_ns = offset, why, chunk_ns


PARSED: dict[Opcode, Any] = {Opcode.SCHEMA: Schema, Opcode.CHANNEL: Channel, Opcode.ATTACHMENT: Attachment,
                             Opcode.METADATA: Metadata, Opcode.CHUNK: Chunk, Opcode.MESSAGE: Message}


def records(data: bytes, decode_chunks: bool = True) -> Iterator[Record]:
    """Every complete record of an MCAP file's bytes, in file order, up to the footer or the
    first record that is cut short or damaged, where it raises Cut."""
    if data[:len(MAGIC)] != MAGIC:
        raise Cut(0, 'no MCAP magic at its start' if len(data) >= len(MAGIC) else 'shorter than the MCAP magic')
    at = len(MAGIC)
    view = memoryview(data)
    while True:
        if at == len(data):
            raise Cut(at, 'it ends between two records: no footer')
        if at + FRAME > len(data):
            raise Cut(at, f'cut inside the frame of the record at byte {at}')
        opcode, length = data[at], struct.unpack_from('<Q', data, at + 1)[0]
        body_at, end = at + FRAME, at + FRAME + length
        if end > len(data):
            chunk_ns = None
            if opcode == Opcode.CHUNK and body_at + 16 <= len(data):
                first, last = struct.unpack_from('<QQ', data, body_at)
                chunk_ns = (int(first), int(last))
            name = Opcode(opcode).name.lower() if opcode in Opcode._value2member_map_ else f'opcode {opcode:#x}'
            raise Cut(at, f'cut inside the {name} record at byte {at}, {length} bytes long', chunk_ns)
        if opcode == Opcode.FOOTER:
            return
        cls = PARSED.get(Opcode(opcode)) if opcode in Opcode._value2member_map_ else None
        if cls is None:
            yield Record(at, end, None)
            at = end
            continue
        stream = ReadDataStream(io.BytesIO(view[body_at:end]))
        try:
            rec: McapRecord = Message.read(stream, length) if cls is Message else cls.read(stream)
            inner: tuple[McapRecord, ...] = ()
            if isinstance(rec, Chunk) and decode_chunks:
                inner = tuple(breakup_chunk(rec, validate_crc=True))
        except (McapError, struct.error, EOFError, ValueError, KeyError, RuntimeError) as exc:
            raise Cut(at, f'damaged {cls.__name__.lower()} record at byte {at} ({type(exc).__name__}: {exc})') \
                from None
        yield Record(at, end, rec, inner)
        at = end


def condition(path: Path) -> Condition:
    """How much of the file is readable: finished (cheap: its tail), or the complete chunks
    found by reading its records' frames (chunks are not decompressed here)."""
    path = Path(path)
    if is_finished(path):
        size = path.stat().st_size
        return Condition(path, size, True, size, 0, None, '', None)
    data = path.read_bytes()
    chunks, t_end = 0, None
    try:
        for r in records(data, decode_chunks=False):
            if isinstance(r.record, Chunk) and r.record.data:
                chunks += 1
                t_end = max(t_end or 0, r.record.message_end_time)
    except Cut as cut:
        return Condition(path, len(data), False, cut.offset, chunks, t_end, cut.why, cut.chunk_ns)
    return Condition(path, len(data), False, len(data), chunks, t_end, NO_MAGIC, None)


@dataclass
class Salvage:
    """The complete content of an unfinished file, in file order."""

    condition: Condition
    schemas: dict[int, Schema]
    channels: dict[int, Channel]
    messages: list[Message]
    attachments: list[Attachment]
    metadata: list[Metadata]


def salvage(path: Path) -> Salvage:
    """Every schema, channel, message, attachment and metadata record of the complete part of
    a file (chunks decompressed and their CRCs checked)."""
    path = Path(path)
    data = path.read_bytes()
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    messages: list[Message] = []
    attachments: list[Attachment] = []
    metadata: list[Metadata] = []
    chunks, t_end = 0, None

    def take(rec: McapRecord) -> None:
        if isinstance(rec, Schema):
            schemas.setdefault(rec.id, rec)
        elif isinstance(rec, Channel):
            channels.setdefault(rec.id, rec)
        elif isinstance(rec, Message):
            messages.append(rec)
        elif isinstance(rec, Attachment):
            attachments.append(rec)
        elif isinstance(rec, Metadata):
            metadata.append(rec)

    fin = finished(data)
    try:
        for r in records(data):
            if r.record is not None:
                take(r.record)
            for inner in r.inner:
                take(inner)
            if isinstance(r.record, Chunk) and r.inner:
                chunks += 1
                t_end = max([t_end or 0, *(m.log_time for m in r.inner if isinstance(m, Message))])
        cond = Condition(path, len(data), fin, len(data), chunks, t_end, '' if fin else NO_MAGIC, None)
    except Cut as cut:
        cond = Condition(path, len(data), False, cut.offset, chunks, t_end, cut.why, cut.chunk_ns)
    return Salvage(cond, schemas, channels, messages, attachments, metadata)
