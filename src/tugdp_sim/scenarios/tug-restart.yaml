# Beyond the paper: one tug's process dies, then is started again; it rejoins the fleet.
extends: paper
meta:
  name: {value: tug-restart, source: ours, reason: "bundled fault scenario"}
  description: {value: "tug 1's process is killed (SIGKILL) at 700 s and started again at 900 s: lost within the step deadline, it rejoins through the handshake and is allocated again", source: ours, reason: "a tug whose computer reboots must be taken back"}
overrides:
  faults.kill_node: {value: tug_1, source: ours, reason: "the stern port tug, as in tug-loss: with it gone no tug pushes towards +X from the stern"}
  faults.kill_s: {value: 700.0, source: ours, reason: "after the reference has settled at B (about 580 s); the launcher kills it at the step of 700 s, in lockstep"}
  faults.restart_s: {value: 900.0, source: ours, reason: "200 s without it; the launcher starts its process again at the step of 900 s and sim time waits until the tug has joined"}
