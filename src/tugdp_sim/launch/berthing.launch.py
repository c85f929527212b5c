"""The berthing run of tugdp on ROS 2 Jazzy: the nodes of tugdp_core.graph, each its
installed executable (layout:=processes) or all in one process (layout:=composed), with the
parameters of a scenario.

    ros2 launch tugdp_sim berthing.launch.py scenario:=paper seed:=7 duration:=60 out:=runs/x

tugdp_ros.launching writes out/scenario.yaml and out/params.yaml, as `scripts/tugdp run`
does; the recorder writes out/bag. Once the plant has run its last step every node ends by
itself and the launch ends with them (exit 0). A node exiting with a non-zero code ends the
launch with code 1, naming the node (the others are interrupted; the recorder finalises the bag);
composed, the node whose callback raised is named in out/logs/composed.json and the log.
"""
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from tugdp_core import graph
from tugdp_ros import launching

ARGUMENTS = {
    'scenario': ('paper', 'bundled scenario name or YAML file'),
    'seed': ('', "noise seed (empty: the scenario's)"),
    'duration': ('', "sim time in s (empty: the scenario's)"),
    'out': ('', 'output directory for scenario.yaml, params.yaml and bag/ (empty: runs/<UTC time>)'),
    'real_time_factor': ('0', 'pace sim time at this multiple of wall time (0: lockstep, as fast as it goes)'),
    'layout': ('processes', 'processes: one process per node; composed: every node in one process, one executor'),
}
LAYOUTS = ('processes', 'composed')


class NodeFailed(RuntimeError):
    """Raised in the launch's event loop, which then shuts down and returns 1."""


def check_exit(name, event, _context):
    if event.returncode != 0:
        raise NodeFailed(f'node {name} exited with code {event.returncode}')


def nodes(context):
    args = {name: LaunchConfiguration(name).perform(context) for name in ARGUMENTS}
    layout = args.pop('layout')
    if layout not in LAYOUTS:
        raise ValueError(f'launch argument layout: {layout!r} is not one of {", ".join(LAYOUTS)}')
    params_file = launching.from_arguments(args.pop('scenario'), **args)
    if layout == 'composed':
        node = Node(package='tugdp_sim', executable='composed', parameters=[str(params_file)], output='screen',
                    arguments=['--reports', str(params_file.parent / 'logs')])
        on_exit = OnProcessExit(target_action=node, on_exit=lambda event, ctx: check_exit('composed', event, ctx))
        return [node, RegisterEventHandler(on_exit)]
    actions = []
    for name in launching.START_ORDER:
        spec = graph.NODES[name]
        node = Node(package=spec.package, executable=spec.executable, name=name, parameters=[str(params_file)],
                    output='screen')
        on_exit = OnProcessExit(target_action=node, on_exit=lambda event, ctx, name=name: check_exit(name, event, ctx))
        actions += [node, RegisterEventHandler(on_exit)]
    return actions


def generate_launch_description():
    return LaunchDescription([
        *(DeclareLaunchArgument(name, default_value=default, description=text)
          for name, (default, text) in ARGUMENTS.items()),
        OpaqueFunction(function=nodes),
    ])
