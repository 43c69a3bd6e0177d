#!/usr/bin/env python3
"""Flashing a random 1 KiB image into the emulated gripper over a real pty, through byte faults.

    python3 benches/gripper_flash_bench.py [--repeats 3] [--faults 0.05] [--timeout 0.5] [--retries 5]
                                           [--modes adaptive fixed-timeout] [--baseline-repeats N]
                                           [--line emulator|independent] [--mix 1,1,1]

Modes, all measured in the same run on the same seeds (seed i: the image and the emulator's faults):
- ``adaptive``: dualcarry today: the reply timeout from the measured round trips (rtt.py) and frames sized to
  the line's noise (flashing.ChunkSizer).
- ``fixed-timeout``: the same framing, every attempt waiting the whole --timeout (dualcarry before rtt.py).
- ``fixed-32``: adaptive timeout, but every frame 32 bytes (the framing's own baseline).

Lines (``--line``): ``emulator``, the project's emulator injects its own faults (``--faults``: a byte dropped,
bit-flipped or followed by a random one; replies held back); ``independent``, the emulator runs clean behind
``benches/noisy_line.py``, a separate program between two ptys with its own fault model (a byte dropped, flipped
or preceded by a random one, weighted by ``--mix`` drop,flip,insert) and UART pacing.

For each: the median seconds, the median frames sent, and in how many runs the EEPROM ended identical to the
image. --timeout and --retries default to the CLI's defaults. The machine's load is printed first: timings on a
shared machine are noisy, compare modes of the same run.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import random
import statistics
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

from dualcarry.gripper import Emulator, FlashFailed, Gripper, Image, flash
from dualcarry.gripper.device import DEFAULT_RETRIES, DEFAULT_TIMEOUT

MODES = {
    "adaptive": {"adaptive_timeout": True, "adaptive_frames": True},
    "fixed-timeout": {"adaptive_timeout": False, "adaptive_frames": True},
    "fixed-32": {"adaptive_timeout": True, "adaptive_frames": False},
}


LINE = Path(__file__).with_name("noisy_line.py")


@contextlib.contextmanager
def noisy_line(device: str, rate: float, mix: str, seed: int) -> Iterator[str]:
    """benches/noisy_line.py between ``device`` and a new pty; yields the new pty's path."""
    cmd = [sys.executable, str(LINE), device, "--rate", str(rate), "--mix", mix, "--seed", str(seed)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None
        yield proc.stdout.readline().strip()
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def one(
    faults: float, seed: int, timeout: float, retries: int, mode: str, line: str = "emulator", mix: str = "1,1,1"
) -> tuple[float, int, bool]:
    rng = random.Random(seed)
    image = bytes(rng.randrange(256) for _ in range(1024))
    how = MODES[mode]
    own_faults = faults if line == "emulator" else 0.0
    with contextlib.ExitStack() as stack:
        emu = stack.enter_context(Emulator("thesis", faults=own_faults, seed=seed))
        port = emu.port if line == "emulator" else stack.enter_context(noisy_line(emu.port, faults, mix, seed))
        with Gripper(port, timeout=timeout, retries=retries, adaptive_timeout=how["adaptive_timeout"]) as g:
            t0 = time.monotonic()
            try:
                # force: a random image leaves random thresholds; the link is what is measured here
                rep = flash(g, Image([(0, image)]), adaptive=how["adaptive_frames"], force=True)
            except FlashFailed as err:
                rep = err.report
            elapsed = time.monotonic() - t0
        differ = sum(a != b for a, b in zip(emu.eeprom, image))
        if not rep.ok or differ:
            state = "reported verified" if rep.ok else f"failed: {rep.error or rep.summary()}"
            print(f"seed {seed}: {state}; {differ} EEPROM bytes differ from the image", file=sys.stderr, flush=True)
        return elapsed, rep.attempts, rep.ok and not differ


def one_elsewhere(
    package: Path, faults: float, seed: int, timeout: float, retries: int, mode: str, line: str, mix: str
) -> tuple[float, int, bool]:
    """`one` with the dualcarry package found in ``package`` (another checkout, e.g. a worktree of main), in a
    process of its own: a peer measured in the same run."""
    args = [str(a) for a in (faults, seed, timeout, retries, mode, line, mix)]
    env = {**os.environ, "PYTHONPATH": str(package)}
    cmd = [sys.executable, __file__, "--one", *args]
    out = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
    elapsed, attempts, identical = json.loads(out.stdout.strip().splitlines()[-1])
    return float(elapsed), int(attempts), bool(identical)


def main() -> None:
    if len(sys.argv) == 9 and sys.argv[1] == "--one":
        f, seed, timeout, retries, mode, line, mix = sys.argv[2:]
        print(json.dumps(one(float(f), int(seed), float(timeout), int(retries), mode, line, mix)))
        return
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--baseline-repeats", type=int, default=None, help="Runs of the modes other than adaptive.")
    ap.add_argument("--timeout", type=float, default=DEFAULT_TIMEOUT)
    ap.add_argument("--retries", type=int, default=DEFAULT_RETRIES)
    ap.add_argument("--faults", type=float, nargs="+", default=[0.05])
    ap.add_argument("--modes", nargs="+", choices=sorted(MODES), default=["adaptive", "fixed-timeout"])
    ap.add_argument("--line", choices=("emulator", "independent"), default="emulator")
    ap.add_argument("--mix", default="1,1,1", help="independent line: weights of drop, flip, insert")
    ap.add_argument(
        "--against",
        type=Path,
        default=None,
        help="Also flash each seed with the dualcarry package in DIR (adaptive mode), alternating with this one.",
    )
    args = ap.parse_args()
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())} on {os.cpu_count()} cores")
    line = f"line {args.line}" + (f" (mix drop,flip,insert {args.mix})" if args.line == "independent" else "")
    print(f"timeout {args.timeout:g} s, retries {args.retries}, {line}")
    print(f"{'faults':>6} {'mode':>13} {'runs':>4} {'median s':>9} {'all s':>24} {'frames':>7} {'identical':>9}")

    def show(rate: float, mode: str, runs: list[tuple[float, int, bool]]) -> None:
        times = [r[0] for r in runs]
        print(
            f"{rate:6.2f} {mode:>13} {len(runs):4d} {statistics.median(times):9.1f} "
            f"{' '.join(f'{t:.1f}' for t in times):>24} {statistics.median(r[1] for r in runs):7.0f} "
            f"{sum(r[2] for r in runs):>5}/{len(runs)}",
            flush=True,
        )

    for rate in args.faults:
        if args.against is not None:
            here, there = [], []
            for seed in range(args.repeats):
                here.append(one(rate, seed, args.timeout, args.retries, "adaptive", args.line, args.mix))
                there.append(
                    one_elsewhere(args.against, rate, seed, args.timeout, args.retries, "adaptive", args.line, args.mix)
                )
            show(rate, "adaptive", here)
            show(rate, "against", there)
            ratio = statistics.median(t[0] for t in there) / statistics.median(h[0] for h in here)
            print(f"{'':6} against/this median time: {ratio:.2f}")
            continue
        for mode in args.modes:
            repeats = args.repeats if mode == "adaptive" or args.baseline_repeats is None else args.baseline_repeats
            runs = [one(rate, seed, args.timeout, args.retries, mode, args.line, args.mix) for seed in range(repeats)]
            show(rate, mode, runs)


if __name__ == "__main__":
    main()
