# Beyond the paper: the smallest fleet of pushing-only tugs that keeps capability in
# every load direction after the loss of any one tug. No fleet of fewer than six can
# (tugdp_core.fleet's proof); `scripts/tugdp capability --fleet-search` found this one on the
# hull outline (docs/capability.md, "The smallest fleet that survives any single tug loss").
# Everything else is dp-tuned's: the same ship, disturbances, sensors, tug dynamics and gains.
extends: dp-tuned
meta:
  name: {value: fleet-tolerant, source: ours, reason: "bundled scenario name"}
  description: {value: "dp-tuned's berthing with six pushing tugs on the hull outline, pushing perpendicular to it: after any single loss the others still hold a load from every direction", source: ours, reason: "a DP class 2 style fleet: no single failure loses position"}
overrides:
  tugs.contact_x_m: {value: [-1.025, -1.025, 0.87125, 0.87125, 0.66625, 0.66625], source: ours, reason: "tugs 1-2 on the transom (x = -L/2); tugs 3-6 on the bow taper, 3/8 and 7/8 of the way from the stem (1.025, 0) to the shoulders (0.615, +-0.2): the fleet search's best on points 0.1 m apart along the outline (two yaw arms per side, 0.75 and 0.52 m, so a bow pair can turn the ship either way)"}
  tugs.contact_y_m: {value: [-0.15, 0.15, -0.075, 0.075, -0.175, 0.175], source: ours, reason: "transom tugs 0.05 m in from the corners (0.4 m beam, the paper's), so their surge push also gives +-0.15 N m/N of yaw; bow tugs on the taper's line y = 0.2 (1.025 - x) / 0.41"}
  tugs.push_angle_deg: {value: [0.0, 0.0, 116.00335, -116.00335, 116.00335, -116.00335], source: ours, reason: "each tug pushes along the hull's inward normal, as a tug's fendered bow does (at an angle it would slide): ahead on the transom; on the taper, whose edge runs 0.41 m aft for 0.2 m out, atan2(0.41, 0.2) = 64.0 deg from astern, towards the centreline (port +, starboard -)"}
  tugs.f_max_n: {value: [0.5, 0.5, 0.5, 0.5, 0.5, 0.5], source: paper, reason: "the paper's tug (Fig. 5): more tugs, not stronger ones"}
  tugs.lag_s: {value: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0], source: ours, reason: "dp-tuned's tug: about 6 s at full scale, Froude-scaled to 1 s"}
  tugs.rate_limit_n_per_s: {value: [0.1, 0.1, 0.1, 0.1, 0.1, 0.1], source: ours, reason: "dp-tuned's tug: 0 to f_max in 5 s"}
  allocation.preload_n: {value: 0.05, source: ours, reason: "dp-tuned's standing push per tug (10 % f_max, contact kept); the six bow and transom pushes balance in surge, sway and yaw (B has a positive null vector), so it costs thrust, not position"}
