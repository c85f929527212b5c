"""The tugdp node graph, the one source of truth: topics, types, QoS, frames, nodes, who
publishes and reads what, and the lockstep chain. Plain data: the nodes, the launcher, the
graph floor (skeleton), the topics tool and the tests all read it.

Names are relative (remappable, namespaceable) except /clock. Step k of the lockstep is
stamped t_k = k h exactly in integer nanoseconds, so every node recovers k from a stamp.
"""
from __future__ import annotations

from dataclasses import dataclass

CLOCK = '/clock'
SHIP_STATE = 'ship/state'  # truth: for recording and evaluation only
MEASUREMENT = 'sensors/measurement'
# What a GNSS receiver and a gyro compass publish, at their own rates (sensors.output: navsatfix):
# sensor_msgs/NavSatFix and sensor_msgs/Imu of base_link (REP-103/105), which the navsat
# converter turns into sensors/measurement
GNSS_FIX = 'sensors/fix'
GNSS_IMU = 'sensors/imu'
FRAME_SENSOR = 'base_link'  # the antenna and the compass at the body's origin (FLU)
# Off the lockstep a standard sensor's reader is best-effort and volatile (a driver with the
# sensor-data profile matches it): a lost sample is ridden over, not waited for
SENSOR_DRIVER_TOPICS = (GNSS_FIX, GNSS_IMU)
OBSERVER_STATE = 'observer/state'
REFERENCE = 'guidance/reference'
WRENCH = 'control/wrench'
TUG_COMMAND = 'tugs/command'
TUG_STATUS = 'tugs/status'  # the fleet as its tugs report it: who pushes, limits, delivered forces, states
TUG_REPORT = 'report'  # a tug's own report, in its namespace: tug_i/report (FLEET_TOPICS)
ALLOCATION_STATUS = 'allocation/status'
CONSEQUENCE = 'dp/consequence'  # OK / WARN / ERROR: the load held intact and after each single tug loss
# The control plane (tugdp_msgs types, docs/interfaces.md): no words in strings
READY = 'system/ready'  # Handshake: readiness (information, not a gate), a tug's join, grant and loss, gates
EXIT = 'system/exit'  # NodeExit: what each node received and rejected, once as it exits
OUTCOME = 'system/outcome'  # RunOutcome: the plant's, once after its last step
FLEET = 'system/fleet'  # FleetEvent: a tug counted lost or back
PROGRESS = 'system/progress'  # the plant's wall-clock progress for the launcher; never recorded
DIAGNOSTICS = '/diagnostics'  # off the lockstep: every node's watchdogs (a stale input: its age, the limit)
# The scene for RViz and Foxglove (REP-103/105 frames, standard types), at scene.rate_hz only
SCENE_TRUTH = 'scene/odometry'  # nav_msgs/Odometry of the truth, base_link in map
SCENE_ESTIMATE = 'scene/odometry_estimate'  # nav_msgs/Odometry of the estimate, base_link_estimate in map
SCENE_REFERENCE = 'scene/reference'  # geometry_msgs/PoseStamped of the reference eta_d
SCENE_MARKERS = 'scene/markers'  # visualization_msgs/MarkerArray: hull, ghost, reference, berth, tugs
# The truth's tracking error against the reference (std_msgs/Float64 each, for plots by log time):
# |p - p_d| (m), north and east (m), heading psi - psi_d (rad, wrapped)
SCENE_ERROR: tuple[str, ...] = ('scene/error/position', 'scene/error/north', 'scene/error/east',
                                'scene/error/heading')

FRAME_MAP = 'map_ned'
FRAME_BODY = 'base_link_frd'
FRAME_MAP_ENU = 'map'  # the ROS tools' world (ENU), tugdp_core.frames converts


@dataclass(frozen=True)
class Topic:
    type: str  # ROS type name, pkg/msg/Type
    frame: str  # header frame_id ('' for unstamped messages)
    recorded: bool = True  # the recorder takes it (wall-clock data stays out: bags are deterministic)
    truth: bool = False  # simulation truth (or drawn from it): only TRUTH_READERS may read it


