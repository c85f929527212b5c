"""Start the tugdp nodes as separate processes, watch them, see them end.

No launch_ros here: each node is its installed executable (<prefix>/lib/<pkg>/<exe>, the
one `ros2 run` starts), as the run plan says (tugdp_sim.launching.RunPlan, which the
installed launch file carries out too: the nodes, their parameters file, the replacements,
the faults, what is expected back). Once the plant has run its
last step every node ends by itself; one that does not, or a node that dies, is reported.
A worker can be replaced by a command of the user's (`replace`, docs/interfaces.md): it is
started in the same environment, stopped (SIGINT, then SIGKILL) once the recorder is done,
and writes no report; such a run is judged by the plant and the recorder.

The plan's process faults are played by tugdp_ros.faults; the shared memory dead processes
leave is removed before and after by tugdp_ros.shm. A tug whose process dies does not end
the run: the plant counts it lost and the others carry on; only the plant, the recorder or a
node of the control chain ending badly does.
What it did and saw (kills, the death it stopped on, the end) goes to logs/launcher.json with
wall times (s since the epoch), which scripts/tugdp chaos reads.
"""
from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any, Protocol

import yaml  # rclpy's own dependency
from ament_index_python.packages import get_package_prefix

from tugdp_core import graph
from tugdp_ros import relay, transport
from tugdp_ros.faults import ClockAction, FaultError, FaultPlayer, ProcessFault
from tugdp_ros.lifecycle import OUTPUT_FAILED, TEARDOWN_CRASHED, TEARDOWN_HUNG
from tugdp_ros.shm import clean_domain

POLL_S = 0.1  # how often (s) the launcher looks at its processes: a death is seen within this


class LaunchError(RuntimeError):
    """The node system failed; the message says which node and how."""


# Where a node runs: the command prefix and environment changes that start it there (e.g.
# `ip netns exec NS` for the hosts layout of scripts/tugdp run); None: a process here, with the run's environment.
Placement = Callable[[str], tuple[list[str], dict[str, str]]]
Progress = Callable[[float, float, float, int], None]
MakeListener = Callable[[Progress | None, bool], 'Listener']  # (progress, hear /clock) -> listener


class Listener(Protocol):
    """What run_nodes needs of its progress listener (a relay: tugdp_ros.relay)."""

    started: bool
    clock_ns: int  # the latest /clock heard (sim time, ns); -1 before the first
    waiting: list[str]  # what the plant last said the graph lacks

    def spin(self, timeout_s: float) -> None: ...

    def close(self) -> None: ...


def executable(pkg: str, exe: str) -> Path:
    path = Path(get_package_prefix(pkg)) / 'lib' / pkg / exe
    if not os.access(path, os.X_OK):
        raise LaunchError(f'{pkg}/{exe}: not installed at {path} (run scripts/tugdp setup)')
    return path


class Plan(Protocol):
    """What the launcher carries out of a run plan (tugdp_sim.launching.RunPlan)."""

    @property
    def out(self) -> Path: ...
    @property
    def params_file(self) -> Path: ...
    @property
    def nodes(self) -> tuple[str, ...]: ...  # start order
    @property
    def bundled(self) -> tuple[str, ...]: ...  # started from their executables: reports expected
    @property
    def replace(self) -> Mapping[str, tuple[str, ...]]: ...
    @property
    def faults(self) -> tuple[ProcessFault, ...]: ...
    @property
    def steps(self) -> int: ...
    @property
    def period_s(self) -> float: ...


def fleet_of(params_file: Path) -> int:
    """The tugs of a run, from its parameters file (a key /tug_i/tug per tug)."""
    try:
        keys = list((yaml.safe_load(params_file.read_text()) or {}).keys())
    except (OSError, yaml.YAMLError) as exc:
        raise LaunchError(f'{params_file}: not a readable parameters file ({exc})') from None
    return graph.fleet_size([str(k) for k in keys])


def sensors_output_of(params_file: Path) -> str:
    """What a run's sensors publish (sensors.output, the plant's parameter), from its
    parameters file: which of the graph's sensor rows it has."""
    try:
        params = yaml.safe_load(params_file.read_text()) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise LaunchError(f'{params_file}: not a readable parameters file ({exc})') from None
    plant = (params.get(graph.TIME_AUTHORITY) or {}).get('ros__parameters') or {}
    return str((plant.get('sensors') or {}).get('output', graph.DEFAULT_OUTPUT))


