"""The documentation's tables of inputs, printed from their declarations, and the command that keeps them so.

Every node parameter, driver setting and scenario key is declared once, as a :class:`~twm_interface.Field`
(:data:`twm_model.interface.PARAMETERS`, :data:`twm_driver_emu.interface.NODE_PARAMETERS`,
:data:`twm_driver_emu.driver.settings.SETTINGS`, :mod:`twm_tools.scenario_keys`). This module renders them as
markdown tables (the allowed values as the fields' refusals word them, :meth:`~twm_interface.Field.allowed`)
and writes each between its marker comments in the documentation::

    <!-- twm-interface:node-parameters -->
    | node | name | type | default | unit | allowed | meaning |
    ...
    <!-- /twm-interface:node-parameters -->

``python -m twm_tools.interface_tables`` checks that every region equals its freshly rendered table (exit 1
and a diff when one is stale); ``--write`` rewrites the stale regions in place. It works on a source checkout
(the repository is found from this file; ``--root`` names another).
"""

import argparse
import difflib
import pathlib
import re
import sys
from dataclasses import replace

from twm_driver_emu.driver import load_config
from twm_driver_emu.driver.settings import SETTINGS
from twm_driver_emu.interface import NODE_PARAMETERS as DRIVER_PARAMETERS
from twm_interface import value_text
from twm_model.interface import PARAMETERS as MODEL_PARAMETERS

from . import scenario_keys

#: The repository (this file is ros_ws/src/twm_tools/twm_tools/interface_tables.py).
ROOT = pathlib.Path(__file__).resolve().parents[4]
#: The command that rewrites the regions.
COMMAND = ".venv/bin/python -m twm_tools.interface_tables --write"
#: The driver settings file whose values are the settings table's defaults.
SETTINGS_PRESET = "usr60"

#: Field kinds as ROS parameters are typed, and as a scenario's YAML types them.
ROS_TYPES = {"float": "double", "int": "int", "bool": "bool", "str": "string", "floats": "double[]",
             "map": "mapping", "list": "list"}
YAML_TYPES = {"float": "number", "int": "integer", "bool": "bool", "str": "string", "floats": "numbers",
              "map": "mapping", "list": "list"}


def cell(text):
    """``text`` fit for a table cell: pipes escaped, no line breaks."""
    return " ".join(str(text).split()).replace("|", "\\|")


def code(name):
    return f"`{name}`"


def default_text(value):
    """A declared default as the tables show it: strings as code (``""`` when empty), numbers and lists as a
    refusal shows them (:func:`~twm_interface.value_text`), nothing when there is no default."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return code(value) if value else '`""`'
    if isinstance(value, dict):
        return "`{}`" if not value else value_text(value)
    return value_text(value)


def allowed_text(field):
    """What ``field`` accepts, as its refusals say it (:meth:`~twm_interface.Field.allowed`) without the unit,
    which has its own column; empty where the type says it all (a bool, a free string, a mapping, a list)."""
    if field.kind in ("bool", "map", "list") or (field.kind == "str" and not field.choices):
        return ""
    return replace(field, unit="").allowed()


def table(header, rows):
    """A markdown table: ``header`` (column names) and ``rows`` (lists of cells, escaped here)."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _field_row(name, field, default, types):
    return [code(name), types[field.kind], default_text(default), field.unit, allowed_text(field), field.text]


def node_parameters():
    """(a) + (b): the model's and the driver's node parameters, one table (the driver's settings are
    parameters too: :func:`driver_settings`)."""
    rows = [[code(iface.name), *_field_row(f.name, f, f.default, ROS_TYPES)]
            for iface in (MODEL_PARAMETERS, DRIVER_PARAMETERS) for f in iface]
    return table(["node", "name", "type", "default", "unit", "allowed", "meaning"], rows)


def driver_parameters():
    """(b): the driver's node parameters alone (its package README)."""
    rows = [_field_row(f.name, f, f.default, ROS_TYPES) for f in DRIVER_PARAMETERS]
    return table(["name", "type", "default", "unit", "allowed", "meaning"], rows)


def driver_settings():
    """(c): every ``section.key`` of a driver settings file, its default the value in
    ``config/<SETTINGS_PRESET>.yaml`` (its default rotor's)."""
    values = load_config(SETTINGS_PRESET).flat()
    rows = [_field_row(f.name, f, values[f.name], ROS_TYPES) for f in SETTINGS]
    return table(["key", "type", f"{SETTINGS_PRESET}", "unit", "allowed", "meaning"], rows)


