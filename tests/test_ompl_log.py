"""`dualcarry bench --ompl-log FILE` (issue #21 item 8): the log follows OMPL's benchmark log format
(doc/markdown/benchmark.md of the OMPL source, "The benchmark logfile format"), read here by a small reader
written from that grammar, and every field holds what the bench measured."""

from __future__ import annotations

import datetime
import math
import re
import socket
from pathlib import Path

import pytest
from conftest import MAPS, assert_one_line_error, run_cli

import dualcarry as dc
from dualcarry.planning import omplog
from dualcarry.planning.bench import run_bench
from dualcarry.planparams import make_params

TYPES = ("BOOLEAN", "INTEGER", "REAL")


class Reader:
    """The grammar's productions, one method each; any line that does not match raises ValueError."""

    def __init__(self, text: str) -> None:
        assert text.endswith("\n")
        self.lines = text[:-1].split("\n")
        self.i = 0

    def peek(self) -> str:
        return self.lines[self.i]

    def line(self) -> str:
        s = self.lines[self.i]
        self.i += 1
        return s

    def match(self, pattern: str) -> re.Match[str]:
        s = self.line()
        m = re.fullmatch(pattern, s)
        if m is None:
            raise ValueError(f"line {self.i}: {s!r} does not match {pattern!r}")
        return m

    def multi_line_string(self) -> str:
        self.match(r"<<<\|")
        out = []
        while self.peek() != "|>>>":
            out.append(self.line())
        self.line()
        return "\n".join(out)

    def prop(self) -> tuple[str, str]:
        m = self.match(r"(.+) (BOOLEAN|INTEGER|REAL)")
        return m.group(1), m.group(2)

    @staticmethod
    def data(s: str, kind: str) -> float | int | bool | None:
        """data ::= num | "inf" | "nan" | "" (typed by the property)."""
        if s == "":
            return None
        if kind == "BOOLEAN":
            assert s in ("0", "1"), s
            return s == "1"
        if kind == "INTEGER":
            assert re.fullmatch(r"-?\d+", s), s
            return int(s)
        return float(s)

    def read(self) -> dict:
        log: dict = {}
        m = self.match(r"(\S+) version (\S+)")
        log["library"], log["version"] = m.groups()
        log["experiment"] = self.match(r"Experiment (\S+)").group(1)
        log["exp_properties"] = {}
        if re.fullmatch(r"\d+ experiment properties", self.peek()):
            for _ in range(int(self.line().split()[0])):
                m = self.match(r"(\S+) (BOOLEAN|INTEGER|REAL) ?= ?(\S+)")
                log["exp_properties"][m.group(1)] = (m.group(2), float(m.group(3)))
        log["hostname"] = self.match(r"Running on (\S+)").group(1)
        log["date"] = self.match(r"Starting at (.+)").group(1)
        log["setup"] = self.multi_line_string()
        log["cpuinfo"] = self.multi_line_string() if self.peek() == "<<<|" else None
        log["seed"] = int(self.match(r"(\d+) is the random seed").group(1))
        log["time_limit"] = float(self.match(r"(\S+) seconds per run").group(1))
        log["memory_limit"] = float(self.match(r"(\S+) MB per run").group(1))
        m = re.fullmatch(r"(\d+) runs per planner", self.peek())
        log["runs_per_planner"] = int(self.line().split()[0]) if m else None
        log["total_time"] = float(self.match(r"(\S+) seconds spent to collect the data").group(1))
        if re.fullmatch(r"\S+ enum type", self.peek()):
            for _ in range(int(self.line().split()[0])):
                self.line()
        planners = int(self.match(r"(\d+) planners").group(1))
        log["planners"] = [self.planner() for _ in range(planners)]
        assert self.i == len(self.lines), "data after the last planner"
        return log

    def planner(self) -> dict:
        p: dict = {"name": self.line()}
        common = int(self.match(r"(\d+) common properties").group(1))
        p["common"] = dict(self.match(r"(.+?) = (.*)").groups() for _ in range(common))
        n = int(self.match(r"(\d+) properties for each run").group(1))
        p["properties"] = [self.prop() for _ in range(n)]
        runs = int(self.match(r"(\d+) runs").group(1))
        p["runs"] = []
        for _ in range(runs):
            s = self.line()
            assert s.endswith("; "), s
            fields = s[:-2].split("; ")
            assert len(fields) == n, (len(fields), n)
            p["runs"].append({name: self.data(v, kind) for (name, kind), v in zip(p["properties"], fields)})
        p["progress"] = None
        if self.peek() != ".":
            k = int(self.match(r"(\d+) ?progress properties for each run").group(1))
            props = [self.prop() for _ in range(k)]
            p["progress_properties"] = props
            assert int(self.match(r"(\d+) runs").group(1)) == runs
            p["progress"] = []
            for _ in range(runs):
                s = self.line()
                samples = []
                if s:
                    assert s.endswith(";"), s
                    for chunk in s[:-1].split(";"):
                        assert chunk.endswith(","), chunk
                        values = chunk[:-1].split(",")
                        assert len(values) == k
                        samples.append({name: self.data(v, kind) for (name, kind), v in zip(props, values)})
                p["progress"].append(samples)
        self.match(r"\.")
        return p


