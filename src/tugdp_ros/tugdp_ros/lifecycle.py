"""A node process's life: init, spin until SIGINT/SIGTERM or until the node is done, finish
(its messages acknowledged, its report written), and a teardown that never hangs."""
from __future__ import annotations

import contextlib
import faulthandler
import gc
import os
import resource
import signal
import sys
from collections.abc import Callable, Sequence
from typing import Any

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

# Longest teardown (s) of a node stopped by a signal before it was done (its report is written):
# the launcher is stopping a failed run, and a teardown that hangs must not hold it up. It
# covers rclpy's teardown only (such a node ends with os._exit, not the interpreter's exit):
# 0.05 s at most measured with twelve processes ending at once; rclpy's rare deadlock in
# destroy_publisher is cut here (seen in a chaos run: it had held the exit 1.5 s).
INTERRUPTED_TEARDOWN_S = 0.75
# Exit status of a node that could not write its output (a full disk, an I/O error): EX_IOERR
# of sysexits.h. What it had written stays readable (the recorder's bag: every complete chunk).
OUTPUT_FAILED = 74
# Exit status of a process whose rclpy teardown hung after its work was done (report written,
# everything acknowledged): killed by its own SIGALRM after the stacks went to stderr.
TEARDOWN_HUNG = -signal.SIGALRM
# Exit statuses of a process that crashed in rclpy's teardown (faulthandler dumps its stack to
# stderr): seen here 3 times in about 80 runs whose plant was killed early, SIGSEGV inside
# rcl's node destruction (Node.destroy_node, destroy_when_not_in_use) after the node's work
# and report were done. Like a hung teardown, a warning when the report says its work ended well.
TEARDOWN_CRASHED = (-signal.SIGSEGV, -signal.SIGABRT, -signal.SIGBUS)


def cpu_s() -> float:
    """CPU time (s, user + system, every thread) this process has used so far."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def make_executor() -> Any:
    """The executor every node spins (a node process with spin_once, the composed process with
    spin_for): rclpy's EventsExecutor (default; the
    lockstep ran 1.7x faster on it than on the SingleThreadedExecutor), or with
    TUGDP_EXECUTOR=single the SingleThreadedExecutor."""
    if os.environ.get('TUGDP_EXECUTOR', 'events') == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    return SingleThreadedExecutor()


SLICE_S = 0.05  # wall time (s) an executor runs callbacks between two looks at the node and at signals


def spin_for(executor: Any, seconds: float = SLICE_S, until: Future | None = None) -> None:
    """Run the executor's callbacks for `seconds` of wall time (or less), in rclpy's C++ loop
    (spin_until_future_complete) instead of returning to Python after every event as spin_once
    does; sooner once `until` is done. While callbacks keep coming (a paced or busy graph) the
    loop may not return at its timeout: only the future stops it, so whoever must stop the
    spinning (a signal handler) completes `until`. Used by the composed process only: in a node
    process of its own it made short runs end badly about one time in two here (a node's exit
    diagnostics never recorded, or a teardown hanging), so those keep spin_once."""
    executor.spin_until_future_complete(until if until is not None else Future(), timeout_sec=seconds)


def freeze_startup() -> None:
    """Move every object made so far (the modules rclpy, numpy and scipy bring, the node and its
    cores: about 90 000) to the collector's permanent generation: a full collection during the
    run then walks only what the run made. Unfrozen, one took 30-70 ms here and came a few
    times a run, every node at its own moment: off the lockstep a chain's stall of that length
    (at x5 one of 60 ms is the watchdogs' limit). The run's numbers do not change."""
    gc.collect()
    gc.freeze()


def main(factory: Callable[[], Any], args: Sequence[str] | None = None) -> int:
    """Run one node until SIGINT/SIGTERM or until it is done; return its exit code.

    Never hangs: SIGUSR1 dumps every thread's Python stack to the log (the launcher sends it
    before it kills a node that did not stop), and a teardown (finish, destroy, shutdown)
    longer than the node's TEARDOWN_S dumps the stacks and exits with code 1.
    """
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    rclpy.init(args=list(args) if args is not None else sys.argv,
               signal_handler_options=SignalHandlerOptions.NO)
    stop: list[int] = []

    def on_signal(signum: int, _frame: Any) -> None:
        stop.append(signum)

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    node: Any = None
    executor: Any = None
    finished: int | None = None  # the exit code, once the node's work and report are done
    try:
        try:
            node = factory()
        except ValueError as exc:  # ParameterError, or a core rejecting its values
            print(f'{getattr(factory, "NAME", "tugdp node")}: {exc}', file=sys.stderr, flush=True)
            return 2
        executor = make_executor()
        executor.add_node(node)
        freeze_startup()
        while not stop and not node.done:
            executor.spin_once(timeout_sec=0.1)
        faulthandler.dump_traceback_later(node.TEARDOWN_S, exit=True)
        node.interrupted = bool(stop) and not node.done
        node.finish(executor)
        finished = int(node.exit_code)
        return finished
    finally:
        faulthandler.cancel_dump_traceback_later()  # finish is over: teardown() guards the rest
        limit = 10.0 if node is None else node.TEARDOWN_S
        if node is not None and node.interrupted:  # the run is being stopped: its report is written, end soon
            limit = min(limit, INTERRUPTED_TEARDOWN_S)
        teardown(executor, node, limit)
        if finished is not None and node.interrupted:
            # A run being stopped (a node died, Ctrl-C) ends without the interpreter's own exit:
            # everything is written, acknowledged and torn down, and that exit (the garbage
            # collector over every object, then Fast DDS's, 0.15 s idle, over 1.5 s seen with
            # twelve processes ending at once on 2 cores) only delays the launcher's.
            for stream in (sys.stdout, sys.stderr):
                with contextlib.suppress(OSError, ValueError):  # a full disk, a closed pipe: nothing to keep
                    stream.flush()
            os._exit(finished)


def arm_teardown_guard(limit_s: float) -> None:
    """The process ends within `limit_s` seconds (at least 0.1 s) from now, whatever holds
    the GIL: SIGALRM, whose faulthandler hook dumps every thread's stack to stderr and
    re-raises it (status TEARDOWN_HUNG). For the end of a process only: it stays armed."""
    faulthandler.register(signal.SIGALRM, all_threads=True, chain=True)
    signal.setitimer(signal.ITIMER_REAL, max(0.1, limit_s))


def teardown(executor: Any, node: Node | Sequence[Node] | None, limit_s: float) -> None:
    """End a process's rclpy: executor, then its node(s), then context, while all are alive;
    the process ends within `limit_s` seconds whatever happens.

    rclpy's teardown can deadlock holding the GIL (seen here about once in 200 process exits:
    Node.destroy_node spinning in the participant's deletion; once an EventsExecutor
    collected at interpreter exit, in EventHandler.__exit__). No Python code runs then, so the
    guard is the kernel's: SIGALRM, whose faulthandler hook dumps every thread's stack to
    stderr and re-raises it, ending the process with status TEARDOWN_HUNG. The alarm stays
    armed through interpreter exit: call this only at the end of a process's entry point.
    """
    arm_teardown_guard(limit_s)
    if executor is not None:
        executor.shutdown(timeout_sec=2.0)
    for n in [node] if isinstance(node, Node) else node or ():
        n.destroy_node()
    rclpy.try_shutdown()
