"""How long to wait for the gripper's reply: TCP's retransmission timer (RFC 6298) on the measured round trips.

For each kind of request (its code: an EEPROM write takes the AVR ~3.4 ms a byte, a read next to nothing)
a smoothed round-trip time SRTT and its mean deviation RTTVAR are kept; the first sample R sets SRTT = R,
RTTVAR = R/2, each later one RTTVAR ← ¾·RTTVAR + ¼·|SRTT − R|, SRTT ← ⅞·SRTT + ⅛·R, and the reply timeout is
RTO = SRTT + max(G, 4·RTTVAR), clamped to [``minimum``, ``maximum``]. Before the first sample RTO is ``maximum``
(the CLI's --timeout: the initial and the largest wait). A request that times out doubles RTO (backoff, up to
``maximum``); the backed-off value stays in force for that kind until a new sample recomputes RTO from SRTT and
RTTVAR (Karn and Partridge's algorithm), or until a request sent again is answered within the un-backed-off RTO
of its last copy (see ``answered_resent``).

Karn's rule: a reply to a request that was sent more than once is ambiguous (it may answer an earlier copy),
so it gives no sample. The client tells which those are; see ``Gripper.request``.

Why the one departure from TCP: on a noisy serial line most failed attempts are frames lost to damage, not a
gripper slower than the estimate. With Karn and Partridge's rule alone every loss doubles RTO for the requests
that follow until one gets through on its first copy; at 5 % byte damage (an attempt of a 10-byte frame fails
about 4 times in 5) RTO then sits at its maximum most of the time, which is the fixed timeout again. A backed-off
copy that is answered within the normal RTO shows the gripper is not slow, so it ends the backoff; a gripper
that really became slower answers later than that and keeps it, until its new round trip is measured.
"""

from __future__ import annotations

from dataclasses import dataclass, field

ALPHA = 1 / 8  # RFC 6298's gains
BETA = 1 / 4
K = 4
MIN_RTO = 0.01  # s: the clamp below; on a 115200-baud UART a short frame each way alone takes ~1 ms
GRANULARITY = 0.005  # s: G, what the variance term never goes below (the host's scheduling jitter)


@dataclass
class _Estimate:
    srtt: float | None = None
    rttvar: float = 0.0
    base: float = 0.0  # RTO from SRTT and RTTVAR
    rto: float = 0.0  # in force: base, or base backed off


@dataclass
class ReplyTimer:
    """The reply timeout per request kind. ``adaptive=False`` always answers ``maximum`` (the fixed timeout
    dualcarry used before; the benchmark's baseline)."""

    maximum: float
    minimum: float = MIN_RTO
    granularity: float = GRANULARITY
    adaptive: bool = True
    _kinds: dict[object, _Estimate] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        if not self.maximum > 0:
            raise ValueError("the reply timeout must be positive")
        self.minimum = min(self.minimum, self.maximum)

    def _get(self, kind: object) -> _Estimate:
        est = self._kinds.get(kind)
        if est is None:
            est = self._kinds[kind] = _Estimate(base=self.maximum, rto=self.maximum)
        return est

    def timeout(self, kind: object, lossy: bool = False) -> float:
        """Seconds to wait for the reply to a request of ``kind``. ``lossy``: the line loses most frames of this
        size (line.py), so waiting is only worth the round trips that come in normal time: SRTT + max(G, RTTVAR)
        instead of RFC 6298's SRTT + max(G, 4·RTTVAR), without backoff. A reply later than that is not lost: it
        still confirms its request while a copy sent again waits (every request is idempotent)."""
        if not self.adaptive:
            return self.maximum
        est = self._get(kind)
        if lossy and est.srtt is not None:
            return self._clamp(est.srtt + max(self.granularity, est.rttvar))
        return est.rto

    def srtt(self, kind: object) -> float | None:
        return self._get(kind).srtt

    def measured(self, kind: object, rtt: float) -> None:
        """A reply to a request sent once came ``rtt`` seconds after it."""
        est = self._get(kind)
        if est.srtt is None:
            est.srtt, est.rttvar = rtt, rtt / 2
        else:
            est.rttvar = (1 - BETA) * est.rttvar + BETA * abs(est.srtt - rtt)
            est.srtt = (1 - ALPHA) * est.srtt + ALPHA * rtt
        est.base = est.rto = self._clamp(est.srtt + max(self.granularity, K * est.rttvar))

    def timed_out(self, kind: object) -> None:
        """No reply within ``timeout(kind)``: back off."""
        est = self._get(kind)
        est.rto = self._clamp(2 * est.rto)

    def answered_resent(self, kind: object, since_last_copy: float) -> None:
        """A request sent more than once was answered ``since_last_copy`` seconds after its last copy (no
        sample: Karn's rule). Within the un-backed-off RTO the last copy was most likely answered in normal
        time and the earlier ones lost (a noisy line, not a slow gripper): the backoff ends. Later, the answer
        may be a slow reply to an earlier copy: the backoff stays until a request sent once is answered."""
        est = self._get(kind)
        if since_last_copy <= est.base:
            est.rto = est.base

    def _clamp(self, rto: float) -> float:
        return min(self.maximum, max(self.minimum, rto))
