#!/usr/bin/env python3
"""Coverage-guided fuzzing of dualcarry's inputs with atheris (libFuzzer): the targets of `fuzz/targets.py`.

    python3 benches/fuzz.py TARGET [TARGET...] | all [--runs N] [--seed S] [--jobs N] [--keep-corpus DIR]
                                                       [--max-time S] [--no-instrument]
    python3 benches/fuzz.py --list

Each target runs in a process of its own, seeded with its committed corpus (`fuzz/corpus/TARGET/`, read only:
new inputs go to a temporary folder, or to --keep-corpus), with libFuzzer's mutation seed --seed (default 1, so a
run is repeatable). The property is checked on every input (fuzz/targets.py, docs/fuzzing.md); besides, an input
that takes over 1 s of CPU time is a hang (measured by the harness, so a loaded machine does not make one;
libFuzzer's own -timeout, 20 s of wall clock, stops one that never returns), and one that takes over 1 GiB of
resident memory above the target's footprint after its setup is stopped by libFuzzer (-rss_limit_mb). The address
space is capped 6 GiB above the footprint (RLIMIT_AS), so that a large allocation touched at once fails at once
rather than starving the machine until libFuzzer's once-a-second check sees it; memory reserved and never used
(a library reserving what a damaged 32-bit length field claims) is not memory used. A crash, hang or memory
blow-up leaves the input in `fuzz/artifacts/TARGET/` and fails the run (exit 1); put it in
`fuzz/regressions/TARGET/` with a test in `tests/test_fuzz_regressions.py` once it is fixed. One line per target:
inputs run, wall seconds, inputs per second, and the CPU time: in all, and an input's after the target's setup
(imports, instrumentation, the seeds once), with the inputs per CPU second that gives (what a loaded machine
does not change much, and what one core of a quiet one would run).

Needs the `fuzz` extra (atheris 3.0.0; CPython 3.11).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "fuzz"))

import targets as fuzz_targets  # noqa: E402

ARTIFACTS = ROOT / "fuzz" / "artifacts"
MEMORY_MARGIN_MB = 1024  # resident memory one input may take above the target's own footprint
ADDRESS_MARGIN_MB = 6 * 1024  # address space above the footprint (a safety net for the machine)
HANG_CPU_S = 1.0  # CPU seconds an input may take
WALL_TIMEOUT_S = 20  # libFuzzer's -timeout: an input that never returns


def _vm_kib(field: str) -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1])
    return 0


def child(name: str, libfuzzer_args: list[str]) -> None:
    """Runs inside the target's own process: instrument, set up, limit memory, fuzz (never returns)."""
    import atheris

    target = fuzz_targets.TARGETS[name]
    instrument = os.environ.get("DUALCARRY_FUZZ_INSTRUMENT", "1") == "1"
    hook = (
        atheris.instrument_imports(include=list(fuzz_targets.INSTRUMENTED)) if instrument else contextlib.nullcontext()
    )
    with hook:
        one = target.setup()
        # The seeds once, so that what the entry points import on first use is imported (and instrumented) here,
        # not timed in the first inputs; a seed that fails is found again by libFuzzer, which runs them first.
        for seed in sorted((fuzz_targets.CORPUS / name).glob("*")):
            try:
                one(seed.read_bytes())
            except Exception:  # noqa: BLE001 - reported when libFuzzer runs the seed
                pass

    def timed(data: bytes) -> None:
        start = time.process_time()
        one(data)
        used = time.process_time() - start
        if used > HANG_CPU_S:
            raise fuzz_targets.PropertyViolation(
                f"the input took {used:.2f} s of CPU time (over {HANG_CPU_S} s: a hang)"
            )

    # The setup's CPU time (imports, instrumentation, the seeds once), for the parent's line: what an input costs
    # is the rest over the inputs.
    print(f"dualcarry-fuzz setup CPU {time.process_time():.3f} s", flush=True)
    # Above the footprint after setup (interpreter, numpy, the core, rclpy...): a GiB of resident memory (libFuzzer
    # stops the input), 6 GiB of address space (MemoryError).
    rss_mb = _vm_kib("VmRSS") // 1024 + MEMORY_MARGIN_MB
    address_space = (_vm_kib("VmSize") + ADDRESS_MARGIN_MB * 1024) * 1024
    resource.setrlimit(resource.RLIMIT_AS, (address_space, address_space))
    args = [sys.argv[0], *libfuzzer_args, f"-rss_limit_mb={rss_mb}"]
    atheris.Setup(args, timed)
    atheris.Fuzz()


