# Beyond the paper: one tug's process dies, then is started again; it rejoins the fleet.
extends: fleet-tolerant
meta:
  name: {value: fleet-tolerant-restart, source: ours, reason: "bundled fault scenario"}
  description: {value: "fleet-tolerant: tug 1's (transom, port) process is killed (SIGKILL) at 700 s and started again at 900 s: lost within the step deadline, it rejoins through the handshake and is allocated again", source: ours, reason: "a tug whose computer reboots must be taken back"}
overrides:
  faults.kill_node: {value: tug_1, source: ours, reason: "the worst single loss of the fleet (fleet-tolerant-loss)"}
  faults.kill_s: {value: 700.0, source: ours, reason: "mid-approach (dp-tuned's reference arrives at about 1000 s); the launcher kills it at the step of 700 s, in lockstep"}
  faults.restart_s: {value: 900.0, source: ours, reason: "200 s without it; the launcher starts its process again at the step of 900 s and sim time waits until the tug has joined"}
