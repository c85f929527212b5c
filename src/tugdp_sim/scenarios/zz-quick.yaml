extends: fleet-tolerant-restart
meta:
  name: {value: zz-quick, source: ours, reason: "test"}
  description: {value: "test", source: ours, reason: "test"}
overrides:
  run.duration_s: {value: 30.0, source: ours, reason: "short"}
  faults.kill_node: {value: tug_1, source: ours, reason: "t"}
  faults.kill_s: {value: 10.0, source: ours, reason: "t"}
  faults.restart_s: {value: 20.0, source: ours, reason: "t"}
