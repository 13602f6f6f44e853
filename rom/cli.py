"""``twistwing`` command line: degrees, grams and options at the edge; SI units inside.

The subcommands are whatever the installed distribution registers in the entry-point group
``twistwing.commands`` (pyproject.toml, ``[project.entry-points."twistwing.commands"]``): each entry point names
a ``register(subparsers)`` function that adds its parser(s) and sets ``func`` (called with the parsed namespace,
returning an exit code). This module knows no command and no package by name.
"""
from __future__ import annotations

import argparse
import sys
from importlib import metadata

from .params import ParameterError

#: the entry-point group of the subcommands
COMMANDS_GROUP = "twistwing.commands"
#: the distribution whose version ``--version`` prints (also the program's name)
PROG = "twistwing"


def _version() -> str:
    try:
        return metadata.version(PROG)
    except metadata.PackageNotFoundError:  # run from a source tree that was never installed
        return "unknown (not installed)"


def _unavailable(name: str, target: str, err: BaseException):
    """``func`` of a subcommand whose module failed to import: says so, exit code 1."""
    message = (f"{PROG} {name}: unavailable: its module ({target}) failed to import: "
               f"{type(err).__name__}: {err}\n")

    def run(args) -> int:
        sys.stderr.write(message)
        return 1

    return run


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    eps = sorted(metadata.entry_points(group=COMMANDS_GROUP), key=lambda ep: ep.name)
    if not eps:
        parser.error(f"no subcommands registered in the entry-point group {COMMANDS_GROUP!r}; "
                     f"install the project (pip install -e .)")
    for ep in eps:
        try:
            register = ep.load()
        except Exception as err:  # a broken or missing module must not take the other commands down
            p = sub.add_parser(ep.name, help=f"(unavailable: {type(err).__name__}: {err})", add_help=False,
                               prefix_chars="\0")  # no options: whatever follows reaches the error message
            p.add_argument("rest", nargs="*")
            p.set_defaults(func=_unavailable(ep.name, ep.value, err))
            continue
        register(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ParameterError as exc:
        parser.exit(2, f"{PROG} {args.command}: error: {exc}\n")
    except RuntimeError as exc:  # e.g. Newton did not converge
        parser.exit(3, f"{PROG} {args.command}: failed: {exc}\n")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