TOPICS: dict[str, Topic] = {
    CLOCK: Topic('rosgraph_msgs/msg/Clock', ''),
    SHIP_STATE: Topic('tugdp_msgs/msg/ShipState', FRAME_MAP, truth=True),
    MEASUREMENT: Topic('tugdp_msgs/msg/Measurement', FRAME_MAP),
    GNSS_FIX: Topic('sensor_msgs/msg/NavSatFix', FRAME_SENSOR),
    GNSS_IMU: Topic('sensor_msgs/msg/Imu', FRAME_SENSOR),
    OBSERVER_STATE: Topic('tugdp_msgs/msg/ObserverState', FRAME_MAP),
    REFERENCE: Topic('tugdp_msgs/msg/Reference', FRAME_MAP),
    WRENCH: Topic('geometry_msgs/msg/WrenchStamped', FRAME_BODY),
    TUG_COMMAND: Topic('tugdp_msgs/msg/TugCommand', FRAME_BODY),
    TUG_STATUS: Topic('tugdp_msgs/msg/TugStatus', FRAME_BODY),
    TUG_REPORT: Topic('tugdp_msgs/msg/TugReport', FRAME_BODY),
    ALLOCATION_STATUS: Topic('tugdp_msgs/msg/AllocationStatus', FRAME_BODY),
    CONSEQUENCE: Topic('diagnostic_msgs/msg/DiagnosticArray', FRAME_BODY),
    READY: Topic('tugdp_msgs/msg/Handshake', ''),
    EXIT: Topic('tugdp_msgs/msg/NodeExit', ''),
    OUTCOME: Topic('tugdp_msgs/msg/RunOutcome', ''),
    FLEET: Topic('tugdp_msgs/msg/FleetEvent', ''),
    PROGRESS: Topic('tugdp_msgs/msg/Progress', '', recorded=False),
    DIAGNOSTICS: Topic('diagnostic_msgs/msg/DiagnosticArray', '', recorded=False),  # recorded off the lockstep
    SCENE_TRUTH: Topic('nav_msgs/msg/Odometry', FRAME_MAP_ENU, truth=True),
    SCENE_ESTIMATE: Topic('nav_msgs/msg/Odometry', FRAME_MAP_ENU),
    SCENE_REFERENCE: Topic('geometry_msgs/msg/PoseStamped', FRAME_MAP_ENU),
    SCENE_MARKERS: Topic('visualization_msgs/msg/MarkerArray', FRAME_MAP_ENU, truth=True),  # each marker's frame
    **{t: Topic('std_msgs/msg/Float64', '', truth=True) for t in SCENE_ERROR},
}
TYPES: dict[str, str] = {name: t.type for name, t in TOPICS.items()}
# Published at scene.rate_hz only, not every step (tugdp_core.scene.Scene.publishes)
AT_SCENE_RATE: tuple[str, ...] = (SCENE_TRUTH, SCENE_ESTIMATE, SCENE_REFERENCE, SCENE_MARKERS, *SCENE_ERROR)
RECORDED: tuple[str, ...] = tuple(name for name, t in TOPICS.items() if t.recorded)
TRUTH: tuple[str, ...] = tuple(name for name, t in TOPICS.items() if t.truth)


@dataclass(frozen=True)
class Node:
    """A node of the graph: every endpoint it has is listed here, and the node base
    (tugdp_ros.node.TugdpNode) creates exactly these, so a node cannot grow a hidden one."""

    package: str
    executable: str
    reads: tuple[str, ...] = ()  # topics whose step-k messages step k waits for (joined by step)
    publishes: tuple[str, ...] = ()  # per step, in the node's publish order
    listens: tuple[str, ...] = ()  # topics it takes as they come, not by step (no stamp, no join)
    announces: tuple[str, ...] = ()  # topics it publishes now and then, not every step
    sim_time: bool = True  # its clock follows /clock
    fleet: bool = False  # one instance per tug of the scenario: tug_i in namespace /tug_i (FLEET)


