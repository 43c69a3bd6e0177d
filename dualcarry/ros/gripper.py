"""`dualcarry ros gripper`: the driver node of one UAV's gripper board, over the real serial protocol.

Interface (namespace `/<uav>`, node `gripper`; docs/ros.md):

- `/<uav>/gripper/status` (std_msgs/msg/String): one message per status sample of the board (10 Hz), the SPEC §5
  JSON form `{"gripper_on", "gripping_object", "hall1", "hall2"}` plus `magnet1`, `magnet2` and `stamp` (s).
  No gripper message package exists as a wheel (mrs_msgs cannot be built without the rosidl toolchain), and
  JSON on String is the form SPEC §5 already names.
- `/<uav>/gripper/set_power` (std_srvs/srv/SetBool): true on, false off; answered once the board confirms
  the new state (`success`), or with the reason it could not (`message`).
- Parameters `thresholds.on`, `thresholds.off`, `thresholds.relative` (integers): the thresholds in force on
  the board, read from it on every (re)connection; setting them writes them to the board (SPEC §4 0x05,
  confirmed) and is refused, with the reason, when invalid (`on < off`, u16) or when the board does not
  confirm. Set all three at once with `set_parameters_atomically` when moving them past each other.

One thread owns the serial link (`dualcarry.gripper.Gripper`, which is not thread-safe): it reads the status
stream in reads of `REQUEST_LATENCY` (20 ms) and runs the service and parameter requests between them. When the
port vanishes or the board stays silent for `silence` seconds, the link is closed and the port path is opened
again every `reconnect_period` until a board answers; the node itself keeps running and resumes publishing.
"""

from __future__ import annotations

import json
import queue
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass
from typing import Any, TypeVar

from ..errors import DualcarryError, InputError
from ..gripper import device as dev
from ..gripper import hostconfig
from ..gripper.protocol import Thresholds
from . import runtime

T = TypeVar("T")
THRESHOLD_NAMES = ("on", "off", "relative")
REQUEST_LATENCY = 0.02  # s: the longest a service or parameter request waits for the link thread to take it


@dataclass(frozen=True)
class GripperNodeOptions:
    port: str
    uav: str
    dialect: str = "thesis"
    baud: int = dev.DEFAULT_BAUD
    timeout: float = dev.DEFAULT_TIMEOUT
    retries: int = dev.DEFAULT_RETRIES
    reconnect_period: float = 0.5  # s between attempts to open the port again
    silence: float = 1.0  # s without a status sample after which the link is taken as lost

    def __post_init__(self) -> None:
        runtime.namespace(self.uav)
        if not self.reconnect_period > 0 or not self.silence > 0:
            raise InputError("reconnect period and silence must be positive")

    @property
    def request_wait(self) -> float:
        """How long a service or parameter request waits for the board, retries included."""
        return self.timeout * (self.retries + 1) + 1.0


def status_json(sample: dev.Sample, stamp: float) -> str:
    """The status message: SPEC §5's JSON form, with which magnet sees the object and the time."""
    return json.dumps({**sample.record(), "magnet1": sample.magnet1, "magnet2": sample.magnet2, "stamp": stamp})


class Driver:
    """The serial link's thread: status samples out through ``publish``, requests in through ``call``."""

    def __init__(
        self,
        options: GripperNodeOptions,
        publish: Callable[[dev.Sample], None],
        on_connect: Callable[[Thresholds | None], None],
        log: Any,
    ):
        self.options = options
        self.publish = publish
        self.on_connect = on_connect
        self.log = log
        self.gripper: dev.Gripper | None = None
        self.requests: queue.Queue[tuple[Callable[[dev.Gripper], Any], Future[Any]]] = queue.Queue()
        self.stop = threading.Event()
        self.connections = 0
        self.syncing = False
        self._thread: threading.Thread | None = None

    def connect(self) -> None:
        """Open the port and read the thresholds; raises InputError/DeviceError when it cannot."""
        opt = self.options
        thresholds = baseline = None
        if opt.dialect == "mrs":
            thresholds, baseline = hostconfig.thresholds(), hostconfig.baseline(opt.port)
        gripper = dev.Gripper(
            opt.port,
            baud=opt.baud,
            dialect=opt.dialect,
            timeout=opt.timeout,
            retries=opt.retries,
            thresholds=thresholds,
            baseline=baseline,
        )
        try:
            current = gripper.get_thresholds() if opt.dialect == "thesis" else thresholds
        except BaseException:
            gripper.close()
            raise
        self.gripper = gripper
        self.connections += 1
        self.syncing = True  # the parameters take the board's values: nothing to write back
        try:
            self.on_connect(current)
        finally:
            self.syncing = False

    def start(self) -> None:
        self._thread = threading.Thread(target=self._run, name="gripper-link", daemon=True)
        self._thread.start()

    def join(self) -> None:
        self.stop.set()
        if self._thread is not None:
            self._thread.join(self.options.request_wait + 1.0)
        self._drop()

    def call(self, work: Callable[[dev.Gripper], T]) -> T:
        """Run ``work(gripper)`` on the link's thread and return its result (its exception is raised here)."""
        if self.gripper is None:
            raise dev.DeviceError(f"the gripper on {self.options.port} is not connected")
        done: Future[T] = Future()
        self.requests.put((work, done))
        try:
            return done.result(timeout=self.options.request_wait)
        except TimeoutError:
            done.cancel()  # not run later if it has not started
            raise

    def _drop(self) -> None:
        if self.gripper is not None:
            self.gripper.close()
            self.gripper = None
        while not self.requests.empty():
            _, done = self.requests.get_nowait()
            done.set_exception(dev.DeviceError(f"the gripper on {self.options.port} is not connected"))

    def _run(self) -> None:
        last_sample = time.monotonic()
        while not self.stop.is_set():
            if self.gripper is None:
                if self._reconnect():
                    last_sample = time.monotonic()
                continue
            try:
                self._serve_requests()
                # Short reads of the stream, so that a request waits at most this long for the link thread.
                for sample in self.gripper.samples(duration=REQUEST_LATENCY):
                    last_sample = time.monotonic()
                    self.publish(sample)
                if time.monotonic() - last_sample > self.options.silence:
                    raise dev.DeviceError(f"no status from {self.options.port} for {self.options.silence:g} s")
            except DualcarryError as err:
                self.log.warning(f"gripper link lost: {err}; reopening {self.options.port} until it answers")
                self._drop()

    def _serve_requests(self) -> None:
        while self.gripper is not None:
            try:
                work, done = self.requests.get_nowait()
            except queue.Empty:
                return
            if not done.set_running_or_notify_cancel():
                continue
            try:
                done.set_result(work(self.gripper))
            except dev.PortGone as err:
                done.set_exception(err)
                raise
            except Exception as err:  # the request's own failure (refused, no answer): its caller reports it
                done.set_exception(err)

    def _reconnect(self) -> bool:
        if self.stop.wait(self.options.reconnect_period):
            return False
        try:
            self.connect()
        except DualcarryError:
            return False  # not there yet (or not answering): try again after the period
        self.log.info(f"gripper on {self.options.port} connected again (connection {self.connections})")
        return True


