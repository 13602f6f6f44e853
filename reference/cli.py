"""``twistwing reference ...``: the Exudyn reference model's commands.

Each module in ``_SUBCOMMANDS`` defines ``register(subparsers)`` adding one ``reference`` subcommand.
"""
from __future__ import annotations

import importlib

#: modules adding `twistwing reference <cmd>` subcommands
_SUBCOMMANDS: tuple[str, ...] = ("reference.cli_static", "reference.cli_dynamic")


def register(sub) -> None:
    p = sub.add_parser("reference", help="the Exudyn ANCF-plate reference model", allow_abbrev=False)
    rsub = p.add_subparsers(dest="reference_command", required=True, metavar="REFERENCE_COMMAND")
    for mod in _SUBCOMMANDS:
        importlib.import_module(mod).register(rsub)