def output_problem(out: Path, node: str) -> str:
    """Why a node that exited with OUTPUT_FAILED could not write: the disk of `out` full, or
    what its report says."""
    try:
        free = shutil.disk_usage(out).free
    except OSError:
        free = -1
    if 0 <= free < 1 << 20:
        return f'no space left on the device of {out} ({free} bytes free)'
    report = read_report(out / 'logs' / f'{node}.json') or {}
    return str(report.get('output_error') or 'an I/O error')


@dataclass
class Proc:
    name: str
    popen: subprocess.Popen[bytes]
    log: IO[bytes]
    report: Path
    stopped: bool = False
    replaced: bool = False  # a command of the user's, not the bundled executable

    def read_report(self) -> dict[str, Any] | None:
        return read_report(self.report)


def read_report(path: Path) -> dict[str, Any] | None:
    """A node's exit report, or None if it wrote none (or an unreadable one)."""
    try:
        report: dict[str, Any] = json.loads(path.read_text())
        return report
    except (OSError, ValueError):
        return None


@dataclass
class System:
    out: Path
    params_file: Path
    env: dict[str, str]
    procs: dict[str, Proc] = field(default_factory=dict)
    replace: dict[str, tuple[str, ...]] = field(default_factory=dict)  # node -> the command started instead
    exit_walls: dict[str, float] = field(default_factory=dict)  # node -> when stop() saw it end (s since the epoch)
    gone: set[str] = field(default_factory=set)  # tugs whose process died (killed or not): no report expected
    # node -> its fault, unless the bag holds its exit counts (unconfirmed_problems)
    unconfirmed: dict[str, str] = field(default_factory=dict)

    def start(self, names: tuple[str, ...], placement: Placement | None = None, again: bool = False) -> None:
        """Start each node (`again`: a tug started once more, its log appended to)."""
        logs = self.out / 'logs'
        logs.mkdir(parents=True, exist_ok=True)
        env = dict(self.env, ROS_LOG_DIR=str(logs / 'ros'), PYTHONUNBUFFERED='1')
        for name in names:
            spec = graph.row(name)
            report = logs / f'{name}.json'
            report.unlink(missing_ok=True)
            ns = ['-r', f'__ns:={graph.namespace(name)}'] if graph.tug_of(name) else []
            cmd = list(self.replace.get(name, ())) or [
                str(executable(spec.package, spec.executable)), '--ros-args', '-r', f'__node:={graph.ros_node(name)}',
                *ns, '--params-file', str(self.params_file), '-p', f'report_file:={report}']
            log = (logs / f'{name}.log').open('ab' if again else 'wb')
            node_env = dict(env, TUGDP_NODE=name, TUGDP_PARAMS_FILE=str(self.params_file)) if name in self.replace \
                else env
            if graph.tug_of(name):  # a vessel of its own: UDPv4 on loopback, no shared memory (tugdp_ros.transport)
                node_env = dict(node_env, FASTRTPS_DEFAULT_PROFILES_FILE=str(self.vessel_profile()))
            if placement is not None:  # where the layout runs it: a command prefix, environment changes
                prefix, extra = placement(name)
                cmd, node_env = [*prefix, *cmd], dict(node_env, **extra)
            try:
                popen = subprocess.Popen(cmd, stdout=log, stderr=log, env=node_env, start_new_session=True)
            except OSError as exc:
                log.close()
                raise LaunchError(f'--replace {name}: cannot start {cmd[0]!r}: {exc.strerror}') from None
            self.procs[name] = Proc(name, popen, log, report, replaced=name in self.replace)

    def vessel_profile(self) -> Path:
        """The Fast DDS profile of a tug's process (written once per run, in logs/)."""
        path = self.out / 'logs' / 'vessel.xml'
        if not path.exists():
            base = self.env.get('FASTRTPS_DEFAULT_PROFILES_FILE')
            path.write_text(transport.udp_profile(Path(base) if base else None, transport.LOOPBACK))
        return path

    def dead(self) -> list[tuple[str, int]]:
        """Nodes that ended, not stopped by us, and not tugs (a tug's death is the plant's to survive: `tugs_gone`)."""
        return [(p.name, p.popen.returncode) for p in self.procs.values()
                if not p.stopped and not graph.tug_of(p.name) and p.popen.poll() is not None]

    def tugs_gone(self) -> list[tuple[str, int]]:
        """Tugs whose process ended badly since the last look (the plant counts them lost)."""
        out = []
        for p in self.procs.values():
            if graph.tug_of(p.name) and not p.stopped and p.popen.poll() not in (None, 0):
                p.stopped = True
                p.log.close()
                self.gone.add(p.name)
                out.append((p.name, int(p.popen.returncode)))
        return out

    def interrupt(self) -> None:
        """SIGINT to every node still running: each finishes (its exit counts, a short
        wait for acknowledgements) and exits; the recorder finalises the bag."""
        for p in self.procs.values():
            if not p.stopped and p.popen.poll() is None:
                p.popen.send_signal(signal.SIGINT)

    def stop(self, names: tuple[str, ...], timeout_s: float = 15.0) -> list[str]:
        """SIGINT each, wait; SIGKILL what is left. Returns problems (non-zero exits, kills)."""
        problems = []
        running = [self.procs[n] for n in names if n in self.procs]
        for p in running:
            if p.popen.poll() is None:
                p.popen.send_signal(signal.SIGINT)
        for p in running:
            code = wait_or_kill(p.popen, timeout_s)
            self.exit_walls.setdefault(p.name, time.time())
            if code is None:
                problems.append(f'{p.name}: did not stop within {timeout_s:g} s of SIGINT; killed (its stacks '
                                f'are in {self.out / "logs" / (p.name + ".log")})')
            elif problem := self.exit_problem(p, code):
                problems.append(problem)
            p.stopped = True
            p.log.close()
        return problems

    def wait_exit(self, names: tuple[str, ...], timeout_s: float) -> list[str]:
        """Wait until each has exited by itself (every node ends once the run is over), at most
        `timeout_s` in all; one still running is a problem, then stopped (SIGINT, SIGKILL).
        Returns problems (non-zero exits, nodes that did not end by themselves)."""
        problems = []
        end = time.monotonic() + timeout_s
        for name in names:
            p = self.procs[name]
            try:
                code = p.popen.wait(timeout=max(end - time.monotonic(), 0.01))
            except subprocess.TimeoutExpired:
                problems.append(f'{name}: still running {timeout_s:g} s after the end of the run; interrupted')
                problems += self.stop((name,))
                continue
            p.stopped = True
            p.log.close()
            problem = self.exit_problem(p, code)
            if problem:
                problems.append(problem)
        return problems

    def exit_problem(self, p: Proc, code: int) -> str | None:
        """What is wrong with a node's exit, or None: exit 0, or a teardown that hung (its
        watchdog ended it) or crashed after the node's work was done (its report says exit 0):
        a warning. A
        node whose only fault is that its exit counts were never acknowledged is judged
        once the recorder has ended (unconfirmed_problems)."""
        if code == 0:
            return None
        log = self.out / 'logs' / (p.name + '.log')
        report = p.read_report()
        if code == TEARDOWN_HUNG and report is not None and report.get('exit_code') == 0:
            print(f'tugdp run: warning: {p.name} had done its work when rclpy\'s teardown hung; its watchdog '
                  f'ended it (stacks in {log})', file=sys.stderr, flush=True)
            return None
        if code in TEARDOWN_CRASHED and report is not None and report.get('exit_code') == 0:
            print(f'tugdp run: warning: {p.name} had done its work when rclpy\'s teardown crashed '
                  f'({signal.Signals(-code).name}; its stack in {log})', file=sys.stderr, flush=True)
            return None
        problem = f'{p.name}: exited with code {code} (log: {log})'
        if code in (1, TEARDOWN_HUNG) and report is not None and report.get('unacked') == ['/' + graph.EXIT]:
            self.unconfirmed[p.name] = problem
            return None
        return problem

    def unconfirmed_problems(self) -> list[str]:
        """The nodes whose exit counts no subscriber acknowledged (their only fault), judged
        by the recorder's report: recorded, nothing was lost (a warning: the acknowledgement
        did not come back, seen once in the hosts layout under load); not recorded, a problem."""
        report = self.procs[graph.RECORDER].read_report() if graph.RECORDER in self.procs else None
        recorded = set(report.get('exits_recorded', ())) if report is not None else set()
        problems = []
        for name, problem in self.unconfirmed.items():
            if name in recorded:
                print(f'tugdp run: warning: {name}\'s exit counts are in the bag but their acknowledgement '
                      f'never reached it ({problem})', file=sys.stderr, flush=True)
            else:
                problems.append(f'{problem}; its exit counts are not in the bag')
        return problems

    def kill(self, name: str, clock_ns: int) -> dict[str, Any]:
        """A process fault: SIGKILL to a node's process group. Returns what was done."""
        p = self.procs[name]
        event = {'node': name, 'pid': p.popen.pid, 'sent_wall': time.time(), 'clock_ns': clock_ns}
        try:
            os.killpg(p.popen.pid, signal.SIGKILL)
        except ProcessLookupError:
            event['gone'] = True  # it had ended already
        if graph.tug_of(name):  # survived by the plant: seen gone at once, not a death of the run
            p.popen.wait()
            p.stopped = True
            p.log.close()
            self.gone.add(name)
        print(f'tugdp run: fault: SIGKILL to {name} (pid {p.popen.pid}) at sim time {clock_ns * 1e-9:.1f} s',
              file=sys.stderr, flush=True)
        return event

    def pause(self, name: str, clock_ns: int) -> dict[str, Any]:
        """A stall: SIGSTOP to a node's process group. Returns what was done."""
        p = self.procs[name]
        event: dict[str, Any] = {'node': name, 'pid': p.popen.pid, 'stopped_wall': time.time(), 'clock_ns': clock_ns}
        try:
            os.killpg(p.popen.pid, signal.SIGSTOP)
        except ProcessLookupError:
            event['gone'] = True
        print(f'tugdp run: fault: SIGSTOP to {name} (pid {p.popen.pid}) at sim time {clock_ns * 1e-9:.1f} s',
              file=sys.stderr, flush=True)
        return event

    def resume(self, name: str) -> dict[str, Any]:
        """The stall's end: SIGCONT to the node's process group."""
        p = self.procs[name]
        with contextlib.suppress(ProcessLookupError):
            os.killpg(p.popen.pid, signal.SIGCONT)
        print(f'tugdp run: fault: SIGCONT to {name} (pid {p.popen.pid})', file=sys.stderr, flush=True)
        return {'continued_wall': time.time()}

    def kill_all(self) -> None:
        for p in self.procs.values():
            if p.popen.poll() is None:
                os.killpg(p.popen.pid, signal.SIGKILL)
                p.popen.wait()

    def reports(self) -> dict[str, dict[str, Any]]:
        return {n: r for n, p in self.procs.items() if (r := p.read_report()) is not None}


