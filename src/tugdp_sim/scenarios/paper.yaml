# The berthing run of Kim & Jang (2012), section 4: every value, its source and its reason.
# source: paper = printed in the paper; errata = the paper's value as corrected in
# docs/paper-notes.md; ours = the paper gives none, chosen here for the stated reason.
meta:
  name: {value: paper, source: ours, reason: "bundled scenario name"}
  description: {value: "Kim & Jang 2012: berth the 2.05 m model ship from A (0, 0, 30 deg) to B (10, 10, 0 deg) with four 0.5 N pushing tugs", source: paper, reason: "the paper's simulation case, section 4"}

run:
  seed: {value: 20120927, source: ours, reason: "fixes every noise stream; the paper's acceptance date, any integer works"}
  duration_s: {value: 1500.0, source: ours, reason: "the reference settles to 98 % in about 5.8/omega_n = 580 s; 1500 s covers approach and settling"}
  control_period_s: {value: 0.1, source: ours, reason: "10 Hz lockstep: far above the 0.01 rad/s reference bandwidth and 7x the wave peak frequency"}
  clock: {value: lockstep, source: ours, reason: "the plant waits for every step's command: a run is a function of its seed, the node system equals the in-process loop bit for bit; wall (scripts/tugdp run --clock wall) steps the plant in wall time as a basin or a ship would, holding whatever the tugs last delivered"}
  input_age_limit_s: {value: 0.3, source: ours, reason: "off the lockstep (clock wall): 3 control periods; a stage uses an input at most this old (one or two lost or late messages are ridden through at no cost, the SMC's phase margin loses 0.6 deg per 0.1 s of delay at its 0.1 rad/s crossover), and a topic silent this long on the steady clock (divided by the real-time factor) is reported stale: the observer predicts without its measurement, the SMC and allocator hold, the tugs hold, then ramp down"}
  plant_substeps: {value: 1, source: ours, reason: "the disturbances step exactly at any dt (Van Loan); one ship RK4 step of 0.1 s is within 1.2e-9 m of a 200-substep reference after 100 s (time constants M/D 1.5 to 6 s)"}
  observer_substeps: {value: 4, source: ours, reason: "observer RK4 at 0.025 s: omega_c dt = 0.03, stable and accurate with the measurement held"}
  guidance_substeps: {value: 1, source: ours, reason: "the reference model is 100x slower than the control rate"}
  transient_s: {value: 200.0, source: ours, reason: "observer metrics start after 200 s, once the bias and wave estimates have settled"}

ship:
  M: {value: [[25.70, 0.0, 0.0], [0.0, 41.70, 0.65], [0.0, 0.65, 5.26]], source: paper, reason: "eq. (28), inertia incl. added mass (kg, kg, kg m^2)"}
  D: {value: [[17.40, 0.0, 0.0], [0.0, 6.70, 0.50], [0.0, 0.50, 1.78]], source: errata, reason: "eq. (28) values; eq. (4) prints the signs wrong and drops an entry (kg/s, kg m^2/s)"}
  start_xy_m: {value: [0.0, 0.0], source: paper, reason: "point A"}
  start_psi_deg: {value: 30.0, source: paper, reason: "heading at A"}
  target_xy_m: {value: [10.0, 10.0], source: paper, reason: "point B"}
  target_psi_deg: {value: 0.0, source: paper, reason: "heading at B"}

bias:
  T_s: {value: [100.0, 100.0, 100.0], source: paper, reason: "eq. (30), bias time constants of eq. (8)"}
  Psi: {value: [0.000707, 0.000707, 0.000141], source: ours, reason: "stationary std Psi sqrt(T/2) = 5 mN, 5 mN, 1 mN m: a light current/wind load on a 25 kg model, 1 % of the tug capacity"}
  b0: {value: [0.01, -0.01, 0.002], source: ours, reason: "initial load of 2 stationary std (N, N, N m), so the observer has a bias to find"}

