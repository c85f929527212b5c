"""The scenarios tugdp ships (share/tugdp_sim/scenarios once installed; src/tugdp_sim/scenarios
in a checkout), handed to the core's scenario loader, which knows no directory of its own."""
from __future__ import annotations

from pathlib import Path

from tugdp_core import scenario

PACKAGE = 'tugdp_sim'


def directory() -> Path:
    """The bundled scenarios: the installed share/tugdp_sim/scenarios, else the source tree's."""
    try:
        from ament_index_python.packages import get_package_share_directory
        installed = Path(get_package_share_directory(PACKAGE)) / 'scenarios'
        if installed.is_dir():
            return installed
    except (ImportError, LookupError, ValueError):
        pass
    return Path(__file__).resolve().parents[1] / 'scenarios'  # the source tree


def load(name_or_file: str) -> scenario.Scenario:
    """A bundled scenario by name (`paper`), or any scenario file by path."""
    return scenario.load(name_or_file, directory())


def resolve(name_or_file: str) -> Path:
    return scenario.resolve(name_or_file, directory())


def names() -> list[str]:
    """Every bundled scenario's name."""
    return sorted(p.stem for p in directory().glob('*.yaml'))
