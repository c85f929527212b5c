"""`scripts/tugdp capability-doc [--validate | --fleet-search] [--scenario NAME] [--jobs N] [--address A] [--fresh]`:
regenerate docs/capability.md.

Without options it renders the document from the committed docs/data/capability.json,
docs/data/capability_validation.json and docs/data/fleet.json with templates/capability.md.j2,
redraws docs/figures/capability.png from the same data, and runs nothing. Every number in the
document is read from that data or from the scenarios, and the render first checks that the
data's LP is the LP of the scenarios as they are now (to within rounding).

--validate recomputes the LP (tugdp_analysis.capability_lp) and the time-domain validation
(tugdp_analysis.capability_validation; minutes, default scenario paper-feasible) into
docs/data/capability.json, docs/data/capability_validation.json and docs/figures/capability.png.
--fleet-search reruns the fleet search (tugdp_analysis.fleet_search; default scenario
fleet-tolerant) into docs/data/fleet.json and docs/figures/capability_fleet.png. Either then
renders the document. The installed tool `capability` computes the same into a folder of its own.
Both run on the sweep layer (tugdp_analysis.sweep: --jobs local worker processes or the Dask
scheduler at --address), their finished tasks kept in runs/capability-doc/sweep.sqlite of the
repository (STORE): an interrupted run resumes, --fresh starts over.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import jinja2
import numpy as np

from tugdp_analysis import capability_validation, fleet_search, sweep
from tugdp_analysis.capability_lp import arcs, held_value, lp_result, plot, report
from tugdp_analysis.capability_validation import OBSERVER_VARIANTS
from tugdp_core import fleet, scenario
from tugdp_core.tugs import configuration_matrix
from tugdp_dev import checkout
from tugdp_sim import bundled

ROOT = checkout.ROOT
TEMPLATES = Path(__file__).resolve().parent / 'templates'
DOC = ROOT / 'docs' / 'capability.md'
LP_DATA = ROOT / 'docs' / 'data' / 'capability.json'
VALIDATION_DATA = ROOT / 'docs' / 'data' / 'capability_validation.json'
FIGURE = ROOT / 'docs' / 'figures' / 'capability.png'
FLEET_DATA = ROOT / 'docs' / 'data' / 'fleet.json'
FLEET_FIGURE = ROOT / 'docs' / 'figures' / 'capability_fleet.png'
STORE = ROOT / 'runs' / 'capability-doc' / sweep.STORE_NAME  # the sweeps' results, kept out of docs/
CHECKED = ('directions_deg', 'intact_n', 'single_loss_n', 'load_model', 'tugs')  # the LP's keys the render checks
# The data and a fresh LP agree to within rounding: the zonotope's facets give the same
# capability in a different last bit on another CPU.
REL_TOL, ABS_TOL_N = 1e-9, 1e-12


# --- the data against the scenarios now --------------------------------------------------------

def same(a: object, b: object) -> bool:
    """Equal data, numbers to within REL_TOL (or ABS_TOL_N)."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    numbers = (int, float)
    if isinstance(a, numbers) and isinstance(b, numbers) and not isinstance(a, bool) and not isinstance(b, bool):
        return math.isclose(a, b, rel_tol=REL_TOL, abs_tol=ABS_TOL_N)
    return bool(a == b)


def check(lp: dict[str, Any], name: str, source: Path, option: str) -> None:
    """lp (read from source) is the LP of scenario `name` now, else ValueError naming what to rerun."""
    fresh = lp_result(bundled.load(name))
    for key in CHECKED:
        if not same(fresh[key], lp[key]):
            raise ValueError(f'{source}: {key} differs from the LP of scenario {name} now; '
                             f'rerun scripts/tugdp capability-doc {option}')


# --- the document ------------------------------------------------------------------------------

RUN_HEADER = ('| run | tugs | lost at (s) | final position error (m) | final heading error (deg) '
              '| consequence before the loss: OK / WARN / ERROR (s) | after it: OK / WARN / ERROR (s) |\n'
              + '| --- ' * 7 + '|')
WORDS = ('zero', 'one', 'two', 'three', 'four', 'five', 'six', 'seven', 'eight', 'nine', 'ten')
VALIDATION_HEADER = ('| from (deg) | LP (N) | LP: tugs at f_max | held, matched (N) | / LP | fails on '
                     '| held, as configured (N) | / LP | fails on |\n' + '| --- ' * 9 + '|')
LOSS_HEADER = ('| tug lost | from (deg) | LP (N) | held (N) | / LP | no load: max distance (m), heading (deg) '
               '| from (deg), load (N): max distance (m), heading (deg) |\n' + '| --- ' * 7 + '|')