def run_nodes(plan: Plan, env: dict[str, str], progress: Progress | None, ready_timeout_s: float = 60.0,
              interrupted: Callable[[], bool] = lambda: False, placement: Placement | None = None,
              make_listener: MakeListener | None = None, actions: list[ClockAction] | None = None
              ) -> dict[str, Any]:
    """Carry out `plan` to the end: its nodes started (its replacements instead of those
    workers), its process faults played, every bundled node seen to end well. Returns the
    nodes' reports (none from a replacement); LaunchError on any failure. `placement` and
    `make_listener` (the progress listener's factory) come from a layout, as do `actions`
    (played at their sim times)."""
    system = System(plan.out, plan.params_file, env, replace=dict(plan.replace))
    player = FaultPlayer(plan.faults, list(actions or []), plan.period_s, POLL_S)
    events: dict[str, Any] = {'started_wall': time.time(), 'kills': [], 'restarts': [], 'tugs_gone': [],
                              'actions': [], 'death': None}
    events['stale_dds_removed_before'] = clean_domain(env)  # before the listener's relay makes its own
    listener: Listener = (make_listener or relay.here(plan.out / 'logs', env))(progress, player.listens)
    problems: list[str] = []
    try:
        system.start(plan.nodes, placement=placement)
        supervise(system, listener, player, placement, events, interrupted, ready_timeout_s)
        workers = tuple(n for n in plan.bundled if n not in (graph.TIME_AUTHORITY, graph.RECORDER, *system.gone))
        problems += system.wait_exit(workers, timeout_s=25.0)
        problems += system.wait_exit((graph.RECORDER,), timeout_s=60.0)
        problems += system.unconfirmed_problems()
        for note in system.stop(tuple(system.replace), timeout_s=10.0):  # not judged: the plant and bag are
            print(f'tugdp run: note: replacement {note}', file=sys.stderr, flush=True)
    except BaseException as exc:
        events['failed'] = str(exc) or type(exc).__name__
        events['interrupted_wall'] = time.time()
        player.resume_all(system)  # a stopped process would hear no signal
        system.interrupt()  # all at once: the recorder drains while the others finish
        system.stop(tuple(n for n in plan.nodes if n != graph.RECORDER), timeout_s=10.0)
        system.stop((graph.RECORDER,), timeout_s=60.0)
        if isinstance(exc, (FaultError, relay.RelayError)):
            raise LaunchError(str(exc)) from None
        raise
    finally:
        system.kill_all()
        listener.close()  # a relay process: never hangs (tugdp_ros.relay)
        events['stopped_wall'] = time.time()
        events['stop_walls'] = system.exit_walls
        events['stale_dds_removed_after'] = clean_domain(env)  # what killed or cut processes left
        write_events(plan.out / 'logs' / 'launcher.json', events)
    if problems:
        raise LaunchError('; '.join(problems))
    return checked_reports(system.reports(), plan.out, plan.steps, (*system.replace, *system.gone), plan.nodes)


