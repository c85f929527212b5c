"""The node graph (tugdp_core.graph) is the one description of the system: the lockstep chain
is a cycle of it, the truth stays with the sensor model (and the recorder, which records it and
draws the scene no node reads), and the real nodes have exactly the endpoints it lists."""
from __future__ import annotations

from pathlib import Path

import pytest

from tugdp_core import graph
from tugdp_sim import bundled


def test_chain_is_the_lockstep_cycle_of_the_graph() -> None:
    """CHAIN[i] publishes CHAIN_TOPICS[i] first, which CHAIN[i+1] computes step k from; the last feeds the plant."""
    assert len(graph.CHAIN) == len(graph.CHAIN_TOPICS) == len(set(graph.CHAIN))
    for i, node in enumerate(graph.CHAIN):
        nxt = graph.CHAIN[(i + 1) % len(graph.CHAIN)]
        assert graph.NODES[node].publishes[0] == graph.CHAIN_TOPICS[i], node
        assert graph.CHAIN_TOPICS[i] in graph.NODES[nxt].reads, (nxt, graph.CHAIN_TOPICS[i])


@pytest.mark.parametrize('output', list(graph.SENSOR_ROWS))
def test_every_topic_has_one_publisher_and_truth_one_reader(output: str) -> None:
    """In the run of each sensors.output (its sensor rows: sensors, or drivers and navsat)."""
    published = [t for n in graph.nodes(output) for t in graph.NODES[n].publishes]
    assert len(published) == len(set(published))
    recorder = graph.NODES[graph.RECORDER]
    for name in graph.per_step(1, output):  # recorded: read by the recorder, or drawn by it (the scene)
        t = graph.base_topic(name)
        assert graph.TOPICS[t].recorded and (t in recorder.reads) != (t in recorder.publishes), t
        assert t not in graph.foreign(output) and (name in graph.recorded(1, output) or t in recorder.publishes), t
    # the sensor model and the recorder (which also draws the scene): no estimator or controller
    assert set(graph.TRUTH_READERS) == {'sensors', 'drivers', graph.RECORDER}
    for t in graph.TRUTH:
        assert set(graph.readers(t, 4, output)) <= set(graph.TRUTH_READERS), t
    model = graph.SENSOR_ROWS[output][0]  # the sensor model of this output
    assert set(graph.readers(graph.SHIP_STATE, 6, output)) == {model, graph.RECORDER}
    assert graph.foreign(output) == frozenset({graph.GNSS_FIX, graph.GNSS_IMU} if output == 'measurement' else ())
    # the scene reaches no node, so the truth it draws goes nowhere in the loop
    assert recorder.publishes == graph.AT_SCENE_RATE and set(graph.SCENE_FROM) <= set(recorder.reads)
    for t in graph.AT_SCENE_RATE:
        assert graph.readers(t, 4) == (), t
    assert graph.TOPICS[graph.SCENE_TRUTH].truth and graph.TOPICS[graph.SCENE_MARKERS].truth
    # guidance, recorder, time sources (a tug has none: it needs no clock)
    readers = 2 if output == 'measurement' else 3  # and the navsat converter
    assert graph.reader_count(graph.CLOCK, 6, output) == readers + len(graph.sim_time_nodes(6, output))
    assert graph.sim_time_nodes(6) == graph.SIM_TIME


@pytest.mark.parametrize('n', [4, 6])
def test_the_fleet_is_one_row_expanded_per_tug(n: int) -> None:
    """Every tug is its row's node tug_i in namespace /tug_i; its report tug_i/report is read by
    the plant and the recorder; tugs/command by every tug, the plant and the recorder."""
    tugs = graph.fleet_names(n)
    assert tugs == tuple(f'tug_{i}' for i in range(1, n + 1))
    order = graph.start_order(n)
    assert order[0] == graph.RECORDER and order[-1] == graph.TIME_AUTHORITY and set(tugs) <= set(order)
    assert len(order) == len(graph.nodes()) - 1 + n and graph.TUG not in order
    for i in range(1, n + 1):
        topic = graph.fleet_topic(graph.TUG_REPORT, i)
        assert graph.readers(topic, n) == (graph.RECORDER, graph.TIME_AUTHORITY), topic
        assert graph.base_topic(topic) == graph.TUG_REPORT and graph.type_of(topic) == 'tugdp_msgs/msg/TugReport'
        assert graph.namespace(f'tug_{i}') == f'/tug_{i}' and graph.params_key(f'tug_{i}') == f'/tug_{i}/tug'
        assert graph.row(f'tug_{i}') is graph.NODES[graph.TUG]
    assert set(graph.readers(graph.TUG_COMMAND, n)) == {graph.RECORDER, graph.TIME_AUTHORITY, *tugs}
    assert graph.fleet_size([graph.params_key(x) for x in order]) == n
    assert graph.base_topic('tug_x/report') == 'tug_x/report' and graph.base_topic('tugs/command') == 'tugs/command'
    assert not graph.TOPICS[graph.PROGRESS].recorded  # wall-clock data stays out of the bag


