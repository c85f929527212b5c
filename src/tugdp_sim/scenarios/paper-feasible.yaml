# The paper's run with two of our options on: a reference limited to what the tugs can
# deliver, and the observer's bias estimate fed forward in the SMC.
extends: paper
meta:
  name: {value: paper-feasible, source: ours, reason: "bundled scenario name"}
  description: {value: "the paper run with the thrust-aware reference and bias feedforward on", source: ours, reason: "shows the tracking the tugs can really deliver"}
overrides:
  guidance.thrust_aware: {value: true, source: ours, reason: "the paper's reference asks up to 1 N of surge; four tugs give 0.71 N: limit it to the attainable set"}
  smc.bias_feedforward: {value: true, source: ours, reason: "cancels the steady offset a small K leaves under a bias"}
