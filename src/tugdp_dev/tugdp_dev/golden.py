"""`scripts/tugdp golden`: regenerate tests/data/golden, the regression bag.

A short `paper` run across the real nodes (GOLDEN below), its bag and summary copied into
tests/data/golden/. Run it when behaviour changes on purpose, and commit the result with the
reason; tests/test_golden.py then guards the new behaviour.
"""
from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import TypedDict

from tugdp_dev import checkout

ROOT = checkout.ROOT
DEST = ROOT / 'tests' / 'data' / 'golden'


class Golden(TypedDict):
    scenario: str  # a bundled scenario's name
    seed: int
    duration_s: float  # s of sim time


GOLDEN: Golden = {'scenario': 'paper', 'seed': 20120927, 'duration_s': 30.0}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='scripts/tugdp golden', description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--dest', type=Path, default=DEST, help=f'where to write (default {DEST.relative_to(ROOT)})')
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix='tugdp-golden-') as tmp:
        out = Path(tmp) / 'run'
        r = subprocess.run([sys.executable, '-m', 'tugdp_dev.run', '--scenario', GOLDEN['scenario'],
                            '--seed', str(GOLDEN['seed']), '--duration', str(GOLDEN['duration_s']),
                            '--out', str(out)], stdout=subprocess.DEVNULL)
        if r.returncode != 0:
            print(f'tugdp golden: the run failed (exit {r.returncode}); {a.dest} left as it was', file=sys.stderr)
            return 1
        summary = json.loads((out / 'summary.json').read_text())
        summary['bag'] = 'bag'
        new = Path(tmp) / 'golden'
        new.mkdir()
        shutil.copytree(out / 'bag', new / 'bag')
        (new / 'summary.json').write_text(json.dumps(summary, indent=2) + '\n')
        if a.dest.exists():
            shutil.rmtree(a.dest)
        a.dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copytree(new, a.dest)
    size = sum(f.stat().st_size for f in a.dest.rglob('*') if f.is_file())
    print(f'tugdp golden: wrote {a.dest} ({size / 1e6:.2f} MB)', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