def run_target(
    name: str, runs: int, seed: int, keep: Path | None, max_time: int | None, instrument: bool = True
) -> tuple[bool, str]:
    target = fuzz_targets.TARGETS[name]
    corpus = fuzz_targets.CORPUS / name
    artifacts = ARTIFACTS / name
    artifacts.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f"fuzz-{name}-") as scratch:
        work = keep / name if keep is not None else Path(scratch)
        work.mkdir(parents=True, exist_ok=True)
        args = [
            f"-runs={runs}",
            f"-seed={seed}",
            f"-timeout={WALL_TIMEOUT_S}",
            f"-max_len={target.max_len}",
            f"-artifact_prefix={artifacts}/",
            "-print_final_stats=1",
            str(work),
        ]
        if max_time is not None:
            args.insert(0, f"-max_total_time={max_time}")
        if corpus.is_dir():
            args.append(str(corpus))
        started = time.monotonic()
        proc = subprocess.Popen(
            [sys.executable, __file__, "--child", name, *args],
            env={**os.environ, "DUALCARRY_FUZZ_INSTRUMENT": "1" if instrument else "0"},
            cwd=scratch,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            errors="replace",
        )
        assert proc.stdout is not None
        log = proc.stdout.read()
        proc.stdout.close()
        # The child's own CPU time (wait4): RUSAGE_CHILDREN would also count the other targets' children that
        # ended meanwhile (--jobs).
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        elapsed = time.monotonic() - started
    cpu = usage.ru_utime + usage.ru_stime
    done = re.search(r"stat::number_of_executed_units:\s*(\d+)", log)
    executed = int(done.group(1)) if done else 0
    setup = re.search(r"dualcarry-fuzz setup CPU ([0-9.]+) s", log)
    per_input = (cpu - (float(setup.group(1)) if setup else 0.0)) / max(executed, 1)
    line = (
        f"{name:16s} {executed:>9d} inputs {elapsed:8.1f} s {executed / max(elapsed, 1e-9):8.0f}/s"
        f"  CPU {cpu:7.1f} s, {1000 * per_input:.3f} ms an input after the setup "
        f"({1 / max(per_input, 1e-9):,.0f} inputs per CPU second)"
    )
    if proc.returncode != 0:
        found = re.findall(r"Test unit written to (\S+)", log)
        lines = [ln for ln in log.strip().splitlines() if not ln.startswith(("INFO: Instrumenting", "#"))]
        tail = "\n".join(lines[-60:])
        return False, f"{line}  FAILED (exit {proc.returncode}; input: {', '.join(found) or 'none'})\n{tail}"
    return True, line


def main() -> None:
    if len(sys.argv) > 2 and sys.argv[1] == "--child":
        child(sys.argv[2], sys.argv[3:])
        return
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("targets", nargs="*", help="target names, or all")
    ap.add_argument("--runs", type=int, default=10_000, help="inputs per target (the corpus's included)")
    ap.add_argument("--seed", type=int, default=1, help="libFuzzer's mutation seed")
    ap.add_argument("--keep-corpus", type=Path, default=None, help="keep the inputs found in DIR/TARGET/")
    ap.add_argument("--max-time", type=int, default=None, help="stop each target after S seconds")
    ap.add_argument(
        "--no-instrument",
        action="store_true",
        help="no coverage instrumentation (mutations guided by nothing: only to measure its cost)",
    )
    ap.add_argument("--jobs", type=int, default=1, help="targets fuzzed at the same time (one process each)")
    ap.add_argument("--list", action="store_true", help="list the targets")
    args = ap.parse_args()
    if args.list or not args.targets:
        for t in fuzz_targets.TARGETS.values():
            print(f"{t.name:16s} {t.doc}")
        return
    names = list(fuzz_targets.TARGETS) if args.targets == ["all"] else args.targets
    unknown = [n for n in names if n not in fuzz_targets.TARGETS]
    if unknown:
        sys.exit(f"unknown target(s) {', '.join(unknown)}; --list shows them")
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}; seed {args.seed}; {args.runs} runs each")
    started = time.monotonic()

    def one(name: str) -> tuple[bool, str]:
        return run_target(
            name, args.runs, args.seed, args.keep_corpus, args.max_time, instrument=not args.no_instrument
        )

    # Targets side by side (--jobs): each is a process of its own; their lines print as they finish.
    with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        results = []
        for passed, line in pool.map(one, names):
            print(line, flush=True)
            results.append(passed)
    print(f"total {time.monotonic() - started:.1f} s")
    sys.exit(0 if all(results) else 1)


if __name__ == "__main__":
    main()
