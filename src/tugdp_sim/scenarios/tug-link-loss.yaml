# Beyond the paper: one tug's radio link drops 30 % of its commands in bursts for 200 s.
extends: paper
meta:
  name: {value: tug-link-loss, source: ours, reason: "bundled fault scenario"}
  description: {value: "tug 1's radio link loses 30 % of its commands in bursts of 2 s on average from 600 s to 800 s; the tug holds a missing command 1 s, then ramps down, and says so", source: ours, reason: "a DP system must carry on through a flaky link to one tug"}
overrides:
  links.p_good_bad: {value: [0.0214285714, 0.0, 0.0, 0.0], source: ours, reason: "Gilbert-Elliott G -> B chance per step p = 0.3 r / 0.7: the chain is bad P(B) = p / (p + r) = 30 % of the time"}
  links.p_bad_good: {value: [0.05, 1.0, 1.0, 1.0], source: ours, reason: "B -> G chance r = 0.05 per step: a burst of losses lasts 1 / r = 20 steps (2 s) on average, longer than the 1 s hold, so some bursts make the tug ramp down"}
  links.loss_from_s: {value: [600.0], source: ours, reason: "once the reference has settled at B (about 580 s)"}
  links.loss_until_s: {value: [800.0], source: ours, reason: "200 s of loss, then 700 s to recover before the end"}
