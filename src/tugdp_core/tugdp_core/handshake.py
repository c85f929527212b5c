"""The words of a tug's handshake with the plant, and of the launcher's fault gates, on
system/ready (std_msgs/String; docs/interfaces.md). Plain text, so a tug of the user's,
importing nothing from tugdp, can speak it.

    tug_i join <nonce>                     a tug asks to join (nonce: its process's own)
    plant grants tug_i <nonce> from <k>    the plant sums its reports from step k
    plant lost tug_i                       the plant counts it lost (it asks again)
    tugdp_launcher@<k> [tug_i]             the launcher has played the fault at gate k
                                           (and awaits tug_i's request to join)
"""
from __future__ import annotations

from tugdp_core.graph import TIME_AUTHORITY, tug_of

LAUNCHER = 'tugdp_launcher'  # the launcher's node name and word


def join_request(name: str, nonce: str) -> str:
    return f'{name} join {nonce}'


def grant(name: str, nonce: str, k: int) -> str:
    return f'{TIME_AUTHORITY} grants {name} {nonce} from {k}'


def lost(name: str) -> str:
    return f'{TIME_AUTHORITY} lost {name}'


def release(k: int, tug: str = '') -> str:
    return f'{LAUNCHER}@{k} {tug}'.rstrip()


def parse(word: str) -> tuple[str, ...]:
    """A word split in its fields: ('join', tug, nonce), ('grants', tug, nonce, k), ('lost',
    tug), ('release', k, tug or ''); () for any other word on system/ready."""
    f = word.split()
    if len(f) == 3 and f[1] == 'join' and tug_of(f[0]):
        return 'join', f[0], f[2]
    if len(f) == 6 and f[0] == TIME_AUTHORITY and f[1] == 'grants' and f[4] == 'from' and f[5].isdigit():
        return 'grants', f[2], f[3], f[5]
    if len(f) == 3 and f[0] == TIME_AUTHORITY and f[1] == 'lost' and tug_of(f[2]):
        return 'lost', f[2]
    if f and f[0].startswith(f'{LAUNCHER}@') and f[0].removeprefix(f'{LAUNCHER}@').isdigit() and len(f) <= 2:
        return 'release', f[0].removeprefix(f'{LAUNCHER}@'), f[1] if len(f) == 2 else ''
    return ()
