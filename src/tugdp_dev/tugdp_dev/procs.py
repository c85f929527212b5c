"""Whether a process, or a process group, is still there (imports nothing of ROS)."""
from __future__ import annotations

import os


def alive(pid: int, group: bool = False) -> bool:
    """Whether process `pid` exists (with `group`: any process of process group `pid`); one
    this process may not signal exists too. A zombie exists until it is reaped."""
    try:
        (os.killpg if group else os.kill)(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
