"""What every dualcarry node shares: its own rclpy context, SIGINT/SIGTERM handling, the spin loop.

rclpy's own signal handlers are not installed (they would shut the context down under the node's feet), and
the CLI's `SignalGuard` (which raises at once) is replaced for the session's life: SIGINT and SIGTERM set
`Session.signal`, the spin loop returns, the command finishes what it holds
(a recording is closed, a setpoint held) and leaving the session raises KeyboardInterrupt (SIGINT: the CLI
reports "interrupted", exit 130, SPEC §2) or `Terminated` (SIGTERM: exit 143, as the gripper commands and a
shell report it). A second signal while finishing interrupts at once.
"""

from __future__ import annotations

import contextlib
import math
import re
import signal
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from types import FrameType
from typing import Any

from ..errors import InputError
from ..signals import exception_for
from . import require_ros

SPIN_STEP = 0.05  # s: the longest a signal waits before the spin loop sees it
REFUSAL_LOG_PERIOD = 1.0  # s: refusals of one kind are logged at most this often
_UAV_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


def check_duration(duration: float | None) -> None:
    """A node's run length: None (until SIGINT/SIGTERM) or a positive number of seconds; InputError otherwise."""
    if duration is not None and not duration > 0:
        raise InputError(f"duration {duration} s: must be positive")


def namespace(uav: str) -> str:
    """The namespace of a UAV's nodes and topics ("uav1" -> "/uav1"); InputError for a name ROS refuses."""
    if not _UAV_NAME.match(uav):
        raise InputError(f"UAV name {uav!r}: letters, digits and _, starting with a letter (e.g. uav1)")
    return "/" + uav


@dataclass
class Session:
    """One rclpy context with its executor. ``signal`` is the first SIGINT/SIGTERM received (None: none)."""

    context: Any
    executor: Any
    nodes: list[Any] = field(default_factory=list)
    signal: int | None = None

    def node(self, name: str, namespace: str | None = None, **kwargs: Any) -> Any:
        """A node in this session's context, added to its executor."""
        import rclpy

        node = rclpy.create_node(name, namespace=namespace, context=self.context, **kwargs)
        self.executor.add_node(node)
        self.nodes.append(node)
        return node

    def spin(self, until: Callable[[], bool] = lambda: False, duration: float | None = None) -> None:
        """Run callbacks until ``until()`` is true, ``duration`` seconds passed, or a signal came."""
        end = None if duration is None else time.monotonic() + duration
        while self.signal is None and not until():
            if end is not None and time.monotonic() >= end:
                return
            step = SPIN_STEP if end is None else max(0.0, min(SPIN_STEP, end - time.monotonic()))
            self.executor.spin_once(timeout_sec=step)

    @property
    def interrupted(self) -> bool:
        return self.signal is not None


@contextlib.contextmanager
def session(threads: int = 1, interrupt: bool = True) -> Iterator[Session]:
    """An initialised rclpy context (ROS_DOMAIN_ID and ROS_AUTOMATIC_DISCOVERY_RANGE from the environment)
    with a single- or multi-threaded executor; shut down on exit, then KeyboardInterrupt if a signal came
    (unless ``interrupt`` is False: the caller looks at ``Session.signal`` itself)."""
    require_ros()
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import MultiThreadedExecutor, SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    context = Context()
    rclpy.init(args=[], context=context, signal_handler_options=SignalHandlerOptions.NO)
    executor = (
        SingleThreadedExecutor(context=context)
        if threads == 1
        else MultiThreadedExecutor(num_threads=threads, context=context)
    )
    sess = Session(context, executor)

    def on_signal(signum: int, frame: FrameType | None) -> None:
        if sess.signal is not None:
            raise exception_for(signum)  # a second signal while finishing: stop now
        sess.signal = signum

    previous = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield sess
    finally:
        for node in sess.nodes:
            with contextlib.suppress(Exception):
                executor.remove_node(node)
                node.destroy_node()
        executor.shutdown(timeout_sec=1.0)
        context.try_shutdown()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    if interrupt and sess.signal is not None:
        raise exception_for(sess.signal)


class Refusals:
    """Logs a refusal with its reason, each distinct reason at most every `REFUSAL_LOG_PERIOD` seconds."""

    def __init__(self, node: Any):
        self.node = node
        self.last: dict[str, float] = {}

    def log(self, text: str) -> None:
        key = text.split(":")[0] + text[-30:]
        now = time.monotonic()
        if now - self.last.get(key, -math.inf) >= REFUSAL_LOG_PERIOD:
            self.last[key] = now
            self.node.get_logger().warning(text)