waves:
  omega_0: {value: [0.8976, 0.8976, 0.8976], source: ours, reason: "7 s peak period, Fossen's MSS exPassiveObs value; well above the control bandwidth"}
  zeta: {value: [0.1, 0.1, 0.1], source: ours, reason: "narrow-banded wave response as in MSS exPassiveObs"}
  sigma: {value: [0.018, 0.018, 0.00314], source: ours, reason: "wave-induced motion std sigma/sqrt(4 zeta omega_0) = 3 cm, 3 cm, 0.3 deg: small-amplitude harbour waves at model scale"}
  spectrum: {value: second_order, source: paper, reason: "eq. (9): the wave motion is the observer's own second-order model driven by white noise; jonswap (sea-jonswap) is a sea the model did not generate"}
  hs_m: {value: 0.12, source: ours, reason: "jonswap only: 4 x the 3 cm RMS motion of the second-order sea, so that with a unit RAO the two seas move the ship as much"}
  tp_s: {value: 7.0, source: ours, reason: "jonswap only: the peak the observers assume (0.8976 rad/s), so that only the spectrum's shape differs (sea-slow and sea-fast move the peak)"}
  gamma: {value: 3.3, source: ours, reason: "jonswap only: the mean JONSWAP peak enhancement (DNV-RP-C205)"}
  components: {value: 200, source: ours, reason: "jonswap only: 200 bins over 0.4-3 omega_p, 0.011 rad/s apart, each at a random frequency inside its bin: the sum does not repeat within a run"}
  rao: {value: [1.0, 1.0, 0.1745], source: ours, reason: "jonswap only: the long-wave limit in surge and sway (a 2 m hull in 76 m waves moves with the water); yaw chosen for 0.3 deg RMS, as the second-order sea"}

sensors:
  gnss_rate_hz: {value: 5.0, source: ours, reason: "a common RTK GNSS output rate; exercises observer steps without a position fix"}
  gnss_sigma_m: {value: 0.005, source: ours, reason: "5 mm per axis: RTK-class positioning (model-basin optical tracking is better still)"}
  gyro_rate_hz: {value: 10.0, source: ours, reason: "every control period"}
  gyro_sigma_deg: {value: 0.1, source: ours, reason: "gyro-compass class heading noise"}
  output: {value: measurement, source: ours, reason: "the simulator's own message, y and its flags, as the paper's loop has them; navsatfix (sensors-navsatfix) publishes what a real GNSS receiver and gyro compass give, through the navsat converter"}
  datum_lat_deg: {value: 35.1, source: ours, reason: "beyond the paper: map_ned is the tangent plane of WGS-84 here (a harbour at 35.1 N, 129.04 E, Busan's latitude, where tug-assisted berthing is daily work); only navsatfix runs use it, and any datum away from the poles gives the same run to rounding"}
  datum_lon_deg: {value: 129.04, source: ours, reason: "with datum_lat_deg: the origin of map_ned"}

tugs:
  contact_x_m: {value: [-0.7, -0.7, 0.7, 0.7], source: ours, reason: "stern and bow quarters of the 2.05 m hull (body FRD)"}
  contact_y_m: {value: [-0.2, 0.2, -0.2, 0.2], source: ours, reason: "port and starboard sides, 0.4 m beam assumed (body FRD)"}
  push_angle_deg: {value: [45.0, -45.0, 135.0, -135.0], source: ours, reason: "each tug pushes inwards at 45 deg: B has rank 3 and B 1 = 0, so the columns positively span R^3"}
  f_max_n: {value: [0.5, 0.5, 0.5, 0.5], source: paper, reason: "pushing force limit of Fig. 5"}
  lag_s: {value: [0.0, 0.0, 0.0, 0.0], source: paper, reason: "the paper's tugs deliver their command at once (ideal actuators); dp-tuned gives them dynamics"}
  rate_limit_n_per_s: {value: [.inf, .inf, .inf, .inf], source: paper, reason: "no rate limit on the paper's ideal tugs"}
  hold_s: {value: [1.0], source: ours, reason: "beyond the paper: a tug whose command stops coming holds the last one 1 s (10 periods; about 6 s at full scale, Froude-scaled like dp-tuned's lag), long enough to ride out a short burst of radio loss, short enough that a tug cut off does not push blind; then it ramps to zero at its rate limit. One value for every tug"}