def read_log(path: Path) -> dict:
    return Reader(path.read_text()).read()


RUN_PROPERTIES = [
    ("time", "REAL"),
    ("solved", "BOOLEAN"),
    ("solution length", "REAL"),
    ("solution segments", "INTEGER"),
    ("graph states", "INTEGER"),
    ("best cost", "REAL"),
    ("seed", "INTEGER"),
    ("prepare time", "REAL"),
    ("first solution time", "REAL"),
    ("first cost", "REAL"),
    ("refine rounds", "INTEGER"),
    ("max deviation", "REAL"),
    ("first max deviation", "REAL"),
    ("mean deviation", "REAL"),
    ("integrated cost", "REAL"),
    ("cost per metre", "REAL"),
    ("path cost", "REAL"),
]
PROGRESS = [
    ("time", "REAL", "time"),
    ("best cost", "REAL", "objective"),
    ("max deviation", "REAL", "max_deviation"),
    ("integrated cost", "REAL", "integrated_cost"),
    ("solution length", "REAL", "length"),
]


@pytest.fixture(scope="module")
def bench_log(tmp_path_factory):
    """Three planners on one map, three seeds: RRT-Path and T-RRT-Path refining 4 rounds (deterministic, unlike a
    time limit), RRT held to 5 nodes so that every one of its runs fails."""
    out = tmp_path_factory.mktemp("ompl") / "bench.log"
    params = [
        make_params(algorithm="rrt-path", refine_rounds=4),
        make_params(algorithm="trrt-path", refine_rounds=4),
        make_params(algorithm="rrt", max_nodes=5),
    ]
    before = datetime.datetime.now(datetime.UTC).replace(microsecond=0)
    summary = run_bench([MAPS / "two-corners.yaml"], params, runs=3, jobs=1, first_seed=7, ompl_log=out)
    return out, params, summary, before


def test_the_log_reads_by_the_format_and_its_preamble_says_what_ran(bench_log):
    out, params, summary, before = bench_log
    assert summary["ompl_log"] == [str(out)]
    log = read_log(out)
    m = dc.load_map(MAPS / "two-corners.yaml")
    assert (log["library"], log["version"]) == ("dualcarry", dc.__version__)
    assert log["experiment"] == m.name == "two-corners"
    f = m.formation
    assert log["exp_properties"] == {k: ("REAL", getattr(f, k)) for k in omplog.EXPERIMENT_PROPERTIES}
    assert log["hostname"] == (socket.gethostname() or "unknown")
    started = datetime.datetime.strptime(log["date"], "%Y-%m-%d %H:%M:%S").replace(tzinfo=datetime.UTC)
    assert before <= started <= datetime.datetime.now(datetime.UTC)
    assert m.sha256 in log["setup"] and "seeds 7..9" in log["setup"]
    assert log["cpuinfo"] and "cores" in log["cpuinfo"]
    assert log["seed"] == 7 and log["runs_per_planner"] == 3
    assert math.isinf(log["time_limit"]) and math.isinf(log["memory_limit"])  # no time limit was set
    times = [r["time"] for p in log["planners"] for r in p["runs"]]
    assert log["total_time"] == pytest.approx(sum(times), rel=1e-12)
    assert [p["name"] for p in log["planners"]] == ["dualcarry_rrt-path", "dualcarry_trrt-path", "dualcarry_rrt"]
    for p, want in zip(log["planners"], params):
        expected = {k: ("None" if v is None else str(v)) for k, v in want.to_dict().items()}
        del expected["algorithm"], expected["seed"]
        assert p["common"] == expected


