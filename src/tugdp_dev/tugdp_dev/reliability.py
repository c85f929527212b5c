"""`scripts/tugdp reliability [--runs DIR ... | --render-only]`: regenerate docs/reliability.md.

Runs the bundled fault scenarios (tug-loss, gnss-outage, gnss-outliers) across the real
nodes, or reads finished runs given with --runs, writes their summaries to
docs/data/faults.json and renders the document from it with templates/reliability.md.j2: the
table of what each fault did, measured from its bag, with the fault's values read from its
scenario; the process and input faults are described with the tests that prove them.
--render-only renders the document from the committed docs/data/faults.json and runs nothing.
"""
from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from tugdp_core import build as core_build
from tugdp_core import scenario
from tugdp_dev import checkout
from tugdp_dev.reproduction import Quote, StaleData, environment, expect
from tugdp_ros import relay
from tugdp_sim import bundled

ROOT = checkout.ROOT
DOC = ROOT / 'docs' / 'reliability.md'
DATA = ROOT / 'docs' / 'data' / 'faults.json'
# The tugs' faults beyond a contact loss: their radio link, their process killed, restarted;
# each on the paper's four tugs and on the six-tug fleet
TUG_SCENARIOS = ('tug-link-loss', 'fleet-tolerant-link-loss', 'tug-silent', 'fleet-tolerant-silent', 'tug-restart',
                 'fleet-tolerant-restart')
SCENARIOS = ('tug-loss', 'gnss-outage', 'gnss-outliers', *TUG_SCENARIOS)


def lost(s: dict[str, Any]) -> str:
    return 'none' if s['missed_deadlines'] == 0 else f'{s["missed_deadlines"]} missed deadlines'


def check(summaries: dict[str, dict[str, Any]], scenarios: dict[str, scenario.Scenario]) -> None:
    """The fault runs were made with the scenarios as they are now (else StaleData)."""
    for name, s in summaries.items():
        sc = scenarios[name]
        expect(f'{name}: seed', s['seed'], sc['run.seed'])
        expect(f'{name}: duration', s['sim_duration_s'], sc['run.duration_s'])
        f = s['faults']
        if 'tug_loss' in f:
            expect(f'{name}: lost tug and its times', [f['tug_loss'][k] for k in ('tug', 'lost_s', 'back_s')],
                   [sc['faults.tug_lost'], sc['faults.tug_lost_s'], sc['faults.tug_back_s']])
        if 'gnss_outage' in f:
            outage = f['gnss_outage']
            expect(f'{name}: outage', [outage['start_s'], outage['end_s']], sc['faults.gnss_outage_s'])
        if 'gnss_outliers' in f:
            expect(f'{name}: outliers', [f['gnss_outliers']['probability'], f['gnss_outliers']['size_m']],
                   [sc['faults.gnss_outlier_probability'], sc['faults.gnss_outlier_size_m']])


CHAOS = ROOT / 'docs' / 'data' / 'chaos.json'  # written by scripts/tugdp chaos --doc
TUGS_BENCH = ROOT / 'docs' / 'data' / 'tugs_bench.json'  # written by scripts/tugdp bench --tugs-only --doc


def render(summaries: dict[str, dict[str, Any]], chaos: dict[str, Any] | None = None) -> str:
    """docs/reliability.md from the fault runs' summaries (docs/data/faults.json), their
    scenarios, and the chaos campaign (docs/data/chaos.json when `chaos` is None)."""
    if chaos is None and CHAOS.is_file():
        chaos = json.loads(CHAOS.read_text())
    scenarios = {name: bundled.load(name) for name in summaries}
    check(summaries, scenarios)
    paper = bundled.load('paper')
    fleet = bundled.load('fleet-tolerant')

    def base(sc: scenario.Scenario) -> scenario.Scenario:  # the scenario a fault scenario extends
        return fleet if sc.name.startswith('fleet-tolerant') else paper
    changed = {name: [k for k, leaf in sc.leaves.items()
                      if not k.startswith('meta.') and leaf != base(sc).leaves[k]]
               for name, sc in scenarios.items()}  # what each fault scenario's overrides set
    return environment().get_template('reliability.md.j2').render(
        runs=summaries, q={name: Quote(sc) for name, sc in scenarios.items()}, changed=changed,
        changed_sources=sorted({scenarios[n].leaves[k].source for n, keys in changed.items() for k in keys}),
        lost=lost, tug_scenarios=TUG_SCENARIOS, chaos=chaos,
        tugs_bench=json.loads(TUGS_BENCH.read_text()) if TUGS_BENCH.is_file() else None,
        n_tugs={name: core_build.tugs(sc).n for name, sc in scenarios.items()},
        flush=Quote(paper), relay_close_s=relay.CLOSE_S)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='scripts/tugdp reliability', description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--runs', nargs='+', type=Path, help='finished run directories of the fault scenarios')
    ap.add_argument('--only', nargs='+', choices=SCENARIOS, metavar='NAME',
                    help='run only these scenarios; the others keep their runs in docs/data/faults.json')
    ap.add_argument('--render-only', action='store_true',
                    help='render docs/reliability.md from the committed docs/data/faults.json; run nothing')
    a = ap.parse_args(argv)
    if a.render_only:
        if a.runs:
            ap.error('--render-only reads docs/data/faults.json: no --runs')
        try:
            DOC.write_text(render(json.loads(DATA.read_text())))
        except StaleData as exc:
            print(f'tugdp reliability: {exc}', file=sys.stderr)
            return 1
        print(f'tugdp reliability: rendered {DOC} from {DATA}', file=sys.stderr)
        return 0
    summaries: dict[str, dict[str, Any]] = {}
    with tempfile.TemporaryDirectory(prefix='tugdp-reliability-') as tmp:
        dirs = a.runs or []
        if not dirs:
            for name in a.only or SCENARIOS:
                d = Path(tmp) / name
                print(f'tugdp reliability: running {name} across the nodes ...', file=sys.stderr)
                r = subprocess.run([sys.executable, '-m', 'tugdp_dev.run', '--scenario', name, '--out', str(d)],
                                   stdout=subprocess.DEVNULL)
                if r.returncode != 0:
                    kept = ROOT / 'runs' / f'reliability-failed-{name}-{time.strftime("%Y%m%dT%H%M%S")}'
                    kept.parent.mkdir(parents=True, exist_ok=True)
                    shutil.move(str(d), kept)  # its logs and bag say why; the temporary folder goes
                    print(f'tugdp reliability: {name} failed (exit {r.returncode}); doc left as it was; the run '
                          f'is kept in {kept}', file=sys.stderr)
                    return 1
                dirs.append(d)
        for d in dirs:
            s = json.loads((d / 'summary.json').read_text())
            summaries[s['scenario']] = s
    if a.only or a.runs:  # the scenarios not run now keep their committed runs
        kept = json.loads(DATA.read_text()) if DATA.is_file() else {}
        summaries = {name: summaries.get(name, kept.get(name)) for name in SCENARIOS
                     if summaries.get(name, kept.get(name)) is not None}
    DATA.parent.mkdir(parents=True, exist_ok=True)
    DATA.write_text(json.dumps(summaries, indent=2) + '\n')
    DOC.write_text(render(json.loads(DATA.read_text())))  # exactly what --render-only renders
    print(f'tugdp reliability: wrote {DOC}', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
