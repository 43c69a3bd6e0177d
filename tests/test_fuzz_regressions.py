"""Inputs the fuzzers found breaking the property (issue #23, item 2), each committed in fuzz/regressions/TARGET/ and
run through its target again (fuzz/targets.py): a result, or a one-line error of dualcarry's own (`InputError`,
`JobFailed`), never another exception, a panic or an error message of several lines. The seed corpora
(fuzz/corpus/TARGET/) pass the same check. The fuzzing itself: `benches/fuzz.py` (10^4 inputs a target in
scripts/test)."""

from __future__ import annotations

import sys

import pytest
from conftest import ROOT, assert_one_line_error, run_cli
from ros_helpers import require_rclpy

sys.path.insert(0, str(ROOT / "fuzz"))
import targets  # noqa: E402

ROS_TARGETS = {"ros_sync", "ros_gripper"}


def _cases(folder):
    return [
        pytest.param(name, path, id=f"{name}/{path.name}")
        for name in sorted(targets.TARGETS)
        for path in sorted((folder / name).glob("*"))
    ]


@pytest.fixture(scope="module")
def target_input():
    """The one-input function of a target, set up once per module."""
    made = {}

    def get(name):
        if name in ROS_TARGETS:
            require_rclpy()  # skips when the ROS 2 extra is missing
        if name not in made:
            made[name] = targets.TARGETS[name].setup()
        return made[name]

    return get


@pytest.mark.parametrize("name, path", _cases(targets.REGRESSIONS))
def test_found_input_keeps_the_property(name, path, target_input):
    target_input(name)(path.read_bytes())


@pytest.mark.parametrize("name, path", _cases(targets.CORPUS))
def test_seed_input_keeps_the_property(name, path, target_input):
    target_input(name)(path.read_bytes())


def test_the_gripper_target_leaves_the_clients_clock_real(target_input):
    """The gripper_frames target runs the client on a virtual clock during an input only: a real device used later
    in the same process (pytest's workers run these targets) needs time that moves."""
    import time

    from dualcarry.gripper import device, flashing

    one = target_input("gripper_frames")
    for path in sorted((targets.CORPUS / "gripper_frames").iterdir()):
        one(path.read_bytes())
        assert device.time is time and flashing.time is time, path.name


def test_every_target_has_seeds():
    assert {p.name for p in targets.CORPUS.iterdir()} == set(targets.TARGETS)


def test_the_property_refuses_other_errors_and_messages_of_several_lines():
    from dualcarry.errors import InputError

    with targets.allowed():
        raise InputError("one line")
    with pytest.raises(targets.PropertyViolation), targets.allowed():
        raise InputError("two\nlines")
    with pytest.raises(KeyError), targets.allowed():
        raise KeyError("not ours")


# The crashes found, as a user meets them (each also in fuzz/regressions/).


def test_yaml_with_a_control_character_is_one_line(tmp_path):
    """PyYAML's reader error has a second line ("in <unicode string>, position 9"): the sweep and parameter files
    printed both."""
    sweep = tmp_path / "sweep.yaml"
    sweep.write_bytes((targets.REGRESSIONS / "sweep_file" / "control-character").read_bytes())
    assert_one_line_error(run_cli("sweep", sweep, "-o", tmp_path / "r.parquet"), 2, "unacceptable character #x0003")
    params = tmp_path / "p.yaml"
    params.write_bytes(b"step: \x1a0.2\n")
    line = assert_one_line_error(run_cli("plan", "narrow-passage-1", "--params", params), 2, "p.yaml")
    assert "#x001a" in line


def test_movingai_bytes_that_are_not_text_are_one_line(tmp_path):
    from dualcarry import grid
    from dualcarry.errors import InputError

    (tmp_path / "m.map").write_bytes((targets.REGRESSIONS / "movingai" / "not-utf8").read_bytes())
    (tmp_path / "m.map.scen").write_text("version 1\n")
    with pytest.raises(InputError, match=r"m\.map: not a Moving AI map: byte 7 is not UTF-8 text"):
        grid.read_movingai(tmp_path / "m.map")


