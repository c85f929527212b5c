"""The Foxglove layout of a run (Foxglove Studio 1.48 and Lichtblick read it), built for a fleet
of n tugs: a top-down 3D panel of the scene in `map` framing A and B, the tracking error
against the reference from the recorded scene/error topics, and one series per tug of the
delivered and the commanded force. No rclpy.

    python -m tugdp_analysis.layout [DOCS_DIR]   writes DOCS_DIR/foxglove-layout.json (the
                                                 paper's four tugs) and foxglove-layout-6.json
                                                 (fleet-tolerant's six); DOCS_DIR: docs

The error plots use each message's log time (the scene topics are logged at their step's
t_k; a Float64 has no header), the tug plots their header stamps.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from tugdp_core import graph

# Files written by main(): tugs -> name (docs/visualisation.md names them)
FILES = {4: 'foxglove-layout.json', 6: 'foxglove-layout-6.json'}

# One colour per series (matplotlib's tab10), also what the viewer test looks for in the plots
SERIES_COLOURS = ('#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b',
                  '#e377c2', '#7f7f7f', '#bcbd22', '#17becf')

# The 3D camera: orthographic, top-down, east right and north up (thetaOffset 0 keeps map's x
# to the right), centred between A = (0, 0) and B = (10, 10) m; its view is CAMERA_SPAN_M high
# and as wide as the panel's aspect makes it.
CAMERA_TARGET_M = (5.0, 5.0)  # map (ENU), m
CAMERA_SPAN_M = 20.0  # visible height (m)
GRID_M = (-2.0, 12.0)  # the 1 m grid's extent on both axes (m, map): A and B with 2 m around


def scene_panel() -> dict[str, Any]:
    """The 3D panel: the scene topics in `map`, top-down, a 1 m grid around A and B. Foxglove
    1.48 draws the markers and the reference pose, but no nav_msgs/Odometry (its 3D panel has no
    renderer for it); viewers that do draw the odometries as arrows darker than the outlines at
    the same poses, which stay visible."""
    size = GRID_M[1] - GRID_M[0]
    centre = (GRID_M[0] + GRID_M[1]) / 2.0
    return {
        'foxglovePanelTitle': 'Scene (map, ENU, north up)',
        'followMode': 'follow-none',
        'followTf': graph.FRAME_MAP_ENU,
        'cameraState': {
            'perspective': False, 'distance': CAMERA_SPAN_M, 'phi': 0, 'thetaOffset': 0,
            'targetOffset': [*CAMERA_TARGET_M, 0], 'target': [0, 0, 0], 'targetOrientation': [0, 0, 0, 1],
            'fovy': 45, 'near': 0.5, 'far': 5000,
        },
        'scene': {'enableStats': False, 'transforms': {'showLabel': False}},
        'transforms': {f'frame:{graph.FRAME_MAP_ENU}': {'visible': False}},  # no axes drawn at A
        'topics': {
            '/' + graph.SCENE_MARKERS: {'visible': True},
            '/' + graph.SCENE_TRUTH: {'visible': True, 'type': 'arrow', 'color': '#0b2f4a'},
            '/' + graph.SCENE_ESTIMATE: {'visible': True, 'type': 'arrow', 'color': '#8a4000'},
            '/' + graph.SCENE_REFERENCE: {'visible': True, 'type': 'arrow', 'color': '#60606080'},
        },
        'layers': {
            'grid': {
                'layerId': 'foxglove.Grid', 'instanceId': 'grid', 'label': 'Grid (1 m)', 'visible': True,
                'frameId': graph.FRAME_MAP_ENU, 'size': size, 'divisions': round(size), 'lineWidth': 1,
                'color': '#24824880', 'position': [centre, centre, 0], 'rotation': [0, 0, 0],
            },
        },
        'publish': {'type': 'point', 'poseTopic': '/move_base_simple/goal', 'pointTopic': '/clicked_point',
                    'poseEstimateTopic': '/initialpose'},
        'imageMode': {},
    }


def plot_panel(title: str, unit: str, series: list[tuple[str, str]], timestamp: str) -> dict[str, Any]:
    """A time plot of (message path, label) series in SERIES_COLOURS' order, against
    'receiveTime' (log time) or 'headerStamp'; the legend beside the chart (not over it).
    Foxglove 1.48 draws a line through each series (and a 1 px dot at each message): a path
    that gives one number per message is a line, one that gives several a scatter."""
    return {
        'paths': [{'value': path, 'enabled': True, 'timestampMethod': timestamp, 'label': label,
                   'color': SERIES_COLOURS[i % len(SERIES_COLOURS)]} for i, (path, label) in enumerate(series)],
        'showXAxisLabels': True, 'showYAxisLabels': True, 'showLegend': True, 'legendDisplay': 'left',
        'showPlotValuesInLegend': False, 'isSynced': True, 'xAxisVal': 'timestamp', 'sidebarDimension': 110,
        'foxglovePanelTitle': f'{title} ({unit})', 'minYValue': None, 'maxYValue': None,
    }


def layout(n_tugs: int) -> dict[str, Any]:
    """The layout for a fleet of n_tugs (tugs/status force_delivered[i] and tugs/command
    force[i], i = 0..n-1, labelled tug 1..n as their namespaces /tug_i)."""
    if n_tugs < 1:
        raise ValueError(f'layout: a fleet needs at least one tug, not {n_tugs}')
    position, north, east, heading = ('/' + t for t in graph.SCENE_ERROR)
    tugs = range(n_tugs)
    config = {
        '3D!scene': scene_panel(),
        'Plot!position_error': plot_panel(
            'Position error, truth - reference', 'm',
            [(f'{position}.data', '|error|'), (f'{north}.data', 'north'), (f'{east}.data', 'east')], 'receiveTime'),
        'Plot!heading_error': plot_panel(
            'Heading error, truth - reference', 'deg',  # recorded in rad; .@rad2deg: Foxglove's modifier
            [(f'{heading}.data.@rad2deg', 'psi - psi_d')], 'receiveTime'),
        'Plot!tug_forces': plot_panel(
            f'Tug forces delivered, {graph.TUG_STATUS}', 'N',
            [(f'/{graph.TUG_STATUS}.force_delivered[{i}]', f'tug {i + 1}') for i in tugs], 'headerStamp'),
        'Plot!tug_commands': plot_panel(
            f'Tug forces commanded, {graph.TUG_COMMAND}', 'N',
            [(f'/{graph.TUG_COMMAND}.force[{i}]', f'tug {i + 1}') for i in tugs], 'headerStamp'),
    }
    return {
        'configById': config,
        'globalVariables': {},
        'userNodes': {},
        'playbackConfig': {'speed': 1},
        'layout': {
            'direction': 'row', 'splitPercentage': 58, 'first': '3D!scene',
            'second': {
                'direction': 'column', 'splitPercentage': 50,
                'first': {'direction': 'column', 'first': 'Plot!position_error', 'second': 'Plot!heading_error'},
                'second': {'direction': 'column', 'first': 'Plot!tug_forces', 'second': 'Plot!tug_commands'},
            },
        },
    }


def text(n_tugs: int) -> str:
    """layout(n_tugs) as the committed files hold it."""
    return json.dumps(layout(n_tugs), indent=2) + '\n'


def write(docs: Path) -> list[Path]:
    """Write every layout of FILES into docs; the paths written."""
    out = []
    for n, name in FILES.items():
        path = docs / name
        path.write_text(text(n))
        out.append(path)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='python -m tugdp_analysis.layout', description=__doc__.split('\n\n')[0])
    parser.add_argument('docs', nargs='?', default='docs', type=Path, help='where to write them (default: docs)')
    args = parser.parse_args(argv)
    for path in write(args.docs):
        print(path)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
