"""The two gripper boards in the loop: each the project's emulated firmware (`dualcarry.gripper.Emulator`) on its
own pseudo-terminal, on the simulation's clock, driven through the real protocol by the real client
(`dualcarry.gripper.Gripper`). The simulator tells each board whether the object touches its magnets; the board's
Hall readings follow, and the mission sees only what the client decodes from the serial stream."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ..errors import JobFailed
from ..gripper import protocol as p
from ..gripper.device import DeviceError, Gripper
from ..gripper.emulator import Emulator

#: Seconds (wall time) the client waits for a status the board has just sent.
STATUS_WAIT = 2.0


@dataclass(frozen=True)
class GripperReport:
    """One status as the client decoded it."""

    gripper_on: bool
    holding: bool
    hall1: int
    hall2: int


class SimulatedGripper:
    """One UAV's gripper. ``fault`` "never-attach": its magnets never register the object (the contact input is
    ignored), so it never reports attached."""

    def __init__(self, name: str, clock: Callable[[], float], seed: int, fault: str | None = None) -> None:
        self.name = name
        self.fault = fault
        self.board = Emulator(clock=clock, seed=seed)
        self.board.start()
        try:
            self.client = Gripper(self.board.port or "", timeout=0.5, retries=3)
        except Exception:
            self.board.stop()
            raise
        self.report = GripperReport(False, False, 0, 0)
        self._contact = False

    @property
    def attached_physically(self) -> bool:
        """Whether the magnets really hold the object (the simulated physics, not the feedback)."""
        return self.board.gripper_on and self._contact

    def set_contact(self, touching: bool) -> None:
        """The object touches (or stops touching) both magnets."""
        touching = touching and self.fault != "never-attach"
        if touching != self._contact or touching != any(self.board.object):
            self._contact = touching
            self.board.set_object(touching, touching)

    def switch(self, on: bool) -> None:
        """Magnets on or off through the protocol (confirmed by the board's attached state)."""
        try:
            self.client.switch(on)
        except DeviceError as err:
            raise JobFailed(f"{self.name} gripper: {err}") from None
        if not on:
            self._contact = False  # the magnets let go; the board drops the object itself

    def set_joint(self, locked: bool) -> None:
        """Locks or frees the joint through the protocol (0x04, confirmed by the board's attached state; its status
        goes out on the simulation's clock, so no status is waited for)."""
        try:
            self.client.lock_joint(locked)
        except DeviceError as err:
            raise JobFailed(f"{self.name} gripper: {err}") from None

    @property
    def joint_locked(self) -> bool:
        """The joint as the board's servo holds it (the physics follows it)."""
        return bool(self.board.joint_locked)

    def send(self) -> bool:
        """Lets the board send its status if a period of the simulation's clock has passed (then `receive` it)."""
        return self.board.tick()

    def receive(self) -> GripperReport:
        """Reads the status the board has just sent (waiting for it to cross the pty) and returns the report."""
        try:
            self.client.wait_for(lambda m: m if isinstance(m, p.HallValues) else None, "Hall values", STATUS_WAIT)
        except DeviceError as err:
            raise JobFailed(f"{self.name} gripper: {err}") from None
        a, h = self.client.attached, self.client.hall
        assert a is not None and h is not None
        self.report = GripperReport(a.gripper_on, a.holding, h.hall1, h.hall2)
        return self.report

    def close(self) -> None:
        self.client.close()
        self.board.stop()