def scenario_table():
    """(d): a scenario file's keys: the top level, each step's (``steps[].key``) and those of a step's
    ``fault`` and ``reset`` mappings."""
    parts = [("", scenario_keys.TOP), ("steps[].", scenario_keys.STEP), ("steps[].fault.", scenario_keys.FAULT),
             ("steps[].reset.", scenario_keys.RESET)]
    rows = [_field_row(prefix + f.name, f, f.default, YAML_TYPES) for prefix, iface in parts for f in iface]
    return table(["key", "type", "default", "unit", "allowed", "meaning"], rows)


#: Every region: its name -> (the file holding it, relative to the repository; its renderer).
REGIONS = {
    "node-parameters": ("README.md", node_parameters),
    "driver-parameters": ("ros_ws/src/twm_driver_emu/README.md", driver_parameters),
    "driver-settings": ("ros_ws/src/twm_driver_emu/README.md", driver_settings),
    "scenario-keys": ("docs/DESIGN.md", scenario_table),
}

_REGION = re.compile(r"(<!-- twm-interface:(?P<name>[a-z-]+) -->\n)(?P<body>.*?)(<!-- /twm-interface:(?P=name) -->)",
                     re.S)


class RegionError(ValueError):
    """A file lacks a region's markers, or holds one twice."""


def rewrite(text, rendered, where="text"):
    """``text`` with each region named in ``rendered`` ({name: table}) holding that table. Raises
    :class:`RegionError` when one of them is missing or appears twice."""
    found = [m.group("name") for m in _REGION.finditer(text)]
    for name in rendered:
        if found.count(name) != 1:
            raise RegionError(f"{where}: region {name} appears {found.count(name)} times; it needs one "
                              f"'<!-- twm-interface:{name} -->' ... '<!-- /twm-interface:{name} -->' pair")

    def fill(m):
        name = m.group("name")
        if name not in rendered:
            return m.group(0)
        return m.group(1) + rendered[name] + "\n" + m.group(4)

    return _REGION.sub(fill, text)


def regions(text):
    """{name: body} of the regions in ``text`` (the body without its markers or final newline)."""
    return {m.group("name"): m.group("body").removesuffix("\n") for m in _REGION.finditer(text)}


def render_all():
    """{name: table} for every region."""
    return {name: render() for name, (_, render) in REGIONS.items()}


def by_file(rendered=None):
    """{file: {name: table}}: the rendered regions grouped by the file holding them."""
    rendered = render_all() if rendered is None else rendered
    files = {}
    for name, (path, _) in REGIONS.items():
        files.setdefault(path, {})[name] = rendered[name]
    return files


def stale(root=ROOT):
    """[(file, its text, the text it should have)] for each file under ``root`` with a stale region.
    Raises :class:`RegionError` (a missing region) or OSError (a missing file)."""
    out = []
    for path, rendered in by_file().items():
        text = (pathlib.Path(root) / path).read_text()
        fresh = rewrite(text, rendered, path)
        if fresh != text:
            out.append((path, text, fresh))
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m twm_tools.interface_tables",
                                     description="Check (or --write) the tables of inputs in the documentation "
                                                 "against their declarations.")
    parser.add_argument("--write", action="store_true", help="rewrite the stale regions in place")
    parser.add_argument("--root", type=pathlib.Path, default=ROOT, help="the repository (default: %(default)s)")
    args = parser.parse_args(argv)
    try:
        files = stale(args.root)
    except (RegionError, OSError) as exc:
        print(f"interface_tables: {exc}", file=sys.stderr)
        return 2
    if args.write:
        for path, _, fresh in files:
            (args.root / path).write_text(fresh)
            print(f"rewrote {path}")
        return 0
    if not files:
        print(f"interface tables up to date ({', '.join(by_file())})")
        return 0
    for path, text, fresh in files:
        sys.stdout.writelines(difflib.unified_diff(text.splitlines(True), fresh.splitlines(True),
                                                   f"a/{path}", f"b/{path}"))
    print(f"stale interface tables in {', '.join(p for p, _, _ in files)}: run {COMMAND}")
    return 1


if __name__ == "__main__":
    sys.exit(main())
