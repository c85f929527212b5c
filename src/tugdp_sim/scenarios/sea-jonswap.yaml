# Beyond the paper: dp-tuned in a sea its observers' wave model did not generate: a JONSWAP
# spectrum (Hs 0.12 m, Tp 7 s, gamma 3.3) as a sum of seeded components, its peak where the
# observers assume it, so that what differs is the spectrum's shape (broader, with an
# omega^-5 tail) and that the motion is not the model's own process.
extends: dp-tuned
meta:
  name: {value: sea-jonswap, source: ours, reason: "bundled mismatched-sea scenario"}
  description: {value: "dp-tuned in a JONSWAP sea of Hs 0.12 m and Tp 7 s, a sum of 200 seeded components per DOF", source: ours, reason: "neither observer wins by being the plant's own wave model"}
overrides:
  waves.spectrum: {value: jonswap, source: ours, reason: "the wave motion from a JONSWAP spectrum (waves.hs_m, tp_s, gamma, components, rao as paper.yaml states them)"}
