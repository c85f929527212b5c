# Beyond the paper: dp-tuned's ship held at the berth, as a basin's station-keeping test. The
# ship starts at B and the DP system keeps it there for 10 min in the paper's sea: the phase of
# a DP operation where the tugs' commands, and so the DP computer's timing, matter most, at a
# fifth of the berthing's length (docs/timing.md runs it off the lockstep against the lockstep).
extends: dp-tuned
meta:
  name: {value: station-keeping, source: ours, reason: "bundled timing scenario"}
  description: {value: "dp-tuned held at the berth B for 600 s", source: ours, reason: "station keeping without the approach: what the DP computer's timing costs where it matters most"}
overrides:
  ship.start_xy_m: {value: [10.0, 10.0], source: ours, reason: "at the berth B from the start"}
  ship.start_psi_deg: {value: 0.0, source: ours, reason: "at B's heading"}
  run.duration_s: {value: 600.0, source: ours, reason: "10 min: 400 s of station keeping after the observer's and the bias's 200 s transient, 2 min of wall time at x5"}
  analysis.station_keeping_from_s: {value: 200.0, source: ours, reason: "once the bias estimate has settled (its time constant is 100 s) and the wave estimate with it: the transient_s of the observer metrics"}
