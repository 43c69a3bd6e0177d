"""How damaged the line is: the per-byte damage rate of what the gripper sends, measured on the recent traffic.

The gripper sends its status ten times a second whether asked or not, so the host always has bytes to judge the
line by. The decoder counts the bytes of the frames it accepts and the bytes it drops (garbage, frames torn or
failing their checksum). A damaged frame loses about all of its bytes, so over a window of traffic the share of
frames damaged is f = dropped / (accepted + dropped), and with frames of mean length ℓ the per-byte rate is
r = 1 − (1 − f)^(1/ℓ). An exchange of L bytes on the wire (a request and its reply) then fails with probability
1 − (1 − r)^L.

What it is for: telling a reply that is *lost* from one that is *late*. On a clean line a request that meets
silence most likely met a gripper slower than the timeout, so the timeout backs off (rtt.py); on a line this noisy
the same silence is most likely a frame damaged on the way, and backing off would only make every loss cost more
(at 5 % byte damage four attempts in five fail, and each would double the wait).
"""

from __future__ import annotations

from collections import deque

#: Bytes of traffic the estimate is made over (about 15 s of the 10 Hz status alone; less when replies flow).
WINDOW = 2000
#: Fewer bytes than this and there is no estimate yet (the line counts as clean).
MIN_BYTES = 150
#: A silent timeout is taken as a loss, not slowness, when an exchange that long fails at least this often.
LOSS_LIKELY = 0.5


class LineQuality:
    """The decoder's counts, noted after each read; `byte_error_rate` over the last `WINDOW` bytes."""

    def __init__(self, window: int = WINDOW):
        self.window = window
        self._parts: deque[tuple[int, int, int]] = deque()  # (accepted bytes, dropped bytes, frames) per read
        self._totals = [0, 0, 0]
        self._last = (0, 0, 0)

    def note(self, accepted: int, dropped: int, frames: int) -> None:
        """The decoder's running counters (``accepted``, ``discarded``, ``frames``) after a read."""
        part = (accepted - self._last[0], dropped - self._last[1], frames - self._last[2])
        self._last = (accepted, dropped, frames)
        if part == (0, 0, 0):
            return
        self._parts.append(part)
        for i in range(3):
            self._totals[i] += part[i]
        while len(self._parts) > 1 and self._totals[0] + self._totals[1] - sum(self._parts[0][:2]) >= self.window:
            old = self._parts.popleft()
            for i in range(3):
                self._totals[i] -= old[i]

    def byte_error_rate(self) -> float | None:
        """The estimated probability that a byte arrives damaged (None: too little traffic to tell)."""
        accepted, dropped, frames = self._totals
        if accepted + dropped < MIN_BYTES:
            return None
        if frames == 0:
            return 1.0  # bytes but never a whole frame: nothing gets through
        damaged = dropped / (accepted + dropped)
        length = accepted / frames
        return float(1.0 - (1.0 - damaged) ** (1.0 / length))

    def loss_probability(self, exposure: int) -> float:
        """How often an exchange of ``exposure`` bytes on the wire fails (0 when unknown)."""
        r = self.byte_error_rate()
        return 0.0 if r is None else float(1.0 - (1.0 - r) ** exposure)

    def silence_is_loss(self, exposure: int) -> bool:
        """Whether a request of that exposure that met silence was most likely lost rather than answered late."""
        return self.loss_probability(exposure) >= LOSS_LIKELY
