"""Scenario files: complete, every value with source and reason, errors name the culprit."""
from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from tugdp_core import scenario
from tugdp_sim import bundled


def test_bundled_scenarios_load_with_reasons() -> None:
    names = bundled.names()
    assert {'paper', 'paper-feasible', 'dp-tuned', 'fleet-tolerant'} <= set(names)
    for name in names:
        sc = bundled.load(name)
        assert sc.name == name
        assert set(sc.leaves) == set(scenario.SPEC)
        for key, leaf in sc.leaves.items():
            assert leaf.source in scenario.SOURCES and leaf.reason, key


def test_feasible_differs_only_in_the_two_options() -> None:
    a, b = bundled.load('paper'), bundled.load('paper-feasible')
    diff = {k for k in a.leaves if a[k] != b[k]}
    assert diff == {'meta.name', 'meta.description', 'guidance.thrust_aware', 'smc.bias_feedforward'}


def _write(tmp_path: Path, mutate) -> Path:
    data = yaml.safe_load(bundled.resolve('paper').read_text())
    mutate(data)
    p = tmp_path / 'bad.yaml'
    p.write_text(yaml.safe_dump(data))
    return p


@pytest.mark.parametrize('mutate, message', [
    (lambda d: d['smc'].update(gain={'value': 1, 'source': 'ours', 'reason': 'x'}), "unknown key 'smc.gain'"),
    (lambda d: d['ship'].pop('M'), 'missing keys ship.M'),
    (lambda d: d['smc']['delta'].update(value=[0.01, -1.0, 0.01]), 'smc.delta'),
    (lambda d: d['tugs']['push_angle_deg'].update(value=[45, 45, 135, -135]), 'tug 2.*out of the hull'),
    (lambda d: d['run']['seed'].update(value=1.5), 'run.seed'),
    (lambda d: d['bias']['T_s'].pop('reason'), 'bias.T_s.*reason'),
    (lambda d: d['sensors']['gnss_rate_hz'].update(value=3.0), 'gnss_rate_hz'),
    (lambda d: d['observer']['K3'].update(value=[8.0, 1.6, 0.2]), 'K3/K4'),
])
def test_bad_files_name_file_and_key(tmp_path: Path, mutate, message: str) -> None:
    p = _write(tmp_path, mutate)
    with pytest.raises(scenario.ScenarioError, match=message) as exc:
        bundled.load(str(p))
    assert str(p) in str(exc.value)


def test_the_core_knows_no_scenario_directory(tmp_path: Path) -> None:
    """A bare name needs the directory its caller hands the core; a path needs none, and
    `extends` is looked up beside the file that says it."""
    with pytest.raises(scenario.ScenarioError, match="scenario 'paper': not a file, and no scenario directory"):
        scenario.load('paper')
    assert scenario.load('paper', bundled.directory()).name == 'paper'
    child = tmp_path / 'child.yaml'
    (tmp_path / 'paper.yaml').write_text(bundled.resolve('paper').read_text())
    child.write_text('extends: paper\nmeta:\n  name: {value: child, source: ours, reason: a test}\n'
                     '  description: {value: x, source: ours, reason: a test}\n')
    assert scenario.load(str(child))['run.seed'] == bundled.load('paper')['run.seed']


def test_unknown_scenario_lists_bundled() -> None:
    with pytest.raises(scenario.ScenarioError, match='paper-feasible'):
        bundled.load('no-such-scenario')


def test_a_stored_scenario_without_a_later_key_takes_its_legacy_value(monkeypatch: pytest.MonkeyPatch,
                                                                       tmp_path: Path) -> None:
    """A bag recorded before a key existed stays readable: the key takes the value that
    reproduces runs of then; a key without a legacy value stays required."""
    import dataclasses

    from tugdp_core import spec
    sc = bundled.load('paper')
    text = scenario.dump(sc)
    key = 'allocation.eps'
    data = yaml.safe_load(text)
    del data['allocation']['eps']
    old = yaml.safe_dump(data)
    with pytest.raises(scenario.ScenarioError, match=r'missing keys allocation\.eps'):
        scenario.load_text(old, Path('bag/scenario.yaml'))
    monkeypatch.setitem(spec.SPEC, key, dataclasses.replace(spec.SPEC[key], legacy=0.0001))
    back = scenario.load_text(old, Path('bag/scenario.yaml'))
    assert back[key] == 0.0001 and 'recorded before the key existed' in back.leaves[key].reason
    with pytest.raises(scenario.ScenarioError, match='missing keys'):  # files stay strict
        p = tmp_path / 'old.yaml'
        p.write_text(old)
        bundled.load(str(p))
