# Beyond the paper: dp-tuned with every tug's command 200 ms late on its radio link, two
# control periods: what a slow link (a UHF modem, a busy Wi-Fi) costs the control.
extends: dp-tuned
meta:
  name: {value: tug-delay-200ms, source: ours, reason: "bundled timing scenario"}
  description: {value: "dp-tuned with a 200 ms radio link to every tug", source: ours, reason: "what a delayed command costs the control"}
overrides:
  links.latency_steps: {value: [2], source: ours, reason: "200 ms, two control periods, on every tug's link (the link model's latency in sim time; in the hosts layout links.netem_delay_ms would delay the packets in wall time on top, which the lockstep waits out)"}
