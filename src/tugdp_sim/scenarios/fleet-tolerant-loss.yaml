# Beyond the paper: the single-loss tolerant fleet loses its worst tug mid-run and
# for good. Where the four-tug fleet's consequence analysis warns (tug-loss, paper: a single
# loss would lose position), this fleet's holds until the loss; after it five tugs are left,
# and no five tugs are single-loss tolerant (tugdp_core.fleet), so it may then warn.
extends: fleet-tolerant
meta:
  name: {value: fleet-tolerant-loss, source: ours, reason: "bundled fault scenario"}
  description: {value: "fleet-tolerant loses tug 1 (transom, port), the tug whose loss leaves the least capability, at 750 s and never gets it back", source: ours, reason: "a tolerant fleet must still berth after its worst single failure"}
overrides:
  faults.tug_lost: {value: 1, source: ours, reason: "the worst single loss of the LP (tied with its mirror image, tug 2): 0.083 N held from the weakest direction afterwards, against 0.091 N (tugs 5, 6) and 0.138 N (tugs 3, 4); one transom tug is left for all the surge push"}
  faults.tug_lost_s: {value: 750.0, source: ours, reason: "mid-run, while the ship is still on its way to B (the reference arrives at about 1000 s)"}
  faults.tug_back_s: {value: 2000.0, source: ours, reason: "after the end of the run (1500 s): never back, so the five tugs left must berth the ship"}