links:
  latency_steps: {value: [0], source: ours, reason: "beyond the paper: the paper's tugs get their command at once; a radio link's latency in control periods can be set here (every tug)"}
  p_good_bad: {value: [0.0], source: ours, reason: "no loss: the Gilbert-Elliott chain never leaves its good state (see tug-link-loss)"}
  p_bad_good: {value: [1.0], source: ours, reason: "unused without loss (1 / mean burst length in steps)"}
  loss_good: {value: [0.0], source: ours, reason: "no loss in the good state"}
  loss_bad: {value: [1.0], source: ours, reason: "Gilbert's model: every command is lost in the bad state"}
  loss_from_s: {value: [0.0], source: ours, reason: "no loss window"}
  loss_until_s: {value: [0.0], source: ours, reason: "no loss window"}
  outage_from_s: {value: [0.0], source: ours, reason: "no outage"}
  outage_until_s: {value: [0.0], source: ours, reason: "no outage"}
  netem_delay_ms: {value: [0.0], source: ours, reason: "hosts layout only: no delay added on a tug's network link (tc netem; the radio link above is the model, this is the real network under the DDS traffic)"}
  netem_loss_pct: {value: [0.0], source: ours, reason: "hosts layout only: no packet loss added on a tug's network link (tc netem)"}
  cut_from_s: {value: [0.0], source: ours, reason: "hosts layout only: no tug's network link is cut (a test cuts one mid-run and the tug rejoins)"}
  cut_until_s: {value: [0.0], source: ours, reason: "hosts layout only: no cut"}

allocation:
  W: {value: [1.0, 1.0, 1.0], source: ours, reason: "equal weight on X (N), Y (N), N (N m): moment arms are about 1 m"}
  eps: {value: 0.0001, source: ours, reason: "small thrust penalty: a unique QP solution without biasing the achieved wrench"}
  preload_n: {value: 0.0, source: ours, reason: "the paper allocates no standing push: an idle tug sits at 0 N"}

