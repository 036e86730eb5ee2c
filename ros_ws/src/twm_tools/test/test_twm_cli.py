"""The `twm` command line: help for every subcommand, `twm demo` placeholder, errors on bad input."""

import argparse
import pathlib

import pytest
from twm_command import run_twm

from twm_tools import cli


def test_console_script_help_lists_demo():
    r = run_twm("--help")
    assert r.returncode == 0, r.stderr
    assert "usage: twm" in r.stdout
    assert "demo" in r.stdout


def test_every_subcommand_has_help(capsys):
    modules = cli.command_modules()
    assert modules, "no subcommand modules found in twm_tools/commands"
    for module in modules:
        name = module.__name__.rsplit(".", 1)[1]
        with pytest.raises(SystemExit) as exc:
            cli.main([name, "--help"])
        assert exc.value.code == 0
        assert f"usage: twm {name}" in capsys.readouterr().out


def runs_something(parser):
    """The parser sets a callable ``func``, or each of its sub-actions does (``twm bag info``, ``twm maps build``)."""
    if callable(parser.get_default("func")):
        return True
    actions = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return bool(actions) and all(runs_something(p) for a in actions for p in a.choices.values())


def test_each_command_module_registers_one_subcommand_named_after_it():
    for module in cli.command_modules():
        name = module.__name__.rsplit(".", 1)[1]
        parser = argparse.ArgumentParser()
        sub = parser.add_subparsers(dest="command")
        module.register(sub)
        assert list(sub.choices) == [name]
        assert runs_something(sub.choices[name]), f"twm {name} sets no func"  # commands may require arguments


def test_demo_help_says_what_it_does():
    r = run_twm("demo", "--help")
    assert r.returncode == 0, r.stderr
    out = r.stdout
    for needle in ("USR60", "Shinsei", "headless", "runs/", ".rrd", "PNG"):
        assert needle in out, f"{needle!r} missing from twm demo --help:\n{out}"


def test_demo_with_an_unknown_scenario_fails_clearly_and_writes_nothing(tmp_path):
    r = run_twm("demo", "--scenario", "no_such_scenario", cwd=tmp_path)
    assert r.returncode == 2
    assert "no scenario named 'no_such_scenario'" in r.stderr
    assert list(pathlib.Path(tmp_path).iterdir()) == []


def test_run_lists_and_shows_scenarios():
    r = run_twm("run", "--list")
    assert r.returncode == 0, r.stderr
    assert "demo" in r.stdout and "fig3_41_uncooled" in r.stdout
    r = run_twm("run", "fig3_41_uncooled", "--show")
    assert r.returncode == 0, r.stderr
    assert "cooling=forced_air" in r.stdout and "300.000" in r.stdout
    r = run_twm("run", "demo", "--set", "nonsense")
    assert r.returncode == 2 and "model.PARAM=VALUE" in r.stderr


@pytest.mark.parametrize("argv", [["no-such-command"], [], ["demo", "--no-such-option"], ["replay"]])
def test_bad_input_is_an_error_with_a_message(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(argv)
    assert exc.value.code != 0
    err = capsys.readouterr().err
    assert "usage: twm" in err and "error:" in err


def test_unknown_command_via_console_script():
    r = run_twm("frobnicate")
    assert r.returncode != 0
    assert "invalid choice: 'frobnicate'" in r.stderr