def pct(x: float) -> str:
    return f'{100 * x:.1f} %'


def span(xs: list[float], fmt: Callable[[float], str] = pct) -> str:
    """'a' if every value prints the same, else 'a to b'."""
    lo, hi = fmt(min(xs)), fmt(max(xs))
    return lo if lo == hi else f'{lo} to {hi}'


def rows_lp(lp: dict[str, Any]) -> list[str]:
    """The LP table: intact, each single loss, and the worst per direction."""
    degrees, n = lp['directions_deg'], len(lp['directions_deg'])

    def arc_text(values: list[float]) -> str:
        found = arcs(values, degrees)
        if all(x > 1e-9 for x in values):
            return 'all'
        return 'none' if not found else ', '.join(f'{a:g}-{b:g} deg' for a, b in found)

    def row(case: str, values: list[float], w: dict[str, Any]) -> str:
        at = (f'the {w["zero_directions"]} with none' if w['zero_directions'] > 3
              else ', '.join(f'{d:g}' for d in w['directions_deg']))
        return (f'| {case} | {w["value_n"]:.3f} | {at} | {max(values):.3f} | {arc_text(values)} '
                f'| {w["zero_directions"]} of {n} |')

    out = [row('intact', lp['intact_n'], lp['worst']['intact'])]
    out += [row(f'tug {k} lost', v, lp['worst']['single_loss'][k]) for k, v in lp['single_loss_n'].items()]
    out.append(row('worst single loss per direction', lp['worst_single_loss_n'], lp['worst']['worst_single_loss']))
    return out


def largest_held(r: dict[str, Any]) -> dict[str, Any] | None:
    held = [x for x in r['runs'] if x['held']]
    return max(held, key=lambda x: x['load_n']) if held else None


def smallest_failed(r: dict[str, Any]) -> dict[str, Any] | None:
    failed = [x for x in r['runs'] if not x['held']]
    return min(failed, key=lambda x: x['load_n']) if failed else None


def fails_on(r: dict[str, Any]) -> str:
    f = smallest_failed(r)
    return ' and '.join(f['failed_on']) if f else 'nothing up to 2x the LP'


def fleet_context(fl: dict[str, Any]) -> dict[str, Any]:
    """The fleet section's rows and numbers from fleet.json."""
    t = fl['lp']['tugs']
    edges = [fleet.edge_of(x, y, math.radians(a)) or 'off the outline' for x, y, a in zip(
        t['contact_x_m'], t['contact_y_m'], t['push_angle_deg'], strict=True)]
    per_loss = {k: c['value_n'] for k, c in fl['lp']['worst']['single_loss'].items()}
    worst_tug = min(per_loss, key=lambda k: per_loss[k])
    return {
        'fleet_tug_rows': [f'| {i + 1} | {e} | {x:.3f} | {y:.3f} | {a:.1f} |' for i, (e, x, y, a) in enumerate(zip(
            edges, t['contact_x_m'], t['contact_y_m'], t['push_angle_deg'], strict=True))],
        'fleet_count_rows': [f'| {r["tugs"]} | {r["worst_n"]:.4f} | {r["covered"]} of {r["cases"]} | '
                             f'{"yes" if r["tolerant"] else "no"} | {r["evaluations"]} |' for r in fl['counts']],
        'fleet_run_rows': [RUN_HEADER] + [
            f'| `{r["scenario"]}` | {r["tugs"]} | {r["lost_s"]:g} | {r["final_position_error_m"]:.4f} | '
            f'{r["final_heading_error_deg"]:.3f} | ' + ' / '.join(f'{x:.1f}' for x in r['before_s']) + ' | '
            + ' / '.join(f'{x:.1f}' for x in r['after_s']) + ' |'
            for r in ((fl['runs']['fleet'], fl['runs']['four']) if fl.get('runs') else ())],
        'fleet_rows': rows_lp(fl['lp']),
        'four_back_s': bundled.load(fl['runs']['four']['scenario'])['faults.tug_back_s'] if fl.get('runs') else 0,
        'fleet_worst_tug': worst_tug, 'fleet_worst_tug_n': per_loss[worst_tug]}


def environment() -> jinja2.Environment:
    """The templates' environment: strict (an unknown name fails), with the number filters."""
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(TEMPLATES), undefined=jinja2.StrictUndefined,
                             trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True)
    env.filters.update(num=lambda x: f'{float(x):g}', f3=lambda x: f'{float(x):.3f}',
                       mm=lambda x: f'{1000 * float(x):.0f} mm',
                       words=lambda n: WORDS[n] if 0 <= n < len(WORDS) else str(n))
    return env