def test_ros1_bag_with_a_header_field_name_not_utf8_is_one_line(tmp_path):
    """rosbags decodes a record header's field names unguarded: a UnicodeDecodeError from its index read. analyze
    reads the records one after another instead; convert refuses in one line."""
    bag = tmp_path / "damaged.bag"
    bag.write_bytes((targets.REGRESSIONS / "ros1_bag" / "header-field-name-not-utf8").read_bytes())
    assert_one_line_error(run_cli("convert", bag, "-o", tmp_path / "out.mcap"), 2, "damaged.bag")
    assert not (tmp_path / "out.mcap").exists()


@pytest.mark.parametrize(
    "name, why",
    [
        ("chunk-record-of-unknown-type", "204 is not a valid RecordType"),
        ("lz4-chunk-damaged", "LZ4F_decompress failed"),
        ("string-length-beyond-message", "Invalid string length"),
        ("definition-rosbags-cannot-parse", "Could not parse"),
        ("field-of-an-undefined-type", "is unknown"),
    ],
)
def test_ros1_bag_rosbags_cannot_read_is_one_line_for_convert_and_read_by_analyze(tmp_path, name, why):
    """rosbags' own errors escaped `convert`: a record of an unknown type where a chunk should be (rosbags' message
    about it raises a ValueError; `analyze` then raised it too), an LZ4 chunk that does not decompress (lz4's
    RuntimeError), a string length beyond its message (SerdeError), a bag's own type definition rosbags cannot
    parse (TypesysError, its message of several lines) and one whose field names a type nobody defines
    (TypesysError while its ROS 2 schema is written). convert refuses each in one line and writes nothing;
    analyze reads what is left (its report, or a one-line refusal when that is no flight of two UAVs)."""
    bag = tmp_path / "damaged.bag"
    bag.write_bytes((targets.REGRESSIONS / "ros1_bag" / name).read_bytes())
    assert_one_line_error(run_cli("convert", bag, "-o", tmp_path / "out.mcap"), 2, "damaged.bag", why)
    assert not (tmp_path / "out.mcap").exists()
    result = run_cli("analyze", bag)
    if result.returncode == 0:
        assert "/uav1/odometry" in result.stdout
    else:  # what is left is not a flight of two UAVs: refused in one line
        assert_one_line_error(result, 1, "damaged.bag")


def test_rosbag2_sqlite_with_a_topic_id_that_is_not_a_number_is_one_line(tmp_path):
    """A damaged topics table whose row has a NULL id: `int(None)` in the analysis's topic numbering (a TypeError
    traceback). The row is skipped with a warning (its messages are not read); here nothing else is left, so
    analyze refuses in one line, and convert (rosbags cannot open the file) too."""
    db = tmp_path / "damaged.db3"
    db.write_bytes((targets.REGRESSIONS / "rosbag2_sqlite" / "topic-id-null").read_bytes())
    assert_one_line_error(run_cli("analyze", db), 1, "damaged.db3", "no UAV pose topic", "damaged")
    assert_one_line_error(run_cli("convert", db, "-o", tmp_path / "out.mcap"), 2, "damaged.db3")
    assert not (tmp_path / "out.mcap").exists()


def test_rosbag2_sqlite_whose_schema_version_is_null_is_one_line(tmp_path):
    """rosbags compares the schema table's version with a number unguarded: a NULL one raised a TypeError out
    of `analyze` (found with libFuzzer's seed 2). analyze reads what SQLite still returns (here: nothing, a
    one-line refusal, exit 2), convert refuses in one line."""
    db = tmp_path / "damaged.db3"
    db.write_bytes((targets.REGRESSIONS / "rosbag2_sqlite" / "schema-version-null").read_bytes())
    assert_one_line_error(run_cli("analyze", db), 2, "damaged.db3", "not a readable rosbag2 SQLite file")
    assert_one_line_error(run_cli("convert", db, "-o", tmp_path / "out.mcap"), 2, "damaged.db3", "not supported")
    assert not (tmp_path / "out.mcap").exists()


def test_mcap_with_a_line_break_in_a_topic_name_is_one_line(tmp_path):
    """A damaged channel record whose topic holds a line break and NULs (found with libFuzzer's seed 3): the
    refusal listing the log's topics ran over several lines. Names are shown with what is not printable
    escaped (`analysis.reading.shown`)."""
    log = tmp_path / "damaged.mcap"
    log.write_bytes((targets.REGRESSIONS / "mcap" / "topic-with-a-line-break").read_bytes())
    line = assert_one_line_error(run_cli("analyze", log), 1, "damaged.mcap", "no UAV pose topic")
    assert "\\n3\\n" in line and "\\x00" in line
