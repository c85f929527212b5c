"""The berthing run of tugdp on ROS 2 Jazzy: the nodes of tugdp_core.graph, each its
installed executable (layout:=processes) or all in one process (layout:=composed), with the
parameters of a scenario, then the run's summary.

    ros2 launch tugdp_bringup berthing.launch.py scenario:=paper seed:=7 duration:=60 out:=runs/x
    ros2 launch tugdp_bringup berthing.launch.py live:=8765      # watch it in Foxglove, paced at x1

Each tug of the scenario is a node `tug` in namespace /tug_i (4 for paper, 6 for
fleet-tolerant); a tug that exits is counted lost by the plant and the run goes on.
tugdp_sim.launching builds the run plan (the nodes, their parameters, the layout) and writes
out/scenario.yaml and out/params.yaml from it, as `scripts/tugdp run` does; this file carries
the plan out as launch actions; the recorder writes out/bag. Once the plant has run its last step every node ends by
itself; when the recorder (composed: the one process) has exited 0, `summary` of
tugdp_analysis writes out/summary.json, the figures and the animation (plots:=false: the
summary only) and prints the closing table, as `scripts/tugdp run` does, and the launch ends
(exit 0). A node exiting with a non-zero code ends the launch with code 1, naming the node
(the others are interrupted; the recorder finalises the bag; once it has ended, `summary
--failed` writes out/summary.json of what the bag holds, marked failed and partial, as
`scripts/tugdp run` does); composed, the node whose callback raised is named in
out/logs/composed.json and the log.
"""
import subprocess

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.substitutions import ExecutableInPackage

from tugdp_core import graph
from tugdp_sim import launching

ARGUMENTS = {
    'scenario': ('paper', 'bundled scenario name or YAML file'),
    'seed': ('', "noise seed (empty: the scenario's)"),
    'duration': ('', "sim time in s (empty: the scenario's)"),
    'out': ('', 'output directory for scenario.yaml, params.yaml, bag/ and summary.json (empty: runs/<UTC time>)'),
    'real_time_factor': ('', 'pace sim time at this multiple of wall time (0: lockstep, as fast as it goes; '
                             'empty: 0, or 1 with live or clock wall)'),
    'clock': ('', "run.clock: lockstep (the plant waits for each step's command) or wall (the plant steps on its "
                  "own timer in wall time); empty: the scenario's"),
    'layout': ('processes', 'processes: one process per node; composed: every node in one process, one executor'),
    'plots': ('true', 'true: the figures and the animation beside summary.json; false: summary.json only'),
    'live': ('0', 'serve the run live on the Foxglove WebSocket protocol at ws://127.0.0.1:PORT for Foxglove or '
                  'Lichtblick (tugdp_analysis live; 8765 is their default; 0: off)'),
}
SWITCH = {'true': True, 'false': False}


class NodeFailed(RuntimeError):
    """Raised in the launch's event loop, which then shuts down and returns 1."""


def exit_cause(name, code):
    return f'node {name} exited with code {code}'


def check_exit(name, event, _context, failed=None):
    """A non-zero exit ends the launch naming the node; once one has, the others' exits while
    the launch stops them (a teardown ended by its watchdog, -14) are its consequence, not
    another cause."""
    if event.returncode != 0:
        if failed:
            return
        cause = exit_cause(name, event.returncode)
        if failed is not None:
            failed.append(cause)
        raise NodeFailed(cause)


def failed_summary(out, context, failed):
    """After a failed run, once the recorder has ended: summary.json of what the bag holds,
    marked failed (and partial), as `scripts/tugdp run` writes it. Run here, to its end: the
    launch is shutting down and starts no new process."""
    exe = ExecutableInPackage(executable='summary', package='tugdp_analysis').perform(context)
    subprocess.run([exe, str(out / 'bag'), '--out', str(out), '--failed', failed[0]], timeout=300, check=False)


def summary(out, layout, plots):
    """The end of the run: tugdp_analysis's summary of the bag (summary.json, figures, table)."""
    cmd = [ExecutableInPackage(executable='summary', package='tugdp_analysis'), str(out / 'bag'), '--out', str(out),
           '--layout', layout] + ([] if plots else ['--no-plots'])
    return ExecuteProcess(cmd=cmd, name='summary', output='screen')


def nodes(context):
    args = {name: LaunchConfiguration(name).perform(context) for name in ARGUMENTS}
    plots = args.pop('plots').lower()
    if plots not in SWITCH:
        raise ValueError(f'launch argument plots: {plots!r} is not true or false')
    live = args.pop('live')
    if not live.isdigit() or int(live) > 65535:
        raise ValueError(f'launch argument live: {live!r} is not a TCP port (1 to 65535) or 0')
    if not args['real_time_factor'] and int(live):
        args['real_time_factor'] = '1'
    plan = launching.from_arguments(args.pop('scenario'), **args)
    out, params_file, layout = plan.out, plan.params_file, plan.layout
    tugs = sum(1 for name in plan.nodes if graph.tug_of(name))
    # the live view first, so that a viewer sees the run from its first step; it ends itself after the run
    view = [Node(package='tugdp_analysis', executable='live', name='live', output='screen',
                 parameters=[{'port': int(live), 'tugs': tugs}])] if int(live) else []
    failed = []  # why nodes exited non-zero: the run is over, its summary.json says so

    def last(name):  # the last process to end: once it has exited 0 after a clean run, the summary
        def on_exit(event, ctx):
            if event.returncode != 0 or failed:
                first = not failed
                if first:
                    failed.append(exit_cause(name, event.returncode))
                failed_summary(out, ctx, failed)
                if first:
                    raise NodeFailed(failed[0])
                return None
            return [summary(out, layout, SWITCH[plots])]
        return on_exit

    if layout == 'composed':
        node = Node(package='tugdp_sim', executable='composed', parameters=[str(params_file)], output='screen',
                    arguments=['--reports', str(out / 'logs')])
        return [*view, node, RegisterEventHandler(OnProcessExit(target_action=node, on_exit=last('composed')))]
    actions = list(view)
    # off the lockstep every node traces its messages on the steady clock: summary.json's latency_ms
    env = {'TUGDP_TRACE_DIR': str(out / 'logs' / 'trace')} if plan.scenario['run.clock'] == 'wall' else {}
    for name in plan.nodes:
        spec = graph.row(name)
        node = Node(package=spec.package, executable=spec.executable, name=graph.ros_node(name),
                    namespace=graph.namespace(name), parameters=[str(params_file)], output='screen',
                    additional_env=env)
        if graph.tug_of(name):  # a tug that dies is counted lost by the plant: the run goes on
            on_exit = lambda event, ctx, name=name: print(  # noqa: E731
                f'tugdp: {name} exited with code {event.returncode}; the plant counts it lost') \
                if event.returncode and not failed else None
        else:
            on_exit = last(name) if name == graph.RECORDER else (
                lambda event, ctx, name=name: check_exit(name, event, ctx, failed))
        actions += [node, RegisterEventHandler(OnProcessExit(target_action=node, on_exit=on_exit))]
    return actions


def generate_launch_description():
    return LaunchDescription([
        *(DeclareLaunchArgument(name, default_value=default, description=text)
          for name, (default, text) in ARGUMENTS.items()),
        OpaqueFunction(function=nodes),
    ])
