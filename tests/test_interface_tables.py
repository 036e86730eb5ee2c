"""The documentation's tables of parameters, settings and scenario keys are the declarations the code checks
against: every region equals its freshly printed table, every declared field has a row, and the checker
notices a stale file."""

import re
import shutil

import pytest

from twm_driver_emu.driver.settings import SETTINGS
from twm_driver_emu.interface import NODE_PARAMETERS as DRIVER_PARAMETERS
from twm_interface import Refused
from twm_model.interface import PARAMETERS as MODEL_PARAMETERS
from twm_tools import interface_tables, scenario_keys
from twm_tools.interface_tables import COMMAND, REGIONS, ROOT, RegionError

FILES = sorted({path for path, _ in REGIONS.values()})


def test_every_region_equals_its_printed_table():
    stale = interface_tables.stale(ROOT)
    assert not stale, f"stale interface tables in {', '.join(p for p, _, _ in stale)}: run {COMMAND}"


def _copy(tmp_path):
    for path in FILES:
        (tmp_path / path).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT / path, tmp_path / path)


def test_a_stale_readme_is_reported_with_a_diff_and_rewritten(tmp_path, capsys):
    _copy(tmp_path)
    readme = tmp_path / "README.md"
    good = readme.read_text()
    row = re.search(r"^\| `twm_model` \| `command_timeout` \| double \| (\S+) \|", good, re.M)
    assert row, "README has no generated row for twm_model's command_timeout"
    bad = good.replace(row.group(0), row.group(0).replace(f"| {row.group(1)} |", "| 0.5 |"), 1)
    assert bad != good
    readme.write_text(bad)

    assert [p for p, _, _ in interface_tables.stale(tmp_path)] == ["README.md"]
    assert interface_tables.main(["--root", str(tmp_path)]) == 1
    out = capsys.readouterr().out
    assert "--- a/README.md" in out and "-| `twm_model` | `command_timeout` | double | 0.5 |" in out, out
    assert COMMAND in out

    assert interface_tables.main(["--root", str(tmp_path), "--write"]) == 0
    assert readme.read_text() == good
    assert interface_tables.main(["--root", str(tmp_path)]) == 0


def test_a_file_without_its_markers_is_an_error(tmp_path, capsys):
    _copy(tmp_path)
    design = tmp_path / "docs" / "DESIGN.md"
    design.write_text(re.sub(r"<!-- /?twm-interface:scenario-keys -->\n", "", design.read_text()))
    with pytest.raises(RegionError, match="scenario-keys"):
        interface_tables.stale(tmp_path)
    assert interface_tables.main(["--root", str(tmp_path)]) == 2
    assert "scenario-keys" in capsys.readouterr().err


def _region(name):
    path, _ = REGIONS[name]
    return interface_tables.regions((ROOT / path).read_text())[name]


def _first_cells(body, columns=1):
    """The first ``columns`` cells of every row of a table."""
    return {tuple(c.strip() for c in line.split(" | ")[:columns]) for line in body.splitlines()[2:]}


@pytest.mark.parametrize("iface", [MODEL_PARAMETERS, DRIVER_PARAMETERS], ids=lambda i: i.name)
def test_every_node_parameter_has_a_row_in_readme(iface):
    rows = _first_cells(_region("node-parameters"), 2)
    missing = [f.name for f in iface if (f"| `{iface.name}`", f"`{f.name}`") not in rows]
    assert not missing, f"README lacks rows for {iface.name} {missing}: run {COMMAND}"


def test_every_driver_parameter_and_setting_has_a_row_in_the_driver_readme():
    parameters, settings = _first_cells(_region("driver-parameters")), _first_cells(_region("driver-settings"))
    assert {(f"| `{f.name}`",) for f in DRIVER_PARAMETERS} <= parameters
    missing = [f.name for f in SETTINGS if (f"| `{f.name}`",) not in settings]
    assert not missing, f"the driver README lacks rows for {missing}: run {COMMAND}"


def test_every_scenario_key_has_a_row():
    rows = _first_cells(_region("scenario-keys"))
    for prefix, iface in [("", scenario_keys.TOP), ("steps[].", scenario_keys.STEP),
                          ("steps[].fault.", scenario_keys.FAULT), ("steps[].reset.", scenario_keys.RESET)]:
        missing = [f.name for f in iface if (f"| `{prefix}{f.name}`",) not in rows]
        assert not missing, f"docs/DESIGN.md lacks rows for scenario {iface.name} keys {missing}: run {COMMAND}"


@pytest.mark.parametrize("iface", [MODEL_PARAMETERS, DRIVER_PARAMETERS, SETTINGS, scenario_keys.STEP],
                         ids=["model", "driver", "settings", "step"])
def test_the_allowed_column_words_it_as_the_refusal_does(iface):
    """What a table says is allowed is what a refusal of that field says (one formatting, the Field's)."""
    for field in iface:
        allowed = interface_tables.allowed_text(field)
        if not allowed:
            continue
        with pytest.raises(Refused) as err:
            field.check("not a value")
        assert allowed in str(err.value), (field.name, allowed, str(err.value))
