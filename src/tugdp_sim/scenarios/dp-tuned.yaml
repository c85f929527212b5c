# The paper's ship, disturbances, sensors and tugs, with tug dynamics, the thrust-aware
# reference and bias feedforward, and observer and SMC gains designed as a DP engineer would:
# control bandwidth well below the wave band, the observer's bias model slow, a light
# standing push on every tug. docs/reproduction.md ("Thrust quality and tuning") has the
# design, the sweep (scripts/tugdp tune) and the metrics beside the paper run and the oracle.
extends: paper
meta:
  name: {value: dp-tuned, source: ours, reason: "bundled scenario name"}
  description: {value: "the paper's berthing with tug dynamics and gains designed for commands a tug can follow", source: ours, reason: "the paper's gains send mostly noise to the tugs (docs/reproduction.md)"}
overrides:
  tugs.lag_s: {value: [1.0, 1.0, 1.0, 1.0], source: ours, reason: "a harbour tug takes 5-10 s to change its push; Froude scaling to this 2.05 m model (scale about 1:40, time by sqrt(40) = 6.3) gives about 1 s"}
  tugs.rate_limit_n_per_s: {value: [0.1, 0.1, 0.1, 0.1], source: ours, reason: "0 to f_max = 0.5 N in 5 s, about 30 s at full scale: a tug's winch-free push ramp"}
  guidance.thrust_aware: {value: true, source: ours, reason: "the paper's reference asks up to 1 N of surge; four tugs give 0.71 N: limit it to the attainable set"}
  guidance.speed_share: {value: 0.7, source: ours, reason: "the quiet loop needs little headroom for feedback: 70 % of the worst-direction capacity pays damping at reference speed (0.027 m/s), so the reference reaches B by about 1000 s instead of 1500 s with 0.4; with the 10 % acceleration share and the 4 x 0.05 N preload no tug comes near f_max (0.85 took one to 0.41 N)"}
  smc.bias_feedforward: {value: true, source: ours, reason: "with the low gains below, the bias must be cancelled by its estimate, not by feedback"}
  smc.Lambda: {value: [0.05, 0.05, 0.3], source: ours, reason: "sliding-surface corner 1/Lambda = 20 s in surge and sway, 3.3 s in yaw: with G the position loops cross over near 0.05 rad/s, 18x below the 0.9 rad/s wave peak (the paper's 1 rad/s sway loop sits on it; swept with the passive observer: docs/reproduction.md); yaw 0.3, retuned with the Kalman filter below, is the stiffest of 0.2 to 0.5 whose largest tug thrust-rate RMS stays under 0.002 N/s with the final heading within 0.05 deg on the tuning seed (docs/observers.md, Tuning)"}
  smc.G: {value: [0.05, 0.05, 0.3], source: ours, reason: "reaching rate equal to Lambda; with the boundary layer's K/delta = 0.1 /s the error poles lie at Lambda and G + K/delta = 0.15 /s (0.4 /s in yaw): position stiffness M Lambda (G + K/delta) is 0.19 N/m in surge, 0.31 N/m in sway (46 N/m in the paper), so millimetres of estimate noise are millinewtons (docs/reproduction.md gives the loop's gains and margins)"}
  observer.kind: {value: kalman, source: ours, reason: "the Kalman filter asks the tugs for a third to a half of the passive observer's thrust rate in every sea compared, with estimate errors no larger (docs/observers.md); the paper scenario keeps the paper's passive observer"}
  observer.adapt_omega: {value: true, source: ours, reason: "no ship is told its sea's peak frequency: the estimate finds it (within 5 % by 300 s in the median in every sea compared) and the wave model follows, at little cost in the matched sea (docs/observers.md)"}
  observer.q_scale: {value: 0.104, source: ours, reason: "tuned (docs/observers.md, Tuning: 41 trials on the tuning seed): a tenth of the stated intensities smooths the LF estimate, the tugs' thrust rate falls from 0.0037 to 0.0030 N/s with the final position within 5 mm"}
  observer.q_bias_scale: {value: 3.06, source: ours, reason: "tuned with q_scale: the bias block's net scale 0.32 keeps the bias estimate quick enough for the final heading (0.0094 deg on the tuning seed, 0.16 deg with the passive observer as stated)"}
  observer.K4: {value: [6.168, 12.336, 1.542], source: ours, reason: "passive only (kind: passive): tuned with the same 41 trials as the Kalman filter (docs/observers.md, Tuning): 0.771 x the paper's K4"}
  observer.K3: {value: [1.35696, 2.71392, 0.33924], source: ours, reason: "passive only: K3 = 0.22 K4 (tuned): 1/T = 0.001 < K3/K4 = 0.22 < omega_0; with adapt_omega it follows omega_hat (0.074 at the estimate's 0.3 rad/s lower bound)"}
  observer.zeta_n: {value: [2.25, 2.25, 2.25], source: ours, reason: "passive only: the notch damping, tuned (docs/observers.md, Tuning)"}
  observer.T_s: {value: [1000.0, 1000.0, 1000.0], source: ours, reason: "a slower bias model than the plant's 100 s (as MSS exPassiveObs uses): 1/T = 0.001 << K3/K4 = 0.22, and the estimate no longer decays towards 0 under a steady load, which the low feedback gains would not correct"}
  allocation.preload_n: {value: 0.05, source: ours, reason: "every tug keeps a 0.05 N (10 % f_max) push: tugs stay in contact, and a change of demand is met by pushing more or less instead of a tug leaving the hull and coming back (an idle tug's force is all spikes); costs 4 x 0.05 N standing push, the oracle pays it too"}
