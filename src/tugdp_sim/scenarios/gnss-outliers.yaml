# Beyond the paper: the paper run with occasional gross GNSS errors.
extends: paper
meta:
  name: {value: gnss-outliers, source: ours, reason: "bundled fault scenario"}
  description: {value: "2 % of the GNSS fixes are off by 1 m in a random direction; the observer's innovation gate rejects them", source: ours, reason: "multipath near a quay gives gross position errors"}
overrides:
  faults.gnss_outlier_probability: {value: 0.02, source: ours, reason: "about one fix in 50 (one every 10 s at 5 Hz)"}
  faults.gnss_outlier_size_m: {value: 1.0, source: ours, reason: "a gross error, 20 times the normal innovation"}