# Every node of the system by its default name. /clock (the time source of every sim-time
# node), system/ready and system/exit, which every tugdp node has
# (NODE_BASE_PUBLISHES), aside. The plant publishes step k+1 once it has step k's command;
# the recorder reads every recorded topic.
NODES: dict[str, Node] = {
    'plant': Node('tugdp_sim', 'plant', reads=(TUG_COMMAND, TUG_REPORT),
                  publishes=(SHIP_STATE, CLOCK, TUG_STATUS), listens=(READY,), announces=(PROGRESS, FLEET, OUTCOME),
                  sim_time=False),
    'sensors': Node('tugdp_sim', 'sensors', reads=(SHIP_STATE,),
                    publishes=(MEASUREMENT,)),
    # sensors.output: navsatfix, in place of sensors: the same GNSS and gyro as a receiver's and
    # a gyro compass's drivers (NavSatFix and Imu at their own rates), and the converter of
    # those standard messages into the measurement (what a real vessel's drivers feed)
    'drivers': Node('tugdp_sim', 'drivers', reads=(SHIP_STATE,), publishes=(GNSS_FIX, GNSS_IMU)),
    'navsat': Node('tugdp_observer', 'navsat', reads=(CLOCK, GNSS_FIX, GNSS_IMU), publishes=(MEASUREMENT,)),
    'observer': Node('tugdp_observer', 'observer', reads=(MEASUREMENT, TUG_STATUS), publishes=(OBSERVER_STATE,)),
    'guidance': Node('tugdp_control', 'guidance', reads=(CLOCK,),
                     publishes=(REFERENCE,)),
    'smc': Node('tugdp_control', 'smc', reads=(OBSERVER_STATE, REFERENCE),
                publishes=(WRENCH,)),
    'allocator': Node('tugdp_allocation', 'allocator', reads=(WRENCH, TUG_STATUS),
                      publishes=(TUG_COMMAND, ALLOCATION_STATUS)),
    # One per tug (fleet): its slot of tugs/command through its radio link, its report of
    # what it delivered; it answers the plant's join grant (listens to system/ready).
    'tug': Node('tugdp_tug', 'tug', reads=(TUG_COMMAND,), publishes=(TUG_REPORT,),
                listens=(READY,), sim_time=False, fleet=True),
    # off the chain: nothing waits for it; stopped with the workers once the plant ends
    'consequence': Node('tugdp_allocation', 'consequence', reads=(OBSERVER_STATE, TUG_STATUS),
                        publishes=(CONSEQUENCE,)),
    # The recorder also draws the scene (visualisation, off the chain: nothing waits for it)
    # from the inputs it records anyway, at scene.rate_hz only: a separate scene process
    # would add five deliveries a step for messages it mostly drops (docs/visualisation.md).
    # What it draws from the truth is truth itself; no node reads it. It records what it
    # reads as raw CDR (its `topics` parameter may add others) and joins SCENE_FROM by step.
    'recorder': Node('tugdp_sim', 'recorder', reads=tuple(t for t in RECORDED if t not in AT_SCENE_RATE),
                     publishes=AT_SCENE_RATE),
}
# Every tugdp node says it is ready on system/ready and publishes its exit on system/exit.
NODE_BASE_PUBLISHES: tuple[str, ...] = (READY, EXIT)
# Off the lockstep (run.clock: wall) every tugdp node also reports its watchdogs on /diagnostics
# (diagnostic_msgs, the ROS tools' topic), and the recorder takes it.
WALL_PUBLISHES: tuple[str, ...] = (DIAGNOSTICS,)
# Who may read the truth: the sensor model (the measurement of the truth, the loop's only way
# to it: sensors, or drivers) and the recorder (which records it and draws the scene from it).
TRUTH_READERS = ('sensors', 'drivers', 'recorder')
SCENE_FROM = (SHIP_STATE, OBSERVER_STATE, REFERENCE, TUG_STATUS, TUG_COMMAND)  # what the scene of step k draws
RECORDER = 'recorder'
TIME_AUTHORITY = 'plant'
LAUNCHER = 'tugdp_launcher'  # the launcher's listener: its name on system/ready (it releases gates)
TUG = 'tug'  # the fleet's row: one node per tug of the scenario (fleet_names)
# Topics of a fleet node, in its own namespace: tug i's is tug_i/<topic> from the root
# (fleet_topic); a row that reads one reads every tug's (expand).
FLEET_TOPICS: tuple[str, ...] = (TUG_REPORT,)
# The rows a run has by what its sensors publish (sensors.output); every other row runs in each.
SENSOR_ROWS: dict[str, tuple[str, ...]] = {'measurement': ('sensors',), 'navsatfix': ('drivers', 'navsat')}
DEFAULT_OUTPUT = 'measurement'