def lp_context(lp: dict[str, Any]) -> dict[str, Any]:
    """The LP section's table and numbers: the fleet, the weakest directions and their tugs,
    the directions each single loss keeps, whether any loss leaves B short of rank 3."""
    degrees, n = lp['directions_deg'], len(lp['directions_deg'])
    survive = n - lp['worst']['worst_single_loss']['zero_directions']
    weakest = [lp['intact_tugs_at_f_max'][degrees.index(d)] for d in lp['worst']['intact']['directions_deg']]
    worst_n = lp['worst']['intact']['value_n']
    t = lp['tugs']
    B = configuration_matrix(np.array(t['contact_x_m']), np.array(t['contact_y_m']), np.radians(t['push_angle_deg']))
    return dict(
        n_tugs=len(lp['tugs']['f_max_n']), n_dirs=n,
        fmax=', '.join(sorted({f'{x:g}' for x in lp['tugs']['f_max_n']})), point=lp['load_model']['point_m'],
        lp_rows=rows_lp(lp),
        loss_rank3=all(np.linalg.matrix_rank(np.delete(B, i, axis=1)) == 3 for i in range(B.shape[1])),
        weakest_tugs=', '.join('+'.join(map(str, t)) for t in weakest),
        weakest_single=all(len(t) == 1 and abs(worst_n - lp['tugs']['f_max_n'][t[0] - 1]) < 1e-9 for t in weakest),
        positive_counts=', '.join(str(n - c['zero_directions']) for c in lp['worst']['single_loss'].values())
        + f' of the {n} directions (tugs ' + ', '.join(lp['worst']['single_loss']) + ' lost)',
        survive='no direction keeps capability after every single loss' if survive == 0
        else f'{survive} directions keep capability after every single loss')


def validation_rows(v: dict[str, Any]) -> list[str]:
    """The validation table: each direction's LP value against what each observer variant held."""
    return [VALIDATION_HEADER] + [
        f'| {r["direction_deg"]:g} | {r["lp_n"]:.3f} | {", ".join(map(str, r["lp_tugs_at_f_max"]))} | '
        + ' | '.join(f'{"&ge; " if r[k]["held_n"] is None else ""}{held_value(r[k]):.3f} | '
                     f'{held_value(r[k]) / r["lp_n"]:.3f} | {fails_on(r[k])}' for k in OBSERVER_VARIANTS) + ' |'
        for r in v['directions']]


def loss_rows(v: dict[str, Any]) -> list[str]:
    """The single-loss table: each lost tug's weakest direction, the LP and the held load, and
    the runs with no load and with the load from the direction with none left."""
    rows = [LOSS_HEADER]
    for r in v['single_loss']:
        z, a = r['zero_load'], r['zero_direction']
        rows.append(
            f'| {r["tug"]} | {r["direction_deg"]:g} | {r["lp_n"]:.3f} | {held_value(r["matched"]):.3f} | '
            f'{held_value(r["matched"]) / r["lp_n"]:.3f} | '
            f'{z["max_distance_m"]:.3f}, {z["max_heading_error_deg"]:.1f} | '
            f'{r["zero_direction_deg"]:g}, {r["zero_direction_load_n"]:.3f}: {a["max_distance_m"]:.2f}, '
            f'{a["max_heading_error_deg"]:.0f} |')
    return rows


def validation_context(v: dict[str, Any]) -> dict[str, Any]:
    """How far the held loads are from the LP (per observer variant: the worst deviation and its
    direction, the mean, least and largest ratio) and the single-loss runs' worst motions."""
    rows, losses = v['directions'], v['single_loss']
    ratio = {k: [held_value(r[k]) / r['lp_n'] for r in rows] for k in OBSERVER_VARIANTS}
    dev = {k: [abs(x - 1.0) for x in ratio[k]] for k in OBSERVER_VARIANTS}
    return dict(
        worst_dev={k: max(x) for k, x in dev.items()},
        worst_dev_dir={k: rows[int(np.argmax(x))]['direction_deg'] for k, x in dev.items()},
        mean_ratio={k: float(np.mean(x)) for k, x in ratio.items()},
        min_ratio={k: min(x) for k, x in ratio.items()}, max_ratio={k: max(x) for k, x in ratio.items()},
        any_zero_held=any(r['zero_load']['held'] for r in losses),
        zero_load_worst={'distance': max(r['zero_load']['max_distance_m'] for r in losses),
                         'heading': max(r['zero_load']['max_heading_error_deg'] for r in losses)},
        zero_dir_worst={'distance': max(r['zero_direction']['max_distance_m'] for r in losses),
                        'heading': max(r['zero_direction']['max_heading_error_deg'] for r in losses)})