def supervise(system: System, listener: Listener, player: FaultPlayer, placement: Placement | None,
              events: dict[str, Any], interrupted: Callable[[], bool], ready_timeout_s: float) -> None:
    """Watch the running system until the plant has ended well: faults played as they fall
    due, a tug's death survived, any other death or a graph that never matches a LaunchError."""
    plant = system.procs[graph.TIME_AUTHORITY]
    t0 = time.monotonic()
    while True:
        if interrupted():
            raise KeyboardInterrupt
        listener.spin(POLL_S if not player.urgent else POLL_S / 10)  # a fault due: look often
        player.play(system, listener, placement, events)
        for name, code in system.tugs_gone():  # survived: the plant counts it lost
            events['tugs_gone'].append({'node': name, 'code': code, 'seen_wall': time.time()})
            print(f'tugdp run: {name} exited with code {code}; the plant counts it lost and the run goes on',
                  file=sys.stderr, flush=True)
        dead = [(n, c) for n, c in system.dead() if n != plant.name and c != 0]  # exit 0: its run is over
        if dead:
            raise died(system, *dead[0], listener.clock_ns, events)
        if plant.popen.poll() is not None:
            break
        if not listener.started and time.monotonic() - t0 > ready_timeout_s:
            lacks = f' ({" | ".join(listener.waiting)})' if listener.waiting else ''
            raise LaunchError(f'the graph did not match within {ready_timeout_s:g} s{lacks}; see '
                              f'{system.out / "logs"}')
    plant.stopped = True
    plant.log.close()
    problem = system.exit_problem(plant, plant.popen.returncode)
    if problem:
        events['death'] = death(plant.name, plant.popen.returncode, listener.clock_ns)
        raise LaunchError(f'node {problem}')