def nodes(output: str = DEFAULT_OUTPUT) -> tuple[str, ...]:
    """The rows of a run whose sensors publish `output` (sensors.output), in the graph's
    order; ValueError naming the key if it is none."""
    if output not in SENSOR_ROWS:
        raise ValueError(f"sensors.output = {output!r}: not one of {', '.join(SENSOR_ROWS)}")
    other = {n for o, rows in SENSOR_ROWS.items() if o != output for n in rows}
    return tuple(n for n in NODES if n not in other)


# The nodes that compute a step (all but the time authority and the recorder): stopped
# first at the end of a run, the recorder last. TUG stands for every tug (workers(n)).
# Every row's (either sensors.output's); the constants below are of DEFAULT_OUTPUT's run.
WORKERS: tuple[str, ...] = tuple(n for n in NODES if n not in (TIME_AUTHORITY, RECORDER))
SIM_TIME: tuple[str, ...] = tuple(n for n in nodes() if NODES[n].sim_time)
# Start order of a run: the recorder first (it must hear everything), the time authority last.
START_ORDER: tuple[str, ...] = (RECORDER, *(n for n in nodes() if n in WORKERS), TIME_AUTHORITY)
PER_STEP: tuple[str, ...] = tuple(dict.fromkeys(t for n in nodes() for t in NODES[n].publishes))

# The lockstep's critical path: each node computes step k from the previous one's message of
# step k, and the plant needs every tug's report to advance. Its length is the number of
# hops of the rclpy floor that scripts/tugdp bench measures. CHAIN[i] publishes
# CHAIN_TOPICS[i], which CHAIN[i + 1] reads, and the last one's the plant (a test checks it
# against NODES).
CHAIN = ('plant', 'sensors', 'observer', 'smc', 'allocator', TUG)
CHAIN_TOPICS = (SHIP_STATE, MEASUREMENT, OBSERVER_STATE, WRENCH, TUG_COMMAND, TUG_REPORT)


def tug_of(name: str) -> int:
    """The tug number of the name tug_i, else 0."""
    rest = name.removeprefix('tug_')
    return int(rest) if name.startswith('tug_') and rest.isdigit() and int(rest) >= 1 else 0


def fleet_names(n: int) -> tuple[str, ...]:
    """The graph names of a fleet of n tugs: tug_1 .. tug_n (node `tug` in namespace /tug_i)."""
    return tuple(f'tug_{i}' for i in range(1, n + 1))


def fleet_topic(topic: str, i: int) -> str:
    """Tug i's own topic (FLEET_TOPICS) from the root: tug_i/<topic>."""
    return f'tug_{i}/{topic}'


def base_topic(topic: str) -> str:
    """The graph topic a name stands for: tug_i/<topic> is <topic> of FLEET_TOPICS."""
    head, _, rest = topic.lstrip('/').partition('/')
    return rest if tug_of(head) and rest in FLEET_TOPICS else topic


def type_of(topic: str) -> str:
    """The ROS type of a topic of the graph (tug_i/report too); KeyError if it is none."""
    return TYPES[base_topic(topic)]


def row(name: str) -> Node:
    """The row of graph name `name` (tug_i: the fleet's row); KeyError if it has none."""
    return NODES[TUG] if tug_of(name) else NODES[name]


def namespace(name: str) -> str:
    """The ROS namespace graph node `name` runs in: /tug_i for a tug (a vessel of its own), else /."""
    return f'/{name}' if tug_of(name) else '/'