observer:
  omega_0: {value: [0.8976, 0.8976, 0.8976], source: ours, reason: "notch at the wave peak frequency (assumed known, as in Fossen & Strand 1999)"}
  zeta: {value: [0.1, 0.1, 0.1], source: ours, reason: "wave-model damping of the filter, MSS exPassiveObs"}
  zeta_n: {value: [3.0, 3.0, 3.0], source: ours, reason: "notch damping; MSS uses 1, but 3 widens the notch over the wave band and halves the wave leakage into eta_hat (8.5 to 4.2 mm RMS)"}
  omega_c: {value: [1.1, 1.1, 1.1], source: ours, reason: "filter cut-off above omega_0, MSS exPassiveObs"}
  T_s: {value: [100.0, 100.0, 100.0], source: paper, reason: "the bias model of eq. (8) with the paper's T"}
  K3: {value: [0.8, 1.6, 0.2], source: ours, reason: "K3 = 0.1 K4 (MSS rule), so 1/T = 0.01 < K3/K4 = 0.1 < omega_0; with adapt_omega K3 follows omega_hat (K3 omega_hat / omega_0), so the bias loop's corner stays a tenth of the notch"}
  K4: {value: [8.0, 16.0, 2.0], source: ours, reason: "velocity injection for this ship (N/m, N/m, N m/rad): a bias error b maps to a pose error b/K4; larger K4 lets waves and noise through (swept 0.5x to 5x)"}
  gamma: {value: 1.0, source: ours, reason: "eq. (10)'s 1/gamma scales K3, K4; 1 keeps Fossen & Strand's form"}
  gate_m: {value: 0.3, source: ours, reason: "beyond the paper: a GNSS fix 0.3 m from y_hat is rejected by the passive observer (the Kalman filter gates on its NIS), and one 0.3 m from the LF estimate is left out of the adaptive wave peak estimate of either; normal innovations (wave leakage plus noise) stay under 0.05 m"}
  gate_reacquire: {value: 5, source: ours, reason: "after 5 rejected fixes in a row (1 s) the next is accepted, so a long outage cannot lock the gate shut"}
  kind: {value: passive, source: paper, reason: "Fossen & Strand's passive observer of eq. (10), the paper's; kalman runs an EKF with the same models beside it (beyond the paper)"}
  q_scale: {value: 1.0, source: ours, reason: "kalman only: its process noise is the plant's stated bias.Psi and waves.sigma as they are, nothing tuned by hand"}
  r_scale: {value: 1.0, source: ours, reason: "kalman only: its measurement noise is the sensors' stated gnss_sigma_m and gyro_sigma_deg as they are"}
  q_bias_scale: {value: 1.0, source: ours, reason: "kalman only: the bias block of its process noise as q_scale has it (scaling Q and R together leaves the gain unchanged, so q_scale and this set the filter's two bandwidths)"}
  adapt_omega: {value: false, source: paper, reason: "the paper's observer is told the wave peak frequency; true estimates it and the wave model follows (beyond the paper)"}
  adapt_rate_per_s: {value: 0.015, source: ours, reason: "adapt only: the estimate follows its fixed point with a 67 s time constant: from 0.8976 to 0.6 rad/s within 1 % by 300 s (30 s settling first), and slow enough that the gains it sets change far below the control bandwidth"}
  adapt_filter_ratio: {value: 1.0, source: ours, reason: "adapt only: the third-order low-pass's corner at omega_hat: with the four high-passes at 0.4 omega_hat the fit's fixed point lies 0.8 % above a second-order sea's peak and 5.7 % above a JONSWAP sea's (tugdp_observer.wave_frequency; the tests compute it); in closed loop 2 to 4 % lower"}
  adapt_highpass_ratio: {value: 0.4, source: ours, reason: "adapt only: four first-order high-passes at 0.4 omega_hat take out what the LF estimate has not followed (its error lies mostly below 0.2 rad/s) before the fit; two left enough of the passive observer's LF error in a 0.6 rad/s sea to drag the estimate to its lower bound"}
  adapt_power_s: {value: 30.0, source: ours, reason: "adapt only: 30 s (about 4 wave periods) for the signal's power, and held that long before adapting, at the start and after an outage"}
  adapt_omega_bounds: {value: [0.3, 2.5], source: ours, reason: "adapt only: wave periods from 2.5 to 21 s; at the lower bound the passive observer's K3/K4, following omega_hat, is 0.033 > 1/T = 0.01 (the passive design rule, checked when it is built)"}
  M_scale: {value: 1.0, source: paper, reason: "the observer knows the ship's M (model-mismatch: 20 % off)"}
  D_scale: {value: 1.0, source: paper, reason: "the observer knows the ship's D (model-mismatch: 20 % off)"}
  gate_confidence: {value: 0.9999, source: ours, reason: "kalman only: a GNSS fix whose normalised position innovation exceeds the chi-square(2) quantile 18.4 is rejected: one good fix in 10^4 (every 33 min at 5 Hz) is lost, an outlier 0.3 m off is rejected (its innovation std is about 7 mm)"}