def death(name: str, code: int, clock_ns: int) -> dict[str, Any]:
    return {'node': name, 'code': code, 'seen_wall': time.time(), 'clock_ns': clock_ns}


def died(system: System, name: str, code: int, clock_ns: int, events: dict[str, Any]) -> LaunchError:
    """A node of the ship died: said, recorded in events, and the error that ends the run."""
    events['death'] = death(name, code, clock_ns)
    cause = f'exit code {code}'
    if code == OUTPUT_FAILED:
        cause = f'could not write its output: {output_problem(system.out, name)}'
    shown = f'{name} (replaced by {" ".join(system.replace[name])!r})' if system.procs[name].replaced else name
    print(f'\ntugdp run: node {shown} died ({cause}); stopping the others', file=sys.stderr, flush=True)
    return LaunchError(f'node {shown} died ({cause}); see {system.out / "logs" / (name + ".log")}')


def write_events(path: Path, events: dict[str, Any]) -> None:
    """The launcher's own record of a run (logs/launcher.json); a full disk loses only it."""
    with contextlib.suppress(OSError):
        path.write_text(json.dumps(events, indent=2) + '\n')


def checked_reports(reports: dict[str, dict[str, Any]], out: Path, expected_steps: int,
                    replaced: tuple[str, ...] = (), names: tuple[str, ...] = ()) -> dict[str, dict[str, Any]]:
    """The nodes' reports of a run that ended well: one from every bundled node of `names`
    (but `replaced` and tugs gone), the plant's steps all run (and with a replacement, no
    deadline missed)."""
    missing = [n for n in names if n not in reports and n not in replaced]
    if missing:
        raise LaunchError(f'no report from {", ".join(missing)}; see {out / "logs"}')
    plant_report = reports[graph.TIME_AUTHORITY]
    if plant_report.get('steps') != expected_steps:
        raise LaunchError(f'plant ran {plant_report.get("steps")} of {expected_steps} steps')
    if replaced and plant_report.get('missed_deadlines'):  # the lockstep is what a replacement is held to
        raise LaunchError(f'plant missed {plant_report["missed_deadlines"]} deadlines waiting for '
                          f'{graph.TUG_COMMAND} (replaced: {", ".join(replaced)}); see {out / "logs"}')
    return reports


