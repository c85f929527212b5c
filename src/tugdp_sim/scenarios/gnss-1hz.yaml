# Beyond the paper: dp-tuned with a GNSS receiver at 1 Hz, the rate many model-ship
# receivers give, in place of 5 Hz RTK: the observer runs nine steps in ten on its prediction.
extends: dp-tuned
meta:
  name: {value: gnss-1hz, source: ours, reason: "bundled timing scenario"}
  description: {value: "dp-tuned with a 1 Hz GNSS", source: ours, reason: "what slower position sensing costs the control"}
overrides:
  sensors.gnss_rate_hz: {value: 1.0, source: ours, reason: "1 Hz: a low-cost single-band receiver's default output rate, as on many model ships; a divisor of the 10 Hz control rate"}