guidance:
  omega_n: {value: [0.01, 0.015, 0.01], source: paper, reason: "eq. (29) natural frequencies (rad/s)"}
  zeta: {value: [1.0, 1.0, 1.0], source: paper, reason: "eq. (29), critically damped"}
  thrust_aware: {value: false, source: paper, reason: "the paper's reference is unlimited; see paper-feasible for the limited one"}
  speed_share: {value: 0.4, source: ours, reason: "when limited: 40 % of the tugs' capacity in the worst direction pays damping at reference speed; the SMC's feedback on noisy estimates needs the rest (0.5 still saturated)"}
  accel_share: {value: 0.1, source: ours, reason: "when limited: 10 % pays inertia; the rest is left for bias and feedback"}

smc:
  Lambda: {value: [0.1, 1.0, 1.0], source: errata, reason: "eq. (30) prints it as A"}
  G: {value: [1.0, 1.0, 1.0], source: paper, reason: "eq. (30), G = I"}
  K: {value: [0.001, 0.001, 0.001], source: paper, reason: "eq. (30), K = 1e-3 I"}
  delta: {value: [0.01, 0.01, 0.01], source: ours, reason: "boundary layer of sat(s/delta) (m/s, m/s, rad/s): eq. (27) names delta but gives no value"}
  bias_feedforward: {value: false, source: paper, reason: "the paper's SMC does not use b_hat; see paper-feasible"}

analysis:
  station_keeping_from_s: {value: 600.0, source: ours, reason: "the reference has settled to 98 % by about 580 s: thrust quality is judged on station keeping after it"}
  hf_band_rad_s: {value: 0.3, source: ours, reason: "a third of the 0.9 rad/s wave peak and 10x the control bandwidth we aim for: thrust variance above it is noise and wave motion the tugs should not follow"}

faults:
  tug_lost: {value: 0, source: ours, reason: "no fault in the paper's run (beyond the paper: see tug-loss)"}
  tug_lost_s: {value: 0.0, source: ours, reason: "unused without a lost tug"}
  tug_back_s: {value: 0.0, source: ours, reason: "unused without a lost tug"}
  kill_node: {value: none, source: ours, reason: "no node process is killed (beyond the paper: scripts/tugdp chaos kills each in turn)"}
  kill_s: {value: 0.0, source: ours, reason: "unused without a kill"}
  restart_s: {value: 0.0, source: ours, reason: "no restart (see tug-restart)"}
  pause_node: {value: none, source: ours, reason: "no node process is stalled (beyond the paper: a paused node, SIGSTOP then SIGCONT, is what a stalled process does to the chain; off the lockstep the plant goes on without it)"}
  pause_at_s: {value: 0.0, source: ours, reason: "unused without a pause"}
  pause_s: {value: 0.5, source: ours, reason: "half a second of wall time: five control periods at x1, a scheduler or garbage-collection stall of the kind a busy computer has"}
  gnss_outage_s: {value: [0.0, 0.0], source: ours, reason: "no outage (see gnss-outage)"}
  gnss_outlier_probability: {value: 0.0, source: ours, reason: "no outliers (see gnss-outliers)"}
  gnss_outlier_size_m: {value: 1.0, source: ours, reason: "unused without outliers"}

scene:
  rate_hz: {value: 2.0, source: ours, reason: "the RViz/Foxglove scene (odometries, reference pose, markers) every 0.5 s of sim time: smooth enough to watch a 0.01 rad/s berthing, 1/5 of the control rate so the lockstep barely slows (docs/visualisation.md); 0 = no scene"}

recording:
  flush_period_s: {value: 1.0, source: ours, reason: "the recorder closes its MCAP chunk and hands it to the OS every 1 s of sim time (10 steps): a recorder killed at any moment loses at most that window in progress, as the bench measures (docs/reliability.md), for a cost the bench measures too"}

capability:
  load_point_m: {value: [0.2, 0.0], source: ours, reason: "the wind and current load's centre of pressure: L/10 = 0.2 m forward of the centre of gravity, the order of a ship's yaw moment over side force in bow-quartering loads, and on the centreline by port-starboard symmetry; read by scripts/tugdp capability only"}