def limits_context(v: dict[str, Any]) -> dict[str, Any]:
    """What limits the held load: the directions where the matched runs fail on heading first
    and those where they fail on position (the failed run closest to the LP, the transient at
    the largest held load), the heading-limited runs' motions and saturation; and the
    configured observer's runs (its bias estimate's share, saturation, offsets)."""
    rows = v['directions']
    matched_fail = {r['direction_deg']: smallest_failed(r['matched']) for r in rows}
    by_heading = [r for r in rows if (f := matched_fail[r['direction_deg']]) and f['failed_on'] == ['heading']]
    by_position = [r for r in rows if r not in by_heading]
    at_held = {r['direction_deg']: largest_held(r['matched']) for r in rows}

    def listing(rs: list[dict[str, Any]]) -> str:
        return ', '.join(f'{r["direction_deg"]:g}' for r in rs)

    def ratios(rs: list[dict[str, Any]]) -> str:
        return span([held_value(r['matched']) / r['lp_n'] for r in rs])

    slow_rows = [(r, x) for r in by_position for x in r['matched']['runs']
                 if not x['held'] and x['load_n'] < r['lp_n'] and 'position' in x['failed_on']]
    slow = None
    if slow_rows:  # the failed run closest to the LP value
        slow_r, slow_x = max(slow_rows, key=lambda rx: rx[1]['load_n'] / rx[0]['lp_n'])
        slow = {'direction': slow_r['direction_deg'], 'ratio': slow_x['load_n'] / slow_r['lp_n'],
                'transient': slow_x['transient_max_distance_m'], 'late': slow_x['max_distance_m']}
    heading_runs = [x for r in by_heading if (x := at_held[r['direction_deg']])]
    limiting = [r['lp_tugs_at_f_max'] for r in by_heading]
    saturation = [max(x['at_f_max_share'][t - 1] for t in tugs) for x, tugs in zip(heading_runs, limiting, strict=True)]
    conf_held = [largest_held(r['configured']) for r in rows]
    shares = [s for x in conf_held if x for s in x['b_hat_share'] if s is not None]
    ahead = [x['mean_distance_m'] for r, x in zip(rows, conf_held, strict=True)
             if x and r['direction_deg'] % 180.0 == 0.0]
    conf_heading = [x['mean_heading_error_deg'] for r, x in zip(rows, conf_held, strict=True)
                    if x and r['direction_deg'] % 180.0 != 0.0]
    return dict(
        position_limited=listing(by_position), slow=slow, position_ratios=ratios(by_position),
        transient_at_held=max(x['transient_max_distance_m'] for r in by_position if (x := at_held[r['direction_deg']])),
        heading_limited=listing(by_heading), heading_ratios=ratios(by_heading) if by_heading else '',
        heading_limited_distance=max((x['max_distance_m'] for x in heading_runs), default=0.0),
        heading_limited_heading=max((x['max_heading_error_deg'] for x in heading_runs), default=0.0),
        heading_limited_mean=max((x['mean_heading_error_deg'] for x in heading_runs), default=0.0),
        heading_limited_saturation=span(saturation) if saturation else '',
        share_text=f'{span(shares)} of it per component' if shares else 'n/a',
        configured_saturation=pct(max(max(x['at_f_max_share']) for x in conf_held if x)),
        configured_offset_ahead=max(ahead) if ahead else 0.0,
        configured_heading_text=span(conf_heading, lambda x: f'{x:.2f}') + ' deg' if conf_heading else 'n/a')


def render(lp: dict[str, Any], v: dict[str, Any], fl: dict[str, Any] | None = None) -> str:
    """docs/capability.md from the LP and validation data (and the fleet search's, by default
    docs/data/fleet.json when it exists), checked against the scenarios now."""
    if fl is None and FLEET_DATA.is_file():
        fl = json.loads(FLEET_DATA.read_text())
    if fl is not None:
        check(fl['lp'], fl['scenario'], FLEET_DATA, '--fleet-search')
    check(lp, v['scenario'], LP_DATA, '--validate')
    sc = bundled.load(v['scenario'])
    return environment().get_template('capability.md.j2').render(
        fl=fl, **(fleet_context(fl) if fl is not None else {}), lp=lp, v=v, p=v['protocol'], pct=pct,
        **lp_context(lp), validation_rows=validation_rows(v), loss_rows=loss_rows(v), **validation_context(v),
        **limits_context(v), lam=sc['smc.Lambda'])


