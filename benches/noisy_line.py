#!/usr/bin/env python3
"""A noisy serial line between two pseudo-terminals: an independent fault model for the flash benchmark.

    python3 benches/noisy_line.py DEVICE [--rate 0.05] [--mix 1,1,1] [--seed 0] [--baud 115200]

Opens DEVICE (a gripper's port, e.g. the emulator's pty, which is then run without faults of its own), makes a
new pseudo-terminal and prints its path as the first line on stdout: a client opens that one. Every byte each way
is forwarded, and each, with probability RATE, is damaged instead: dropped, one random bit flipped, or preceded
by a random inserted byte, chosen with the weights of --mix (drop,flip,insert). Each direction has its own random
stream (seeded), and the line carries bytes at the baud rate (a byte takes 10 bit times, as 8N1 on a UART) so a
burst arrives as a UART delivers it, not all at once.

It shares no code with dualcarry (standard library only): the project's own emulator has its own fault model
(``--faults``: drop, flip or a byte appended after, and replies held back), so a flash tuned against that one is
measured here against another. Runs until SIGTERM/SIGINT or until DEVICE closes.
"""

from __future__ import annotations

import argparse
import os
import random
import select
import signal
import sys
import termios
import time
import tty
from collections import deque


class Direction:
    """One direction of the line: the damage model, and the bytes in flight, each arriving one byte time after
    the one before it (or after it entered an idle line)."""

    def __init__(self, rate: float, weights: tuple[float, float, float], seed: int, byte_time: float):
        self.rate = rate
        self.weights = weights
        self.rng = random.Random(seed)
        self.byte_time = byte_time
        self.queue: deque[tuple[float, int]] = deque()  # (when it has arrived, byte)
        self.free_at = 0.0  # when the line has carried everything queued
        self.counts = {"bytes": 0, "drop": 0, "flip": 0, "insert": 0}

    def _send(self, byte: int, now: float) -> None:
        self.free_at = max(self.free_at, now) + self.byte_time
        self.queue.append((self.free_at, byte))

    def damage(self, data: bytes, now: float) -> None:
        rng = self.rng
        for byte in data:
            self.counts["bytes"] += 1
            if rng.random() >= self.rate:
                self._send(byte, now)
                continue
            kind = rng.choices(("drop", "flip", "insert"), self.weights)[0]
            self.counts[kind] += 1
            if kind == "flip":
                self._send(byte ^ (1 << rng.randrange(8)), now)
            elif kind == "insert":
                self._send(rng.randrange(256), now)
                self._send(byte, now)

    def due(self, now: float) -> bytes:
        """The bytes the line has finished carrying by ``now``."""
        out = bytearray()
        while self.queue and self.queue[0][0] <= now:
            out.append(self.queue.popleft()[1])
        return bytes(out)

    def next_due(self) -> float | None:
        return self.queue[0][0] if self.queue else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("device")
    ap.add_argument("--rate", type=float, default=0.05, help="probability that a byte is damaged")
    ap.add_argument("--mix", default="1,1,1", help="weights of drop, flip, insert")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--baud", type=float, default=115200.0)
    args = ap.parse_args()
    weights = tuple(float(w) for w in args.mix.split(","))
    if len(weights) != 3 or min(weights) < 0 or sum(weights) <= 0:
        sys.exit("--mix: three non-negative weights (drop,flip,insert)")

    device = os.open(args.device, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
    tty.setraw(device)
    master, slave = os.openpty()
    tty.setraw(slave)
    os.set_blocking(master, False)
    print(os.ttyname(slave), flush=True)

    byte_time = 10.0 / args.baud
    to_device = Direction(args.rate, weights, args.seed * 2 + 1, byte_time)
    to_client = Direction(args.rate, weights, args.seed * 2 + 2, byte_time)
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    while not stop:
        now = time.monotonic()
        dues = [d for d in (to_device.next_due(), to_client.next_due()) if d is not None]
        wait = max(0.0, min(dues) - now) if dues else 0.5
        try:
            ready, _, _ = select.select([device, master], [], [], wait)
        except InterruptedError:
            continue
        for fd, direction in ((master, to_device), (device, to_client)):
            if fd in ready:
                try:
                    data = os.read(fd, 4096)
                except BlockingIOError:
                    data = b""
                except OSError:
                    data = b""  # EIO: nobody holds the other side open at the moment
                    if fd == device:
                        stop.append(1)
                direction.damage(data, time.monotonic())
        now = time.monotonic()
        for fd, direction in ((device, to_device), (master, to_client)):
            out = direction.due(now)
            if out:
                try:
                    os.write(fd, out)
                except (BlockingIOError, OSError):
                    pass  # nobody reads: lost, as on a UART
    with_stats = {"to_device": to_device.counts, "to_client": to_client.counts}
    print(with_stats, file=sys.stderr, flush=True)
    termios.tcflush(device, termios.TCIOFLUSH)


if __name__ == "__main__":
    main()