class GripperNode:
    """The node's ROS side on ``node``: the status publisher, the threshold parameters and the power service, and
    the callbacks rclpy calls for them (`on_parameters`, `set_power`), which hand the work to ``driver``."""

    def __init__(self, node: Any, options: GripperNodeOptions, driver_factory: Callable[..., Driver] = Driver):
        from rcl_interfaces.msg import IntegerRange, ParameterDescriptor
        from rclpy.parameter import Parameter
        from std_msgs.msg import String
        from std_srvs.srv import SetBool

        self.node = node
        self.options = options
        self.log = node.get_logger()
        self.status_pub = node.create_publisher(String, "gripper/status", 10)
        u16 = ParameterDescriptor(integer_range=[IntegerRange(from_value=0, to_value=0xFFFF, step=1)])
        for name in THRESHOLD_NAMES:
            node.declare_parameter(f"thresholds.{name}", Parameter.Type.INTEGER, u16)
        self.driver = driver_factory(options, self.publish, self.on_connect, self.log)
        node.add_on_set_parameters_callback(self.on_parameters)
        node.create_service(SetBool, "gripper/set_power", self.set_power)

    def publish(self, sample: dev.Sample) -> None:
        from std_msgs.msg import String

        stamp = self.node.get_clock().now().nanoseconds / 1e9
        self.status_pub.publish(String(data=status_json(sample, stamp)))

    def on_connect(self, thresholds: Thresholds | None) -> None:
        from rclpy.parameter import Parameter

        if thresholds is not None:
            self.node.set_parameters(
                [Parameter(f"thresholds.{n}", Parameter.Type.INTEGER, getattr(thresholds, n)) for n in THRESHOLD_NAMES]
            )

    def on_parameters(self, params: list[Any]) -> Any:
        """A change of the threshold parameters: validated, written to the board and confirmed, or refused."""
        from rcl_interfaces.msg import SetParametersResult

        changes = {p.name.removeprefix("thresholds."): p.value for p in params if p.name.startswith("thresholds.")}
        if not changes or self.driver.syncing:
            return SetParametersResult(successful=True)  # the board's own values being mirrored
        current = {n: self.node.get_parameter(f"thresholds.{n}").value for n in THRESHOLD_NAMES}
        try:
            wanted = Thresholds(**{**current, **changes})
            dev.validate_thresholds(wanted)
            confirmed = self.driver.call(lambda g: g.set_thresholds(wanted))
        except (DualcarryError, TimeoutError) as err:
            shown = {**current, **changes}
            self.log.warning(f"thresholds {shown} refused: {err}")
            return SetParametersResult(successful=False, reason=str(err) or "no answer in time")
        if self.options.dialect == "mrs":
            hostconfig.store(thresholds=confirmed)
        self.log.info(f"thresholds set on the gripper: {confirmed.as_dict()}")
        return SetParametersResult(successful=True)

    def set_power(self, request: Any, response: Any) -> Any:
        """The SetBool service: true on, false off, answered once the board confirms (or with the reason)."""
        want = bool(request.data)
        try:
            status = self.driver.call(lambda g: g.set_power(want))
        except (DualcarryError, TimeoutError) as err:
            response.success, response.message = False, str(err) or "no answer in time"
            self.log.warning(f"switching {'on' if want else 'off'} failed: {response.message}")
            return response
        gripper = self.driver.gripper
        if self.options.dialect == "mrs" and want and gripper is not None and gripper.baseline:
            hostconfig.store(self.options.port, baseline=gripper.baseline)
        response.success, response.message = True, json.dumps(status.as_dict())
        return response


def run(options: GripperNodeOptions) -> None:
    """Run the node until SIGINT/SIGTERM (then KeyboardInterrupt or Terminated: exit 130 / 143). The board
    must answer at the start (InputError/DeviceError otherwise); later losses are reconnected."""
    with runtime.session() as sess:
        node = sess.node("gripper", namespace=runtime.namespace(options.uav))
        ros = GripperNode(node, options)
        ros.driver.connect()
        ros.log.info(f"gripper on {options.port} connected; status on {runtime.namespace(options.uav)}/gripper/status")
        ros.driver.start()
        try:
            sess.spin()
        finally:
            ros.driver.join()