def ros_node(name: str) -> str:
    """Its ROS node name: the fleet row's executable (tug) in its namespace, else its graph name."""
    return NODES[TUG].executable if tug_of(name) else name


def params_key(name: str) -> str:
    """Its key in a ROS 2 parameters file: the fully qualified name of a namespaced node."""
    return f'{namespace(name)}/{ros_node(name)}' if tug_of(name) else name


def fleet_size(params_keys: list[str]) -> int:
    """The tugs of a run from the keys of its parameters file (params_key of each node)."""
    return sum(1 for key in params_keys if tug_of(key.strip('/').partition('/')[0]))


def _names(names: tuple[str, ...], n: int) -> tuple[str, ...]:
    return tuple(x for name in names for x in (fleet_names(n) if name == TUG else (name,)))


def expand(topics: tuple[str, ...], n: int) -> tuple[str, ...]:
    """Topics with each of FLEET_TOPICS as every tug's of a fleet of n."""
    return tuple(x for t in topics for x in ([fleet_topic(t, i) for i in range(1, n + 1)] if t in FLEET_TOPICS
                                             else [t]))


def workers(n: int, output: str = DEFAULT_OUTPUT) -> tuple[str, ...]:
    """The workers of a run with a fleet of n tugs and sensors publishing `output`."""
    return _names(tuple(x for x in nodes(output) if x in WORKERS), n)


def start_order(n: int, output: str = DEFAULT_OUTPUT) -> tuple[str, ...]:
    """START_ORDER of a run with a fleet of n tugs and sensors publishing `output`: every
    node of the run by its graph name."""
    return (RECORDER, *workers(n, output), TIME_AUTHORITY)


def per_step(n: int, output: str = DEFAULT_OUTPUT) -> tuple[str, ...]:
    """PER_STEP of such a run (each tug's report)."""
    return expand(tuple(dict.fromkeys(t for x in nodes(output) for t in NODES[x].publishes)), n)


def reads(name: str, n: int) -> tuple[str, ...]:
    """What graph node `name` reads by step with a fleet of n (a tug: the fleet topics of no other)."""
    return expand(row(name).reads, n)


def foreign(output: str = DEFAULT_OUTPUT) -> frozenset[str]:
    """The topics a run whose sensors publish `output` does not have: those only the other
    outputs' sensor rows publish."""
    mine = {t for x in nodes(output) for t in NODES[x].publishes}
    return frozenset(t for o, rows in SENSOR_ROWS.items() if o != output for x in rows
                     for t in NODES[x].publishes if t not in mine)


def recorded(n: int, output: str = DEFAULT_OUTPUT) -> tuple[str, ...]:
    """What the recorder of a run with a fleet of n and sensors publishing `output` records:
    its row's topics that the run has."""
    absent = foreign(output)
    return tuple(t for t in reads(RECORDER, n) if base_topic(t) not in absent)


def readers(topic: str, n: int, output: str = DEFAULT_OUTPUT) -> tuple[str, ...]:
    """Nodes of a run with a fleet of n that read a topic for their step (the recorder
    included); /clock also has the time source of every sim-time node, which `reader_count`
    counts."""
    return tuple(name for name in start_order(n, output) if topic in reads(name, n))


def reader_count(topic: str, n: int, output: str = DEFAULT_OUTPUT) -> int:
    """DDS readers of a per-step topic in the running graph with a fleet of n."""
    k = len(readers(topic, n, output))
    return k + len(sim_time_nodes(n, output)) if topic == CLOCK else k


def deliveries(n: int, output: str = DEFAULT_OUTPUT) -> int:
    """Messages the running graph with a fleet of n delivers a step: each per-step topic to
    each of its DDS readers (/clock to every time source too)."""
    return sum(reader_count(t, n, output) for t in per_step(n, output))


def sim_time_nodes(n: int, output: str = DEFAULT_OUTPUT) -> tuple[str, ...]:
    """The nodes whose clock follows /clock, with a fleet of n."""
    return _names(tuple(x for x in nodes(output) if NODES[x].sim_time), n)


