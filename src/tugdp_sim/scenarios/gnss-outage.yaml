# Beyond the paper: the paper run with a 60 s GNSS outage while holding station at B.
extends: paper
meta:
  name: {value: gnss-outage, source: ours, reason: "bundled fault scenario"}
  description: {value: "no GNSS position from 800 s to 860 s; the observer propagates on the gyro and the model", source: ours, reason: "GNSS outages happen near quays (multipath, shadowing)"}
overrides:
  faults.gnss_outage_s: {value: [800.0, 860.0], source: ours, reason: "60 s while holding station at B"}
