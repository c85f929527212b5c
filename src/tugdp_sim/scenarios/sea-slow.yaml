# Beyond the paper: dp-tuned in a sea whose wave peak is not the one its observer assumes
# (observer.omega_0 = 0.8976 rad/s, kept): a sea of 10.5 s peak period in every DOF.
extends: dp-tuned
meta:
  name: {value: sea-slow, source: ours, reason: "bundled mismatched-sea scenario"}
  description: {value: "dp-tuned in a sea at 0.6 rad/s in every DOF, its observer told 0.8976 rad/s", source: ours, reason: "no ship knows the sea's peak frequency: what assuming the wrong one costs each observer"}
overrides:
  waves.omega_0: {value: [0.6, 0.6, 0.6], source: ours, reason: "the sea's peak frequency, a 10.5 s period, below the 0.8976 rad/s the observer assumes"}
  waves.sigma: {value: [0.014717, 0.014717, 0.0025672], source: ours, reason: "scaled by sqrt(0.6 / 0.8976) to keep the wave motion's RMS sigma / sqrt(4 zeta omega_0) at dp-tuned's 3 cm, 3 cm, 0.3 deg: only the frequency differs"}
