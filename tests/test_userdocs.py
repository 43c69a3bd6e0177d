"""Issue #25 item 8: `dualcarry docs [TOPIC]` prints the documentation installed with the package, which is the
repository's docs/ folder (linked into dualcarry/data/docs, package data). The installed wheel's copy is checked
by scripts/check-wheel."""

import json
from pathlib import Path

from conftest import assert_one_line_error, run_cli

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "dualcarry" / "data" / "docs"


def test_every_page_of_docs_is_shipped_as_it_is():
    pages = sorted(p.name for p in (ROOT / "docs").glob("*.md"))
    shipped = sorted(p.name for p in SHIPPED.glob("*.md"))
    assert shipped == pages, "link each docs/*.md into dualcarry/data/docs (ln -s ../../../docs/NAME.md)"
    for name in pages:
        link = SHIPPED / name
        assert link.is_symlink() and link.resolve() == (ROOT / "docs" / name).resolve(), name


def test_docs_prints_the_reference_a_page_or_a_section():
    r = run_cli("docs")
    reference = (ROOT / "docs" / "reference.md").read_text()
    assert r.returncode == 0 and r.stdout.rstrip("\n") == reference.rstrip("\n")
    r = run_cli("docs", "gripper")
    assert r.returncode == 0 and r.stdout.rstrip("\n") == (ROOT / "docs" / "gripper.md").read_text().rstrip("\n")
    r = run_cli("docs", "exports")  # a section of the reference: its heading to the next one of its level
    lines = r.stdout.splitlines()
    assert r.returncode == 0 and lines[0] == "## Exports"
    assert not any(line.startswith("## ") for line in lines[1:]) and len(lines) > 10
    assert r.stdout.strip() in reference
    r = run_cli("docs", "Exit", "statuses")  # words of a heading, any case
    assert r.returncode == 0 and r.stdout.startswith("## Exit statuses\n") and "| 130 |" in r.stdout


def test_docs_lists_topics_and_refuses_an_unknown_one():
    r = run_cli("docs", "--list")
    assert r.returncode == 0 and r.stdout.splitlines()[0].startswith("reference ")
    assert "  Exports" in r.stdout.splitlines() and any(line.startswith("gripper ") for line in r.stdout.splitlines())
    assert_one_line_error(run_cli("docs", "no-such-topic"), 2, "no documentation page or section named", "pages:")


def layout_topics(name):
    """Every topic the shipped Foxglove layout ``name`` shows (its 3D panels' topics, its plots' message paths)."""
    import json

    doc = json.loads((ROOT / "dualcarry" / "data" / "foxglove" / f"{name}.json").read_text())
    topics = set()
    for config in doc["configById"].values():
        topics |= set(config.get("topics", {}))
        topics |= {path["value"].split(".", 1)[0] for path in config.get("paths", [])}
    return doc, topics


def mcap_topics(path):
    from mcap.reader import make_reader

    with open(path, "rb") as fh:
        return {c.topic for c in make_reader(fh).get_summary().channels.values()}


def panels(layout):
    """The panel ids the layout's mosaic places."""
    if isinstance(layout, str):
        return {layout}
    return panels(layout["first"]) | panels(layout["second"])


def test_the_foxglove_layouts_show_topics_the_mcaps_have(tmp_path):
    import dualcarry as dc
    from dualcarry.simulation import SimOptions
    from dualcarry.simulation.log import write_log

    m = dc.load_map("without-obstacles")
    setup = dc.PlanSetup(m, seed=1)
    (plan_mcap,) = setup.export(tmp_path, "mcap")
    sim = write_log(dc.simulate(setup.document(), SimOptions(), map=m), tmp_path / "sim.mcap")
    for name, mcap in (("plan", plan_mcap), ("simulation", sim)):
        doc, shown = layout_topics(name)
        assert panels(doc["layout"]) == set(doc["configById"]), name
        have = mcap_topics(mcap)
        assert shown <= have, (name, shown - have)
        assert {"/map", "/distance_limits/min", "/distance_limits/max"} <= shown, name
    r = run_cli("docs", "--layout", "simulation")
    assert r.returncode == 0 and json.loads(r.stdout) == layout_topics("simulation")[0]
