# Beyond the paper: dp-tuned with observers whose ship model is 20 % off: the inertia they
# assume is 20 % below the ship's and the damping 20 % above (the ship heavier and less damped
# than its model; the controller keeps the ship's own M and D).
extends: dp-tuned
meta:
  name: {value: model-mismatch, source: ours, reason: "bundled model-mismatch scenario"}
  description: {value: "dp-tuned with the observers' M 20 % low and D 20 % high", source: ours, reason: "no ship's added mass and damping are known to better than tens of percent"}
overrides:
  observer.M_scale: {value: 0.8, source: ours, reason: "the observers' model inertia 20 % below the ship's: added mass underestimated"}
  observer.D_scale: {value: 1.2, source: ours, reason: "the observers' model damping 20 % above the ship's: the velocity estimate decays faster than the ship does"}
