"""`rosdep install --from-paths src` resolves every system key of tugdp's package.xml files on a
real Jazzy install: each is rosdistro's (its rosdep/python.yaml, checked on 2026-08-22) or
defined in rosdep/tugdp.yaml, whose pip packages requirements.lock pins."""
from __future__ import annotations

import xml.etree.ElementTree as ET

import yaml
from conftest import ROOT

# The python keys tugdp uses that ros/rosdistro's rosdep/python.yaml defines (as of 2026-08-22)
UPSTREAM = {'python3-jinja2', 'python3-matplotlib', 'python3-numpy', 'python3-pil', 'python3-pymap3d',
            'python3-pyproj', 'python3-pytest', 'python3-scipy', 'python3-websockets', 'python3-yaml'}
DEPENDS = ('depend', 'exec_depend', 'build_depend', 'test_depend', 'buildtool_depend')


def system_keys() -> dict[str, set[str]]:
    """Each python3-* key of a package.xml, with the packages that use it."""
    used: dict[str, set[str]] = {}
    for xml in sorted((ROOT / 'src').glob('*/package.xml')):
        for e in ET.parse(xml).getroot():
            if e.tag in DEPENDS and e.text and e.text.startswith('python3-'):
                used.setdefault(e.text, set()).add(xml.parent.name)
    return used


def ours() -> dict[str, dict]:
    return yaml.safe_load((ROOT / 'rosdep' / 'tugdp.yaml').read_text())


def test_every_key_is_rosdistros_or_ours_and_ours_are_used_and_not_upstream() -> None:
    used, defined = system_keys(), ours()
    missing = sorted(set(used) - UPSTREAM - set(defined))
    assert missing == [], f'no rosdep definition for {missing} (used by {[sorted(used[k]) for k in missing]})'
    assert sorted(set(defined) - set(used)) == []  # nothing defined that nothing uses
    assert sorted(set(defined) & UPSTREAM) == []  # and nothing that would shadow rosdistro's


def test_our_keys_install_the_pinned_pip_packages_on_debian_and_ubuntu() -> None:
    pins = {line.split('==')[0].lower() for line in (ROOT / 'requirements.lock').read_text().splitlines()
            if '==' in line and not line.startswith('#')}
    for key, rules in ours().items():
        assert set(rules) == {'debian', 'ubuntu'}, key
        for os_name, rule in rules.items():
            packages = rule['pip']['packages']
            assert packages and {p.lower() for p in packages} <= pins, (key, os_name, packages)
