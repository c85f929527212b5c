"""The LP capability report of a scenario's tugs (capability.json), its polar plot and the
lines `capability` prints.

For every environmental load direction (STEP_DEG steps, the direction the load comes FROM,
relative to the bow, clockwise seen from above: 0 = from ahead, 90 = from starboard), the
largest steady load (N) the tugs hold with 0 <= f_i <= f_max_i, the exact LP of
tugdp_core.capability: intact and with each single tug lost. The load acts at the point
`capability.load_point_m` (m, body FRD) of the scenario, which sets its yaw moment.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, cast

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.projections.polar import PolarAxes

from tugdp_core import build as core_build
from tugdp_core import scenario
from tugdp_core.capability import capability

STEP_DEG = 5.0
CONVENTION = ('direction the environmental load comes FROM, relative to the bow, clockwise seen from above '
              '(towards starboard): 0 deg = from ahead (pushes the ship astern), 90 deg = from starboard')


def worst(values: np.ndarray, degrees: list[float]) -> dict[str, Any]:
    """The smallest value (N), every direction (deg) at which it occurs, and how many directions are zero."""
    lo = float(values.min())
    at = [d for d, v in zip(degrees, values, strict=True) if v <= lo + 1e-9]
    return {'value_n': lo, 'directions_deg': at, 'zero_directions': int(np.sum(values <= 1e-9))}


def lp_result(sc: scenario.Scenario) -> dict[str, Any]:
    """capability.json: the LP's capability per direction, intact and per single loss."""
    tugs = core_build.tugs(sc)
    cap = capability(tugs, np.array(sc['capability.load_point_m'], dtype=float), STEP_DEG)
    degrees = [STEP_DEG * k for k in range(cap.directions.size)]
    leaf = sc.leaves['capability.load_point_m']
    return {
        'scenario': sc.name,
        'direction_convention': CONVENTION,
        'directions_deg': degrees,
        'load_model': {
            'point_m': [float(x) for x in leaf.value],
            'frame': 'base_link_frd (x forward, y starboard)',
            'wrench': 'tau_env = F [-cos t, -sin t, -x_p sin t + y_p cos t] (N, N, N m), body FRD, '
                      't the direction it comes from, (x_p, y_p) the point it acts at: N = x_p Y - y_p X',
            'held_when': 'B f = -tau_env for some 0 <= f <= f_max (f_max_i = 0 for a lost tug)',
            'key': 'capability.load_point_m', 'source': leaf.source, 'reason': leaf.reason,
        },
        'tugs': {'contact_x_m': tugs.contact_x.tolist(), 'contact_y_m': tugs.contact_y.tolist(),
                 'push_angle_deg': np.degrees(tugs.push_angle).tolist(), 'f_max_n': tugs.f_max.tolist()},
        'intact_n': cap.intact.tolist(),
        'intact_tugs_at_f_max': [list(t) for t in cap.limiting],
        'single_loss_n': {str(k): v.tolist() for k, v in cap.single_loss.items()},
        'worst_single_loss_n': cap.worst_single_loss.tolist(),
        'worst': {'intact': worst(cap.intact, degrees),
                  'single_loss': {str(k): worst(v, degrees) for k, v in cap.single_loss.items()},
                  'worst_single_loss': worst(cap.worst_single_loss, degrees)},
    }


def arcs(values: list[float], degrees: list[float]) -> list[tuple[float, float]]:
    """The runs of directions with a positive value, as (first, last) in degrees, cyclically."""
    pos = [v > 1e-9 for v in values]
    if all(pos):
        return [(degrees[0], degrees[-1])]
    start = pos.index(False)  # walk from a zero so no run is split at 0 deg
    out: list[tuple[float, float]] = []
    first: float | None = None
    for j in range(1, len(pos) + 1):
        i = (start + j) % len(pos)
        if pos[i] and first is None:
            first = degrees[i]
        if first is not None and (not pos[i] or j == len(pos)):
            out.append((first, degrees[(i - 1) % len(pos)]))
            first = None
    return out


