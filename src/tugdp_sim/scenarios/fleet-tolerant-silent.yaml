# Beyond the paper: one tug's process dies and never comes back; the others carry on.
extends: fleet-tolerant
meta:
  name: {value: fleet-tolerant-silent, source: ours, reason: "bundled fault scenario"}
  description: {value: "fleet-tolerant: tug 1's (transom, port) process is killed (SIGKILL) at 700 s: it goes silent, the plant counts it lost within the step deadline and the allocator uses the other five", source: ours, reason: "a DP system must survive a tug that goes silent"}
overrides:
  faults.kill_node: {value: tug_1, source: ours, reason: "the worst single loss of the fleet (fleet-tolerant-loss)"}
  faults.kill_s: {value: 700.0, source: ours, reason: "mid-approach (dp-tuned's reference arrives at about 1000 s); the launcher kills it at the step of 700 s, in lockstep"}
