"""Every scenario key: its kind, shape, bound, unit and meaning. No rclpy here.

One table serves the scenario files (validation with the file and key named) and the nodes
(each key is a ROS parameter of the same name, declared with this description and range).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np


def _num(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and not math.isnan(float(x))


@dataclass(frozen=True)
class Key:
    kind: str
    description: str
    n: int = 0  # length of a 'vec'; PER_TUG: one value per tug (the scenario's tug count)
    lo: float = -math.inf  # lower bound of every element
    lo_open: bool = False  # bound excluded
    allow_inf: bool = False  # +inf allowed (time constants)
    # For a key added after bags were recorded: the value that reproduces what runs did before
    # it existed, used when a stored scenario (a bag's) lacks the key. None: always required.
    legacy: Any = None
    broadcast: bool = False  # a PER_TUG list of one value gives every tug that value

    def bound(self) -> str:
        return f'{">" if self.lo_open else ">="} {self.lo:g}'

    def _below(self, e: float) -> bool:
        return e < self.lo or (self.lo_open and e == self.lo)

    def check(self, v: Any) -> str | None:
        """The problem with value v, or None if it is valid."""
        if self.kind == 'bool':
            return None if isinstance(v, bool) else 'expected true or false'
        if self.kind == 'str':
            return None if isinstance(v, str) and v.strip() else 'expected a non-empty string'
        if self.kind in ('float', 'int'):
            if self.kind == 'int' and (not isinstance(v, int) or isinstance(v, bool)):
                return 'expected an integer'
            if not _num(v) or not math.isfinite(float(v)):
                return 'expected a finite number'
            return f'must be {self.bound()}' if self._below(float(v)) else None
        if self.kind == 'vec':
            if self.n == PER_TUG:
                if not isinstance(v, (list, tuple)) or not v or not all(_num(e) for e in v):
                    return ('expected a list of numbers, one per tug or one for all' if self.broadcast else
                            'expected a list of numbers, one per tug (at least one)')
            elif not isinstance(v, (list, tuple)) or len(v) != self.n or not all(_num(e) for e in v):
                return f'expected a list of {self.n} numbers'
            for e in map(float, v):
                if not math.isfinite(e) and not (self.allow_inf and e == math.inf):
                    return 'values must be finite'
                if self._below(e):
                    return f'values must be {self.bound()}'
            return None
        # mat3
        if not (isinstance(v, (list, tuple)) and len(v) == 3 and all(
                isinstance(r, (list, tuple)) and len(r) == 3 and all(_num(e) for e in r) for r in v)):
            return 'expected a 3x3 matrix (list of 3 rows of 3 numbers)'
        m = np.array(v, dtype=float)
        if not np.all(np.isfinite(m)) or not np.allclose(m, m.T) or np.min(np.linalg.eigvalsh(m)) <= 0:
            return 'must be symmetric positive definite'
        return None

    # ROS parameters hold flat arrays of doubles: a 3x3 matrix goes row-major into 9 doubles.
    def to_param(self, v: Any) -> Any:
        if self.kind == 'vec':
            return [float(e) for e in v]
        if self.kind == 'mat3':
            return [float(e) for row in v for e in row]
        if self.kind == 'float':
            return float(v)
        return v

    def from_param(self, v: Any) -> Any:
        if self.kind == 'vec':
            return [float(e) for e in v]
        if self.kind == 'mat3':
            flat = [float(e) for e in v]
            return [flat[0:3], flat[3:6], flat[6:9]] if len(flat) == 9 else flat
        return v


POS: dict[str, Any] = dict(lo=0.0, lo_open=True)  # a bound excluding 0
PER_TUG = -1  # Key.n of a list with one value per tug


def _vec(desc: str, n: int = 3, **kw: Any) -> Key:
    return Key('vec', desc, n=n, **kw)


SPEC: dict[str, Key] = {
    'meta.name': Key('str', 'scenario name'),
    'meta.description': Key('str', 'what the scenario is'),
    'run.seed': Key('int', 'seed of every noise stream', lo=0),
    'run.duration_s': Key('float', 'simulated duration (s)', **POS),
    'run.control_period_s': Key('float', 'control period h of the lockstep (s)', **POS),
    'run.clock': Key('str', "'lockstep' (the plant waits for each step's command: deterministic) or 'wall' (the "
                      'plant steps on its own timer in wall time, holding the latest force each tug reported)',
                      legacy='lockstep'),
    'run.input_age_limit_s': Key('float', 'off the lockstep: the oldest (s of sim time, by stamps) an input may be '
                                 'when a stage uses it, and, divided by the real-time factor, the steady-clock '
                                 'silence after which a topic is stale (the watchdogs)', legacy=0.3, **POS),
    'run.plant_substeps': Key('int', 'RK4 substeps of the plant per control period', lo=1),
    'run.observer_substeps': Key('int', 'RK4 substeps of the observer per control period', lo=1),
    'run.guidance_substeps': Key('int', 'RK4 substeps of the reference model per control period', lo=1),
    'run.transient_s': Key('float', 'start of the observer metrics window (s)', lo=0.0),
    'ship.M': Key('mat3', 'inertia matrix incl. added mass, row-major (kg, kg, kg m^2)'),
    'ship.D': Key('mat3', 'linear damping matrix, row-major (kg/s, kg m/s, kg m^2/s)'),
    'ship.start_xy_m': _vec('start position A, north and east in map_ned (m)', n=2),
    'ship.start_psi_deg': Key('float', 'start heading at A (deg)'),
    'ship.target_xy_m': _vec('target position B, north and east in map_ned (m)', n=2),
    'ship.target_psi_deg': Key('float', 'target heading at B (deg)'),
    'bias.T_s': _vec('bias time constants of eq. (8) (s); .inf for a random walk', **POS, allow_inf=True),
    'bias.Psi': _vec('bias white-noise intensities (N/sqrt(s), N/sqrt(s), N m/sqrt(s))', lo=0.0),
    'bias.b0': _vec('initial bias in map_ned (N, N, N m)'),
    'waves.omega_0': _vec('wave peak frequency per DOF (rad/s)', **POS),
    'waves.zeta': _vec('wave response damping ratio per DOF', **POS),
    'waves.sigma': _vec('wave white-noise gain per DOF (m/s, m/s, rad/s)', lo=0.0),
    'waves.spectrum': Key('str', "the wave motion: 'second_order' (eq. 9 driven by white noise) or 'jonswap' (a "
                          'sum of seeded components of a JONSWAP spectrum, beyond the paper)', legacy='second_order'),
    'waves.hs_m': Key('float', 'jonswap: significant wave height (m)', **POS, legacy=0.12),
    'waves.tp_s': Key('float', 'jonswap: peak period (s)', **POS, legacy=7.0),
    'waves.gamma': Key('float', 'jonswap: peak enhancement factor (-)', lo=1.0, legacy=3.3),
    'waves.components': Key('int', 'jonswap: number of frequency components per DOF', lo=1, legacy=200),
    'waves.rao': _vec('jonswap: wave-induced motion per metre of wave elevation, flat over the band (m/m, m/m, '
                      'rad/m)', lo=0.0, legacy=[1.0, 1.0, 0.1745]),
    'sensors.gnss_rate_hz': Key('float', 'GNSS position rate (Hz), a divisor of the control rate', **POS),
    'sensors.gnss_sigma_m': Key('float', 'GNSS noise std per axis (m)', lo=0.0),
    'sensors.gyro_rate_hz': Key('float', 'gyro heading rate (Hz), a divisor of the control rate', **POS),
    'sensors.gyro_sigma_deg': Key('float', 'gyro heading noise std (deg)', lo=0.0),
    'sensors.output': Key('str', "what the simulated sensors publish: 'measurement' (sensors/measurement) or "
                          "'navsatfix' (sensor_msgs/NavSatFix and Imu, which the navsat node converts)",
                          legacy='measurement'),
    'sensors.datum_lat_deg': Key('float', 'latitude of the origin of map_ned on WGS-84 (deg, north positive)',
                                 lo=-90.0, lo_open=True, legacy=35.1),
    'sensors.datum_lon_deg': Key('float', 'longitude of the origin of map_ned on WGS-84 (deg, east positive)',
                                 lo=-180.0, legacy=129.04),
    # One value per tug, every list of the same length N (the tug count; checked across keys
    # by scenario.check_values). Bags recorded before N was free had four tugs: the legacy lists.
    'tugs.contact_x_m': _vec('tug contact points, x forward in base_link_frd (m)', n=PER_TUG),
    'tugs.contact_y_m': _vec('tug contact points, y starboard in base_link_frd (m)', n=PER_TUG),
    'tugs.push_angle_deg': _vec('tug push directions from x towards y in base_link_frd (deg)', n=PER_TUG),
    'tugs.f_max_n': _vec('tug pushing force limits (N)', n=PER_TUG, **POS),
    'tugs.lag_s': _vec('first-order lag of each tug\'s delivered force behind its command (s); 0 = none',
                       n=PER_TUG, lo=0.0, legacy=[0.0, 0.0, 0.0, 0.0]),
    'tugs.rate_limit_n_per_s': _vec('rate limit of each tug\'s delivered force (N/s); .inf = none', n=PER_TUG,
                                    **POS, allow_inf=True, legacy=[math.inf] * 4),
    # Beyond the paper: each tug's loss policy and radio link (tugdp_tug). One value per tug,
    # or a list of one value for every tug; the legacy values are those of a perfect link.
    'tugs.hold_s': _vec('how long a tug holds its last command when none comes, before it ramps to zero at its '
                        'rate limit (s)', n=PER_TUG, lo=0.0, broadcast=True, legacy=[1.0]),
    'links.latency_steps': _vec('control periods between the DP computer sending a command and the tug getting it',
                                n=PER_TUG, lo=0.0, broadcast=True, legacy=[0]),
    'links.p_good_bad': _vec('Gilbert-Elliott chance per step of the link going from good to bad', n=PER_TUG,
                             lo=0.0, broadcast=True, legacy=[0.0]),
    'links.p_bad_good': _vec('Gilbert-Elliott chance per step of the link going from bad to good (1 / mean '
                             'burst length in steps)', n=PER_TUG, lo=0.0, broadcast=True, legacy=[1.0]),
    'links.loss_good': _vec('chance that a command is lost while the link is good', n=PER_TUG, lo=0.0,
                            broadcast=True, legacy=[0.0]),
    'links.loss_bad': _vec('chance that a command is lost while the link is bad', n=PER_TUG, lo=0.0,
                           broadcast=True, legacy=[1.0]),
    'links.loss_from_s': _vec('start of the window in which the Gilbert-Elliott chain loses commands (s)',
                              n=PER_TUG, lo=0.0, broadcast=True, legacy=[0.0]),
    'links.loss_until_s': _vec('end of that window (s); <= its start: never', n=PER_TUG, lo=0.0, broadcast=True,
                               legacy=[0.0]),
    'links.outage_from_s': _vec('start of an outage: every command lost (s)', n=PER_TUG, lo=0.0, broadcast=True,
                                legacy=[0.0]),
    'links.outage_until_s': _vec('end of the outage (s); <= its start: none', n=PER_TUG, lo=0.0, broadcast=True,
                                 legacy=[0.0]),
    # The network under the link, in the hosts layout only (tug i's veth in its namespace)
    'links.netem_delay_ms': _vec('hosts layout: tc netem delay on the tug\'s network link (ms); 0 = none',
                                 n=PER_TUG, lo=0.0, broadcast=True, legacy=[0.0]),
    'links.netem_loss_pct': _vec('hosts layout: tc netem packet loss on the tug\'s network link (%); 0 = none',
                                 n=PER_TUG, lo=0.0, broadcast=True, legacy=[0.0]),
    'links.cut_from_s': _vec('hosts layout: the tug\'s network link goes down at this sim time (s)', n=PER_TUG,
                             lo=0.0, broadcast=True, legacy=[0.0]),
    'links.cut_until_s': _vec('hosts layout: and up again at this one (s); <= its start: never cut', n=PER_TUG,
                              lo=0.0, broadcast=True, legacy=[0.0]),
    'allocation.W': _vec('weights of the wrench error X, Y, N in the allocation QP', **POS),
    'allocation.eps': Key('float', 'thrust penalty of the allocation QP (1/N^2 relative)', **POS),
    'allocation.preload_n': Key('float', 'preferred thrust of every tug in the allocation QP (N); 0 = none', lo=0.0,
                                legacy=0.0),
    'observer.omega_0': _vec('observer wave model peak frequency (rad/s)', **POS),
    'observer.zeta': _vec('observer wave model damping ratio', **POS),
    'observer.zeta_n': _vec('notch damping ratio of the wave filter', **POS),
    'observer.omega_c': _vec('filter cut-off frequency, > omega_0 (rad/s)', **POS),
    'observer.T_s': _vec('observer bias time constants (s)', **POS, allow_inf=True),
    'observer.K3': _vec('bias injection gain (N/m, N/m, N m/rad)', **POS),
    'observer.K4': _vec('velocity injection gain (N/m, N/m, N m/rad)', **POS),
    'observer.gamma': Key('float', 'scale 1/gamma of K3 and K4 in eq. (10)', **POS),
    'observer.gate_m': Key('float', 'innovation gate: a GNSS fix farther than this from y_hat is rejected by the '
                           'passive observer, and from eta_hat left out of the wave peak estimate (m)', **POS),
    'observer.gate_reacquire': Key('int', 'after this many rejected fixes in a row the next one is accepted', lo=1),
    'observer.kind': Key('str', "the observer: 'passive' (Fossen & Strand's, eq. 10) or 'kalman' (an EKF with the "
                         'same wave model, beyond the paper)', legacy='passive'),
    'observer.q_scale': Key('float', "kalman: scale of its process noise (the plant's stated bias.Psi and waves.sigma)",
                            lo=0.0, lo_open=True, legacy=1.0),
    'observer.r_scale': Key('float', "kalman: scale of its measurement noise (the sensors' stated noise)", lo=0.0,
                            lo_open=True, legacy=1.0),
    'observer.q_bias_scale': Key('float', "kalman: scale of its bias process noise on top of q_scale (bias.Psi^2 "
                                 'x q_scale x this)', lo=0.0, lo_open=True, legacy=1.0),
    'observer.gate_confidence': Key('float', 'kalman: chi-square confidence of the GNSS gate on the normalised '
                                    'position innovation (2 degrees of freedom), < 1', lo=0.0, lo_open=True,
                                    legacy=0.9999),
    'observer.adapt_omega': Key('bool', 'estimate the wave peak frequency and let the wave model follow it '
                                '(beyond the paper)', legacy=False),
    'observer.adapt_rate_per_s': Key('float', 'rate gamma at which the wave peak estimate follows its fixed point '
                                     '(1/s)', **POS, legacy=0.02),
    'observer.adapt_filter_ratio': Key('float', "the estimator's low-pass corner over the current estimate (-)",
                                       **POS, legacy=0.75),
    'observer.adapt_highpass_ratio': Key('float', "the corner of the estimator's four high-passes over the current "
                                         'estimate (-)', **POS, legacy=0.4),
    'observer.adapt_power_s': Key('float', "time constant of the estimator's signal power and slow mean, and its "
                                  'settling time (s)', **POS, legacy=30.0),
    'observer.adapt_omega_bounds': _vec('bounds of the wave peak estimate (rad/s)', n=2, **POS, legacy=[0.3, 2.5]),
    'observer.M_scale': Key('float', "the observer's model inertia is ship.M times this (-)", **POS, legacy=1.0),
    'observer.D_scale': Key('float', "the observer's model damping is ship.D times this (-)", **POS, legacy=1.0),
    'guidance.omega_n': _vec('reference model natural frequency per DOF (rad/s)', **POS),
    'guidance.zeta': _vec('reference model damping ratio per DOF', **POS),
    'guidance.thrust_aware': Key('bool', "limit the reference's speed and acceleration to the tugs' capacity (ours)"),
    'guidance.speed_share': Key('float', 'share of the attainable steady wrench the reference speed may need', **POS),
    'guidance.accel_share': Key('float', 'share of the attainable wrench the reference acceleration may need', **POS),
    'smc.Lambda': _vec('sliding surface slope Lambda (1/s)', **POS),
    'smc.G': _vec('reaching-law gain G (1/s)', **POS),
    'smc.K': _vec('switching gain K (m/s^2, m/s^2, rad/s^2)', **POS),
    'smc.delta': _vec('boundary layer width of sat(s/delta) (m/s, m/s, rad/s)', **POS),
    'smc.bias_feedforward': Key('bool', 'feed the observer bias estimate forward in tau_c (ours)'),
    'analysis.station_keeping_from_s': Key('float', 'start of the station-keeping window of the thrust metrics (s)',
                                           lo=0.0, legacy=600.0),
    'analysis.hf_band_rad_s': Key('float', 'thrust variance above this frequency counts as high-frequency (rad/s)',
                                  **POS, legacy=0.3),
    'faults.tug_lost': Key('int', 'tug (1..N) lost at tug_lost_s and back at tug_back_s; 0 = none', lo=0),
    'faults.tug_lost_s': Key('float', 'time the tug is lost (s)', lo=0.0),
    'faults.tug_back_s': Key('float', 'time the tug is back (s); at or after the end = never', lo=0.0),
    'faults.kill_node': Key('str', "node process the launcher kills (SIGKILL) at kill_s of sim time, as a crash "
                            "would; 'none' = none", legacy='none'),
    'faults.kill_s': Key('float', 'sim time (s) of the kill', lo=0.0, legacy=0.0),
    'faults.restart_s': Key('float', 'sim time (s) at which the launcher starts the killed node again (a tug: it '
                            'rejoins the fleet); 0 = never', lo=0.0, legacy=0.0),
    'faults.pause_node': Key('str', "node process the launcher stops (SIGSTOP) at pause_at_s of sim time for "
                             "pause_s of wall time, then continues (SIGCONT), as a stalled process; any node but the "
                             "plant; 'none' = none", legacy='none'),
    'faults.pause_at_s': Key('float', 'sim time (s) of the pause', lo=0.0, legacy=0.0),
    'faults.pause_s': Key('float', 'wall time (s) the paused node stays stopped', lo=0.0, legacy=0.5),
    'faults.gnss_outage_s': _vec('GNSS outage [start, end) (s); end <= start = none', n=2, lo=0.0),
    'faults.gnss_outlier_probability': Key('float', 'chance that a GNSS fix is an outlier', lo=0.0),
    'faults.gnss_outlier_size_m': Key('float', 'distance of an outlier from the true position (m)', lo=0.0),
    'scene.rate_hz': Key('float', 'sim-time rate of the RViz/Foxglove scene topics (Hz), a divisor of the control '
                         'rate; 0 = no scene', lo=0.0, legacy=0.0),  # runs before the scene had none
    'recording.flush_period_s': Key('float', "sim time (s) between the recorder's flushes: a crash loses at most "
                                    'the window in progress; a multiple of the control period', **POS,
                                    legacy=1.0),  # no run reads it back: any value reproduces older runs
    'capability.load_point_m': _vec('where the capability plot\'s environmental load acts, x forward and y starboard '
                                    'in base_link_frd (m): its yaw moment is N = x Y - y X', n=2,
                                    legacy=[0.2, 0.0]),  # no run reads it: any value reproduces older runs
}


class Values(Protocol):
    """Scenario values by key: a Scenario, or a dict of a node's parameters."""

    def __getitem__(self, key: str) -> Any: ...
