"""Serialised messages whose bytes are a function of their fields alone.

rclpy's serialize_message (Fast CDR) skips the alignment padding of the CDR stream without
writing it, so those bytes hold whatever the allocator's buffer held before: two
serialisations of one message differ (4 bytes after a 7-character frame_id, before the next
float64). `canonical` walks a message type's CDR layout (XCDR1, little endian: a 4-byte
encapsulation header, then each field aligned to its own size, up to 8, from the header's
end; strings and sequences a uint32 length first) and sets every padding byte, and any byte
after the last field, to zero. The walk reads only lengths, never changes a field: the
result deserialises to the same message.
"""
from __future__ import annotations

import functools
from typing import Any

from rclpy.serialization import serialize_message
from rosidl_parser.definition import (
    AbstractNestedType,
    AbstractSequence,
    AbstractString,
    Array,
    BasicType,
    NamespacedType,
)

from tugdp_ros.convert import message_class

SIZE = {'boolean': 1, 'octet': 1, 'char': 1, 'uint8': 1, 'int8': 1, 'int16': 2, 'uint16': 2, 'wchar': 2,
        'int32': 4, 'uint32': 4, 'float': 4, 'int64': 8, 'uint64': 8, 'double': 8, 'long double': 8}
HEADER = 4  # the encapsulation header; alignment counts from its end

# A layout: a tuple of steps, each (kind, size or layout, count)
#   'p': size-byte primitives, `count` of them (a fixed array or a scalar)
#   's': a string; 'S': a fixed array of `count` strings; 'q': a sequence of size-byte primitives
#   'n': a nested message (its layout), `count` of them; 'Q': a sequence of nested messages; 'T': of strings
Layout = tuple[tuple[str, Any, int], ...]


def _class(t: NamespacedType) -> Any:
    return message_class('/'.join((*t.namespaces, t.name)))


def _step(t: Any) -> tuple[str, Any, int]:
    count = 1
    if isinstance(t, AbstractNestedType):
        inner = t.value_type
        if isinstance(t, AbstractSequence):
            if isinstance(inner, BasicType):
                return ('q', SIZE[inner.typename], 0)
            if isinstance(inner, AbstractString):
                return ('T', 0, 0)
            return ('Q', layout(_class(inner)), 0)
        assert isinstance(t, Array)
        count, t = t.size, inner
        if isinstance(t, AbstractString):
            return ('S', 0, count)
    if isinstance(t, BasicType):
        return ('p', SIZE[t.typename], count)
    if isinstance(t, AbstractString):
        return ('s', 0, 1)
    return ('n', layout(_class(t)), count)


@functools.cache
def layout(cls: Any) -> Layout:
    """The CDR layout of a message class (its SLOT_TYPES, in field order)."""
    return tuple(_step(t) for t in cls.SLOT_TYPES)


def _zero_to(buf: bytearray, pos: int, align: int) -> int:
    pad = -(pos - HEADER) % align
    if pad:
        buf[pos:pos + pad] = bytes(pad)
    return pos + pad


def _length(buf: bytearray, pos: int) -> tuple[int, int]:
    pos = _zero_to(buf, pos, 4)
    return int.from_bytes(buf[pos:pos + 4], 'little'), pos + 4


def _walk(buf: bytearray, pos: int, steps: Layout) -> int:
    for kind, what, count in steps:
        if kind == 'p':
            pos = _zero_to(buf, pos, min(what, 8)) + what * count
        elif kind == 'n':
            for _ in range(count):
                pos = _walk(buf, pos, what)
        elif kind in 'sS':
            for _ in range(count):
                n, pos = _length(buf, pos)
                pos += n
        else:
            n, pos = _length(buf, pos)
            if kind == 'q':
                if n:
                    pos = _zero_to(buf, pos, min(what, 8)) + what * n
            elif kind == 'T':
                for _ in range(n):
                    k, pos = _length(buf, pos)
                    pos += k
            else:
                for _ in range(n):
                    pos = _walk(buf, pos, what)
    return pos


def canonical(data: bytes, cls: Any) -> bytes:
    """`data` (a serialised `cls`) with every padding byte and any trailing byte zero."""
    buf = bytearray(data)
    end = _walk(buf, HEADER, layout(cls))
    if end > len(buf):
        raise ValueError(f'{cls.__name__}: the serialised message ends at byte {end}, past its {len(buf)} bytes')
    buf[end:] = bytes(len(buf) - end)
    return bytes(buf)


def serialize(msg: Any) -> bytes:
    """serialize_message with its padding zero: the same message gives the same bytes."""
    return canonical(serialize_message(msg), type(msg))