def test_every_run_holds_the_figures_its_plan_gives(bench_log):
    out, params, _, _ = bench_log
    log = read_log(out)
    m = dc.load_map(MAPS / "two-corners.yaml")
    for p, want in zip(log["planners"], params):
        assert p["properties"] == RUN_PROPERTIES
        assert p["progress_properties"] == [(n, t) for n, t, _ in PROGRESS]
        assert [r["seed"] for r in p["runs"]] == [7, 8, 9]
        for run, samples in zip(p["runs"], p["progress"]):
            again = dc.plan(m, want.replace(seed=run["seed"]))  # the planners are deterministic but for times
            st = again.stats
            assert run["solved"] is bool(again.success)
            assert run["graph states"] == st["tree_nodes"]
            assert run["refine rounds"] == st["refine_rounds"]
            assert run["time"] > 0 and 0 <= run["prepare time"] <= run["time"]
            if not again.success:
                assert want.algorithm.value == "rrt"
                for name, _ in RUN_PROPERTIES[2:]:
                    if name not in ("graph states", "seed", "prepare time", "refine rounds"):
                        assert run[name] is None, name  # written empty: a failed run has no path
                assert samples == []
                continue
            assert run["solution segments"] == st["path_nodes"] - 1
            for name, key in [
                ("solution length", "path_length"),
                ("best cost", "objective"),
                ("max deviation", "max_deviation"),
                ("mean deviation", "mean_deviation"),
                ("integrated cost", "integrated_cost"),
                ("cost per metre", "cost_per_metre"),
                ("path cost", "path_cost"),
            ]:
                assert run[name] == st[key], name  # 17 digits: the same double
            progress = st["best_cost_progress"]
            assert len(samples) == len(progress) >= 1
            for sample, point in zip(samples, progress):
                for name, _, key in PROGRESS[1:]:
                    assert sample[name] == point[key], name
            ts = [s["time"] for s in samples]
            assert ts == sorted(ts) and len(set(ts)) == len(ts)  # OMPL's progress table is keyed by time
            assert run["first solution time"] == ts[0]
            assert run["first cost"] == samples[0]["best cost"]
            assert run["first max deviation"] == samples[0]["max deviation"]
            assert samples[-1]["best cost"] == run["best cost"]
    assert all(not r["solved"] for r in log["planners"][2]["runs"])
    assert all(r["solved"] for p in log["planners"][:2] for r in p["runs"])


def test_several_maps_write_one_experiment_each(tmp_path):
    out = tmp_path / "logs" / "b.log"
    summary = run_bench(
        [MAPS / "without-obstacles.yaml", MAPS / "two-corners.yaml"], ["rrt-path"], runs=1, jobs=1, ompl_log=out
    )
    files = [tmp_path / "logs" / "b.without-obstacles.log", tmp_path / "logs" / "b.two-corners.log"]
    assert summary["ompl_log"] == [str(f) for f in files]
    assert [read_log(f)["experiment"] for f in files] == ["without-obstacles", "two-corners"]
    assert not out.exists()
    assert omplog.log_paths(tmp_path / "x", ["a", "b"]) == [tmp_path / "x.a.log", tmp_path / "x.b.log"]


def test_bench_command_writes_the_log_and_refuses_a_folder_first(tmp_path):
    out = tmp_path / "w.log"
    r = run_cli(
        "bench",
        MAPS / "without-obstacles.yaml",
        "-a",
        "rrt-path",
        "--runs",
        "2",
        "--time-limit",
        "0.05",
        "--ompl-log",
        out,
    )
    assert r.returncode == 0, r.stderr
    assert f"wrote {out}" in r.stdout
    log = read_log(out)
    assert log["time_limit"] == 0.05 and log["runs_per_planner"] == 2
    (run1, run2) = log["planners"][0]["runs"]
    assert run1["solved"] and run2["solved"] and run1["refine rounds"] >= 1
    r = run_cli("bench", MAPS / "without-obstacles.yaml", "-a", "rrt-path", "--runs", "1", "--ompl-log", tmp_path)
    assert_one_line_error(r, 2, str(tmp_path), "OMPL benchmark log", "it is a folder")


def test_data_are_written_as_the_grammar_allows():
    assert [omplog.value(v) for v in (True, False, 3, 0.1, None, math.inf, math.nan)] == [
        "1",
        "0",
        "3",
        "0.1",
        "",
        "inf",
        "nan",
    ]
    assert float(omplog.value(1 / 3)) == 1 / 3
