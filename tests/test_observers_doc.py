"""docs/observers.md is what its committed sweep data renders to (the data's freshness is not
checked here: the sweep is `scripts/tugdp observers`)."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from tugdp_analysis.summary import HEADING_CRITERION_DEG, POSITION_CRITERION_M
from tugdp_dev import observers
from tugdp_dev.observer_task import FIRST_SEED, SEAS, VARIANTS

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / 'docs' / 'data' / 'observers.json'


@pytest.fixture(scope='module')
def data() -> dict:
    return json.loads(DATA.read_text())


def test_the_document_is_its_data_rendered(data: dict, tmp_path: Path) -> None:
    assert (ROOT / 'docs' / 'observers.md').read_text() == observers.render(data, tmp_path)
    assert {p.name for p in tmp_path.iterdir()} == {'observers_spectra.png', 'observers_bias.png'}


def test_every_cell_runs_consecutive_unseen_seeds_and_its_flags_agree_with_its_numbers(data: dict) -> None:
    cols = data['columns']
    assert data['first_seed'] == FIRST_SEED and data['band'] == list(observers.BAND)
    for key, cell in data['cells'].items():
        sea, variant = key.split('|')
        assert sea in SEAS and variant in VARIANTS
        rows = [dict(zip(cols, r, strict=True)) for r in cell['rows']]
        assert [r['seed'] for r in rows] == list(range(FIRST_SEED, FIRST_SEED + len(rows))), key
        for r in rows:
            assert r['criterion_0'] == (r['final_position_error_m'] <= POSITION_CRITERION_M), (key, r['seed'])
            assert r['criterion_1'] == (r['final_heading_error_deg'] <= HEADING_CRITERION_DEG), (key, r['seed'])
            assert (r['observer_rms_position_error_m'] is None) == (variant == 'oracle')