COMPOSED = 'composed'  # the one process of the composed layout (tugdp_sim/composed.py)


def wait_or_kill(popen: subprocess.Popen[Any], timeout_s: float) -> int | None:
    """Wait for a process already told to stop (SIGINT); after `timeout_s` SIGUSR1 (a tugdp
    process dumps its threads' stacks to its log), 1 s, then SIGKILL of its process group.
    Returns its exit code, or None when it had to be killed."""
    try:
        return popen.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        popen.send_signal(signal.SIGUSR1)
        time.sleep(1.0)
        os.killpg(popen.pid, signal.SIGKILL)
        popen.wait()
        return None


def run_composed(plan: Plan, env: dict[str, str], progress: Progress | None, ready_timeout_s: float = 60.0,
                 interrupted: Callable[[], bool] = lambda: False) -> dict[str, Any]:
    """Carry out `plan` as one process (every node on one executor) to the end. Returns the
    nodes' reports; LaunchError naming the node on any failure."""
    if plan.replace or plan.faults:
        raise LaunchError('the composed layout has no process to replace or kill: use the processes layout')
    logs = plan.out / 'logs'
    logs.mkdir(parents=True, exist_ok=True)
    env = dict(env, ROS_LOG_DIR=str(logs / 'ros'), PYTHONUNBUFFERED='1')
    names = plan.nodes
    for name in (*names, COMPOSED):
        (logs / f'{name}.json').unlink(missing_ok=True)
    cmd = [str(executable('tugdp_sim', COMPOSED)), '--reports', str(logs), '--ros-args', '--params-file',
           str(plan.params_file)]
    log_file = logs / f'{COMPOSED}.log'
    clean_domain(env)
    listener = relay.here(logs, env)(progress, False)
    with log_file.open('wb') as log:
        popen = subprocess.Popen(cmd, stdout=log, stderr=log, env=env, start_new_session=True)
        try:
            t0 = time.monotonic()
            while popen.poll() is None:
                if interrupted():
                    raise KeyboardInterrupt
                listener.spin(POLL_S)
                if not listener.started and time.monotonic() - t0 > ready_timeout_s:
                    raise LaunchError(f'the graph did not match within {ready_timeout_s:g} s; see {log_file}')
        except BaseException as exc:
            if popen.poll() is None:
                popen.send_signal(signal.SIGINT)  # every node finishes, the bag is finalised
                wait_or_kill(popen, 60.0)
            if isinstance(exc, relay.RelayError):
                raise LaunchError(str(exc)) from None
            raise
        finally:
            listener.close()
            clean_domain(env)
    if popen.returncode != 0:
        report = read_report(logs / f'{COMPOSED}.json') or {}
        if report.get('failed_node'):
            raise LaunchError(f'node {report["failed_node"]}: {report.get("error")} (log: {log_file})')
        raise LaunchError(f'{COMPOSED}: exited with code {popen.returncode} (log: {log_file})')
    reports = {n: r for n in names if (r := read_report(logs / f'{n}.json')) is not None}
    return checked_reports(reports, plan.out, plan.steps, names=names)


def check_counts(reports: dict[str, dict[str, Any]]) -> dict[str, int]:
    """Recorded >= published by the system for every topic (more: a publisher outside the
    system, e.g. a test injecting garbage, or a replacement, which writes no report);
    LaunchError naming each topic that lost any."""
    published: dict[str, int] = {}
    for r in reports.values():
        for t, c in r.get('published', {}).items():
            published[t] = published.get(t, 0) + int(c)
    recorded = {t: int(c) for t, c in reports.get(graph.RECORDER, {}).get('recorded', {}).items()}
    bad = [f'{t}: published {published.get(t, 0)}, recorded {recorded.get(t, 0)}'
           for t in sorted(set(published) | set(recorded)) if published.get(t, 0) > recorded.get(t, 0)]
    if bad:
        raise LaunchError('recorder lost messages: ' + '; '.join(bad))
    return recorded