@dataclass(frozen=True)
class QoS:
    """Reliable and transient-local everywhere: a reader that matches its writer after the
    first messages went out still receives them from the writer's history (discovery is not
    symmetric in time), so no step is lost at start-up. Writers keep the last `depth`
    samples for late joiners; readers keep all, and acknowledge samples as soon as they are
    in their history, so a reader that is slow to take them (the recorder) loses nothing."""

    depth: int = 1000  # writer history (samples)
    reliable: bool = True
    transient_local: bool = True


QOS = QoS()
DEPTH = QOS.depth
# A tug's report writer asserts its liveliness (AUTOMATIC: its process's DDS participant does,
# whatever its Python is doing) within this lease (s); the plant's reader requests the same,
# so a dead tug process or a cut link is seen as liveliness lost within it. A writer that
# offers a longer lease does not match the plant's reader (docs/interfaces.md).
FLEET_LEASE_S = 1.0


@dataclass(frozen=True)
class Endpoint:
    """A writer or reader of a topic as the graph API reports it."""

    node: str  # its node's name
    reliable: bool
    transient_local: bool

    @property
    def graph_qos(self) -> bool:
        """Reliability and durability are the graph's (history depth is not discovered)."""
        return self.reliable == QOS.reliable and self.transient_local == QOS.transient_local


def unmatched(topic: str, writers: list[Endpoint], readers_seen: list[Endpoint], n: int,
              output: str = DEFAULT_OUTPUT, wall: bool = False) -> str | None:
    """What keeps per-step `topic` from the lockstep's start, or None: it needs a writer and
    as many readers as the graph has with a fleet of n (`readers`), with the graph's QoS; /clock also the
    time source of every sim-time node (rclpy's own QoS: best effort, volatile, depth 1).
    Off the lockstep (`wall`) a standard sensor's readers may be of any QoS (SENSOR_DRIVER_TOPICS).

    Counting endpoints does not show that each writer has matched each reader yet; with the
    graph's QoS a reader that matches late still gets every sample from the writer's
    history, so the count is enough (docs/interfaces.md)."""
    def named(endpoints: list[Endpoint]) -> str:
        return ', '.join(sorted(e.node or '?' for e in endpoints)) or 'none'

    problems = []
    if not any(w.graph_qos for w in writers):
        problems.append('no writer')
    any_qos = wall and topic in SENSOR_DRIVER_TOPICS
    good = [r for r in readers_seen if r.graph_qos or any_qos]
    want = readers(topic, n, output)
    if len(good) < len(want):
        problems.append(f'{len(good)} of {len(want)} readers (seen: {named(good)}; '
                        f'the graph\'s: {", ".join(want)})')
    clocks = len(readers_seen) - len(good)  # /clock: the other readers are time sources
    if topic == CLOCK and clocks < len(sim_time_nodes(n, output)):
        problems.append(f'{clocks} of {len(sim_time_nodes(n, output))} time sources (nodes with use_sim_time)')
    wrong = [w for w in writers if not w.graph_qos] + ([] if topic == CLOCK or any_qos else
                                                       [r for r in readers_seen if not r.graph_qos])
    if wrong:
        problems.append(f'not the graph\'s QoS (reliable, transient-local): {named(wrong)}')
    return f'{topic}: ' + '; '.join(problems) if problems else None


def period_ns(h: float) -> int:
    """Control period h (s) in integer nanoseconds; ValueError unless exact to 1 ns."""
    ns = round(h * 1e9)
    if ns <= 0 or abs(ns - h * 1e9) > 1e-3:
        raise ValueError(f'run.control_period_s: {h} s is not a whole number of nanoseconds')
    return int(ns)


def stamp_ns(k: int, h_ns: int) -> int:
    """Stamp t_k = k h of step k (ns)."""
    return k * h_ns


def step_of(sec: int, nanosec: int, h_ns: int) -> int:
    """Step index k of a stamp; ValueError if the stamp is not on the step grid."""
    t = sec * 1_000_000_000 + nanosec
    k, rem = divmod(t, h_ns)
    if rem:
        raise ValueError(f'stamp {sec}.{nanosec:09d} s is not a multiple of the control period')
    return k
