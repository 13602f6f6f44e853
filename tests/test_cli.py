"""The ``twistwing`` dispatcher: commands come from the entry-point group, the dispatcher names no package.

These read the installed distribution's entry points, so they need ``pip install -e .`` (as .ci/run does).
"""
from __future__ import annotations

import re
from importlib import metadata
from pathlib import Path

import pytest

from rom import cli

PACKAGES = ("rom", "reference", "comparison")


def test_every_command_is_registered_through_the_entry_point_group():
    eps = {ep.name: ep.value for ep in metadata.entry_points(group=cli.COMMANDS_GROUP)}
    assert set(eps) == {"simulate", "optimize", "reference", "validate", "static"}, "pip install -e . after editing pyproject"
    sub = next(a for a in cli.build_parser()._actions if a.dest == "command")
    assert {"simulate", "optimize", "map", "reference", "validate", "static"} <= set(sub.choices)


def test_dispatcher_names_no_package():
    """rom is the lowest layer: its dispatcher must not name reference/comparison (nor its own commands)."""
    src = Path(cli.__file__).read_text()
    for name in PACKAGES[1:] + ("cli_simulate", "optimize"):
        assert not re.search(rf"\b{name}\b", src), f"rom/cli.py names {name!r}"


def test_version_is_the_distributions(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["--version"])
    assert e.value.code == 0
    assert capsys.readouterr().out.strip() == f"twistwing {metadata.version('twistwing')}"


def test_a_module_that_fails_to_import_gives_a_clear_error_and_spares_the_others(monkeypatch, capsys):
    real = metadata.entry_points(group=cli.COMMANDS_GROUP)
    broken = metadata.EntryPoint(name="broken", value="no_such_module_for_the_test:register", group=cli.COMMANDS_GROUP)
    monkeypatch.setattr(cli.metadata, "entry_points", lambda group: [*real, broken])
    sub = next(a for a in cli.build_parser()._actions if a.dest == "command")
    assert {"simulate", "broken"} <= set(sub.choices)
    assert cli.main(["broken", "--anything"]) == 1
    err = capsys.readouterr().err
    assert "no_such_module_for_the_test" in err and "failed to import" in err and "ModuleNotFoundError" in err