def held_value(r: dict[str, Any]) -> float:
    """A bisection's largest load held (N), or its lower bound when it stopped at the cap."""
    return float(r['held_at_least_n'] if r['held_n'] is None else r['held_n'])


def plot(lp: dict[str, Any], path: Path, validation: dict[str, Any] | None = None) -> None:
    """Polar capability plot in the DP style: north up = from ahead, clockwise; every case, and
    the time-domain points of a validation (capability_validation.validate) if given."""
    theta = np.radians(np.array(lp['directions_deg'] + [lp['directions_deg'][0]]))
    fig = plt.figure(figsize=(7.5, 8.4))
    ax = cast(PolarAxes, fig.add_subplot(projection='polar'))
    ax.set_theta_zero_location('N')
    ax.set_theta_direction(-1)
    ax.plot(theta, lp['intact_n'] + lp['intact_n'][:1], color='black', lw=2.0, label='intact', zorder=3)
    styles = ('--', '-.', ':', (0, (5, 1, 1, 1, 1, 1)))
    colour: dict[str, Any] = {}
    for j, (k, v) in enumerate(lp['single_loss_n'].items()):
        line, = ax.plot(theta, v + v[:1], ls=styles[j % len(styles)], lw=1.6, label=f'tug {k} lost')
        colour[k] = line.get_color()
        ax.fill(theta, v + v[:1], color=colour[k], alpha=0.08)
    if validation is not None:
        for name, marker in (('matched', 'o'), ('configured', 'x')):
            rows = [r for r in validation['directions'] if r[name]['held_n'] is not None]
            ax.plot(np.radians([r['direction_deg'] for r in rows]), [r[name]['held_n'] for r in rows], marker,
                    ls='none', color='tab:red' if name == 'matched' else 'tab:gray', ms=5,
                    label=f'time domain ({"observer bias model matched" if name == "matched" else "as configured"})')
        for r in validation['single_loss']:
            ax.plot(np.radians(r['direction_deg']), held_value(r['matched']), 'D', ms=6, mfc='none', zorder=4,
                    color=colour[str(r['tug'])], label=f'time domain, tug {r["tug"]} lost (matched)')
    ax.set_rlabel_position(100)
    ax.set_xticks(np.radians(np.arange(0, 360, 30)))
    ax.grid(alpha=0.4)
    ax.set_title(f'DP capability, scenario {lp["scenario"]}: largest steady load held (N)\n'
                 'angle = direction the load comes FROM, relative to the bow (0 = ahead, 90 = starboard)',
                 fontsize=10)
    ax.legend(loc='upper center', bbox_to_anchor=(0.5, -0.05), fontsize=8, ncol=2)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches='tight')
    plt.close(fig)


def report(lp: dict[str, Any]) -> str:
    """The lines `capability` prints: the worst direction and value of every case."""
    def dirs(ds: list[float]) -> str:
        return ', '.join(f'{d:g}' for d in ds) + ' deg'
    w = lp['worst']
    n = len(lp['directions_deg'])
    lines = [f'capability of {lp["scenario"]} ({n} directions, load coming from, relative to the bow; '
             f'load point {lp["load_model"]["point_m"]} m):',
             f'  intact: worst {w["intact"]["value_n"]:.3f} N from {dirs(w["intact"]["directions_deg"])} (tugs '
             + '; '.join(', '.join(map(str, lp['intact_tugs_at_f_max'][lp['directions_deg'].index(d)]))
                         for d in w['intact']['directions_deg']) + ' at f_max)']
    for k, c in w['single_loss'].items():
        on = arcs(lp['single_loss_n'][k], lp['directions_deg'])
        lines.append(f'  tug {k} lost: worst {c["value_n"]:.3f} N; zero in {c["zero_directions"]} of {n} directions; '
                     f'positive only from ' + ', '.join(f'{a:g}-{b:g} deg' for a, b in on))
    c = w['worst_single_loss']
    lines.append(f'  worst single loss: {c["value_n"]:.3f} N; zero in {c["zero_directions"]} of {n} directions')
    return '\n'.join(lines)
