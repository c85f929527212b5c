"""The checkout the development tools work on (its docs/, tests/data/, runs/, scripts/).

The tools are installed (install/tugdp_dev), so where their modules lie says nothing of the
checkout: scripts/tugdp names it in TUGDP_ROOT; without that, it is the nearest of the current
directory and its parents that holds scripts/tugdp and src/tugdp_dev.
"""
from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

ROOT_ENV = 'TUGDP_ROOT'  # set by scripts/tugdp (tugdp_env.bootstrap.loopback_env)


class CheckoutError(RuntimeError):
    pass


def find(env: Mapping[str, str], cwd: Path) -> Path:
    """The checkout TUGDP_ROOT names, else the nearest one holding `cwd`."""
    given = env.get(ROOT_ENV)
    if given:
        return Path(given).resolve()
    for folder in (cwd, *cwd.parents):
        if (folder / 'scripts' / 'tugdp').is_file() and (folder / 'src' / 'tugdp_dev').is_dir():
            return folder
    raise CheckoutError(f'{cwd} is not inside a tugdp checkout and {ROOT_ENV} is not set: '
                        'run the tool through scripts/tugdp')


ROOT = find(os.environ, Path.cwd().resolve())