@pytest.mark.system
def test_real_nodes_have_the_graph_endpoints(tmp_path: Path) -> None:
    """Each node, its row's class built in this process from a run's parameters file, publishes
    and reads exactly the graph topics its row lists (and system/ready, system/exit,
    /clock of sim time), no other graph topic; a node asking for one its row lacks is refused."""
    import rclpy

    from tugdp_sim import launching
    params = tmp_path / 'params.yaml'
    extra = {'recorder': {'output': str(tmp_path / 'bag')}, 'plant': {'progress_period_s': 1.0}}
    navsat = launching.parameters(bundled.load('sensors-navsatfix'), 1, {})  # the rows of its sensors
    launching.write_parameters(params, {**launching.parameters(bundled.load('paper'), 1, extra),
                                        **{n: navsat[n] for n in graph.SENSOR_ROWS['navsatfix']}})

    def names(endpoints: list) -> set[str]:
        return {e.topic_name if e.topic_name == graph.CLOCK else graph.base_topic(e.topic_name.lstrip('/'))
                for e in endpoints}

    rclpy.init(args=['--ros-args', '--params-file', str(params)])
    try:
        for name, spec in graph.NODES.items():
            node = launching.node_class(name)(namespace='/tug_2') if spec.fleet else launching.node_class(name)()
            pubs = set(spec.publishes + spec.announces + graph.NODE_BASE_PUBLISHES)
            subs = set(spec.reads + spec.listens) | ({graph.CLOCK} if spec.sim_time else set())
            if name == graph.RECORDER:  # what paper's run has of its row: not the other sensors' topics
                subs -= graph.foreign()
            assert names(node.publishers) & set(graph.TOPICS) == pubs, name
            assert names(node.subscriptions) & set(graph.TOPICS) == subs, name
            other = next(t for t in graph.TOPICS if t not in spec.listens)
            with pytest.raises(ValueError, match='not among the topics its row of the graph listens to'):
                node.listen(other, lambda _msg: None)
            if name == graph.RECORDER:
                node.writer.close()
            node.destroy_node()
    finally:
        rclpy.try_shutdown()


def complete(topic: str, tugs: int = 4) -> tuple[list[graph.Endpoint], list[graph.Endpoint]]:
    """The writer and readers of a per-step topic in the bundled graph, with the graph's QoS
    (/clock's time sources with rclpy's: best effort, volatile)."""
    writer = next(n for n, spec in graph.NODES.items() if graph.base_topic(topic) in spec.publishes)
    readers = [graph.Endpoint(n, True, True) for n in graph.readers(topic, tugs)]
    if topic == graph.CLOCK:
        readers += [graph.Endpoint(n, False, False) for n in graph.sim_time_nodes(tugs)]
    return [graph.Endpoint(writer, True, True)], readers


def test_unmatched_names_what_a_topic_lacks() -> None:
    for topic in graph.per_step(4):
        writers, readers = complete(topic)
        assert graph.unmatched(topic, writers, readers, 4) is None, topic
        assert graph.unmatched(topic, [], readers, 4) == f'{topic}: no writer'
        n = len(graph.readers(topic, 4))
        if n == 0:  # the scene's topics: published for viewers, read by no node of the graph
            assert topic in graph.AT_SCENE_RATE, topic
            continue
        lacking = graph.unmatched(topic, writers, [r for r in readers if r.node != graph.RECORDER or not r.reliable],
                                  4)
        assert lacking is not None and f'{n - 1} of {n} readers' in lacking and graph.RECORDER in lacking, lacking
        # a stranger reading too (a probe) is no harm; a writer of another QoS is named
        assert graph.unmatched(topic, writers, [*readers, graph.Endpoint('probe', True, True)], 4) is None
        volatile = graph.unmatched(topic, [*writers, graph.Endpoint('mine', True, False)], readers, 4)
        assert volatile == f"{topic}: not the graph's QoS (reliable, transient-local): mine", volatile
    writers, readers = complete(graph.WRENCH)
    best_effort = [graph.Endpoint('pd', False, True), *readers[1:]]  # the allocator's place taken
    got = graph.unmatched(graph.WRENCH, writers, best_effort, 4)
    assert got is not None and '1 of 2 readers' in got and "QoS (reliable, transient-local): pd" in got, got
    writers, readers = complete(graph.CLOCK)
    got = graph.unmatched(graph.CLOCK, writers, readers[:-1], 4)  # a node without use_sim_time
    assert got == f'{graph.CLOCK}: {len(graph.SIM_TIME) - 1} of {len(graph.SIM_TIME)} time sources (nodes with ' \
                  'use_sim_time)', got


def test_the_step_join_runs_a_step_once_every_topic_of_it_is_in() -> None:
    """Unordered: a step runs when complete, whatever came first; in order: a complete step
    waits for every earlier one; one topic: each message is its step."""
    from tugdp_core.join import StepJoin
    ran: list[tuple[int, dict]] = []
    j = StepJoin(('a', 'b'), lambda k, m: ran.append((k, m)))
    for topic, k, msg in (('a', 1, 'a1'), ('b', 0, 'b0'), ('b', 1, 'b1')):
        j.add(topic, k, msg)
    assert ran == [(1, {'a': 'a1', 'b': 'b1'})] and set(j.pending) == {0}
    ran.clear()
    j = StepJoin(('a', 'b'), lambda k, m: ran.append((k, m)), in_order=True)
    j.add('a', 1, 'a1')
    j.add('b', 1, 'b1')
    assert ran == []  # step 1 is complete, step 0 is not
    j.add('b', 0, 'b0')
    j.add('a', 0, 'a0')
    assert [k for k, _ in ran] == [0, 1] and ran[0][1] == {'b': 'b0', 'a': 'a0'} and not j.pending
    ran.clear()
    StepJoin(('c',), lambda k, m: ran.append((k, m))).add('c', 7, 'c7')
    assert ran == [(7, {'c': 'c7'})]
    with pytest.raises(ValueError, match='at least one topic'):
        StepJoin((), lambda k, m: None)
