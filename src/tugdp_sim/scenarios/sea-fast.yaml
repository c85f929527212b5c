# Beyond the paper: dp-tuned in a sea whose wave peak is not the one its observer assumes
# (observer.omega_0 = 0.8976 rad/s, kept): a sea of 5.2 s peak period in every DOF.
extends: dp-tuned
meta:
  name: {value: sea-fast, source: ours, reason: "bundled mismatched-sea scenario"}
  description: {value: "dp-tuned in a sea at 1.2 rad/s in every DOF, its observer told 0.8976 rad/s", source: ours, reason: "no ship knows the sea's peak frequency: what assuming the wrong one costs each observer"}
overrides:
  waves.omega_0: {value: [1.2, 1.2, 1.2], source: ours, reason: "the sea's peak frequency, a 5.2 s period, above the 0.8976 rad/s the observer assumes"}
  waves.sigma: {value: [0.020812, 0.020812, 0.0036306], source: ours, reason: "scaled by sqrt(1.2 / 0.8976) to keep the wave motion's RMS sigma / sqrt(4 zeta omega_0) at dp-tuned's 3 cm, 3 cm, 0.3 deg: only the frequency differs"}
