# system/ready: the control plane of a run (docs/interfaces.md), one message of five kinds.
# Unstamped: it is about the graph, not a step. A node that starts late reads what was said
# before it (reliable, transient local).
uint8 READY=0    # `node` has matched every subscription it has (information, not a gate)
uint8 JOIN=1     # tug `node` asks to join the ship; `nonce`: its process's own
uint8 GRANT=2    # the plant sums tug `node`'s reports from step `k`, answering its `nonce`
uint8 LOST=3     # the plant counts tug `node` lost (a live tug asks to join again)
uint8 RELEASE=4  # the launcher has played the fault of gate `k`; `node`: the tug whose request to
                 # join it waited for, or empty
uint8 kind
# A node's name in the graph: plant, observer, ..., tug_i for a tug (not its ROS name).
string node
string nonce
# GRANT: the first step whose report is summed; RELEASE: the gate's step; 0 otherwise.
int64 k
