"""``twistwing`` command line: degrees, grams and options at the edge; SI units inside.

Subcommands are registered by the modules listed in ``_REGISTRARS``; each has ``register(subparsers)`` that adds
its parsers and sets ``func`` (called with the parsed namespace, returning an exit code).
"""
from __future__ import annotations

import argparse
import importlib
import sys

from .params import ParameterError

#: modules that add subcommands (each defines register(subparsers))
_REGISTRARS = ("rom.cli_simulate", "reference.cli", "comparison.cli", "rom.cli_optimize", "rom.cli_static")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="twistwing", description=__doc__.splitlines()[0],
                                     allow_abbrev=False)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for mod in _REGISTRARS:
        importlib.import_module(mod).register(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ParameterError as exc:
        parser.exit(2, f"twistwing {args.command}: error: {exc}\n")
    except RuntimeError as exc:  # e.g. Newton did not converge
        parser.exit(3, f"twistwing {args.command}: failed: {exc}\n")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