# --- the command -------------------------------------------------------------------------------

def write_json(path: Path, data: dict[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=1) + '\n')


def render_doc() -> None:
    """docs/capability.md from the data files as committed (or just written)."""
    DOC.write_text(render(json.loads(LP_DATA.read_text()), json.loads(VALIDATION_DATA.read_text())))


def validate_main(sc: scenario.Scenario, jobs: int, address: str | None = None, fresh: bool = False) -> None:
    """--validate: the LP and the time-domain validation of sc into docs/data and docs/figures."""
    lp = lp_result(sc)
    print(report(lp))
    note = capability_validation.warning(sc)
    if note:
        print(f'tugdp capability-doc: {note}', file=sys.stderr)
    print(f'tugdp capability-doc: time-domain validation, {len(capability_validation.VALIDATE_DEG)} directions x '
          f'{len(OBSERVER_VARIANTS)} observer variants on {address or f"{jobs} processes"} ...', file=sys.stderr)
    v = capability_validation.validate(sc, lp, jobs, STORE, address, fresh)
    print(capability_validation.validation_report(v))
    write_json(LP_DATA, lp)
    write_json(VALIDATION_DATA, v)
    plot(lp, FIGURE, v)
    print(f'tugdp capability-doc: wrote {LP_DATA}, {VALIDATION_DATA} and {FIGURE} ({v["wall_s"]:.0f} s)',
          file=sys.stderr)


def fleet_main(sc: scenario.Scenario, jobs: int | None = None, address: str | None = None,
               fresh: bool = False) -> None:
    """--fleet-search: the search with sc's tugs into docs/data/fleet.json and the fleet's plot."""
    fr = fleet_search.fleet_result(sc, STORE, address, jobs, fresh)
    print(fleet_search.fleet_report(fr))
    write_json(FLEET_DATA, fr)
    plot(fr['lp'], FLEET_FIGURE)
    print(f'tugdp capability-doc: wrote {FLEET_DATA} and {FLEET_FIGURE}', file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='scripts/tugdp capability-doc', description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--validate', action='store_true',
                    help='recompute docs/data/capability*.json (the LP and the time-domain validation, minutes)')
    ap.add_argument('--fleet-search', action='store_true',
                    help=f'recompute docs/data/fleet.json (the fleet search, default scenario '
                         f'{fleet_search.FLEET_SCENARIO})')
    ap.add_argument('--scenario', help='bundled name or YAML file for --validate (default: paper-feasible) or '
                                       '--fleet-search')
    ap.add_argument('--jobs', type=int, default=os.cpu_count() or 1,
                    help='local worker processes for --validate and --fleet-search (default: one per core)')
    ap.add_argument('--address', help='a running Dask scheduler (tcp://HOST:8786) for --validate and --fleet-search')
    ap.add_argument('--fresh', action='store_true', help=f'forget what {STORE.relative_to(ROOT)} holds of this '
                                                         'validation or search, start over')
    a = ap.parse_args(argv)
    if a.validate and a.fleet_search:
        ap.error('--validate and --fleet-search run one at a time')
    if a.scenario and not (a.validate or a.fleet_search):
        ap.error('--scenario needs --validate or --fleet-search (the render reads the committed data)')
    if (a.address or a.fresh) and not (a.validate or a.fleet_search):
        ap.error('--address and --fresh need --validate or --fleet-search')
    if a.jobs < 1:
        ap.error(f'--jobs must be >= 1, got {a.jobs}')
    try:
        if a.validate:
            validate_main(bundled.load(a.scenario or 'paper-feasible'), a.jobs, a.address, a.fresh)
        elif a.fleet_search:
            fleet_main(bundled.load(a.scenario or fleet_search.FLEET_SCENARIO), a.jobs, a.address, a.fresh)
        render_doc()
    except (scenario.ScenarioError, ValueError, sweep.SweepError) as exc:
        print(f'tugdp capability-doc: {exc}', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f'tugdp capability-doc: interrupted; the finished tasks are in {STORE}: the same command resumes',
              file=sys.stderr)
        return 130
    if not (a.validate or a.fleet_search):  # as the data has it: with the time-domain points
        plot(json.loads(LP_DATA.read_text()), FIGURE, json.loads(VALIDATION_DATA.read_text()))
    print(f'tugdp capability-doc: rendered {DOC}', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
