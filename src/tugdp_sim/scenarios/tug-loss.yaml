# Beyond the paper: the paper run with one tug lost for 300 s after the ship has berthed.
extends: paper
meta:
  name: {value: tug-loss, source: ours, reason: "bundled fault scenario"}
  description: {value: "tug 1 (stern, port side) is lost from 700 s to 1000 s; the allocator re-allocates to the other three", source: ours, reason: "a DP system must survive losing a tug"}
overrides:
  faults.tug_lost: {value: 1, source: ours, reason: "the stern port tug: with it gone, no tug pushes towards +X from the stern"}
  faults.tug_lost_s: {value: 700.0, source: ours, reason: "after the reference has settled at B (about 580 s)"}
  faults.tug_back_s: {value: 1000.0, source: ours, reason: "300 s without it, then 500 s to recover before the end"}
