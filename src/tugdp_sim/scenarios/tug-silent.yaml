# Beyond the paper: one tug's process dies and never comes back; the others carry on.
extends: paper
meta:
  name: {value: tug-silent, source: ours, reason: "bundled fault scenario"}
  description: {value: "tug 1's process is killed (SIGKILL) at 700 s: it goes silent, the plant counts it lost within the step deadline and the allocator uses the other three", source: ours, reason: "a DP system must survive a tug that goes silent"}
overrides:
  faults.kill_node: {value: tug_1, source: ours, reason: "the stern port tug, as in tug-loss: with it gone no tug pushes towards +X from the stern"}
  faults.kill_s: {value: 700.0, source: ours, reason: "after the reference has settled at B (about 580 s); the launcher kills it at the step of 700 s, in lockstep"}
