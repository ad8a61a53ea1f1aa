"""Command-line entry point: ``insectmodel <command> ...``.

Each area of the library contributes its sub-commands through a function
``add_subcommands(subparsers)`` in the module listed in ``COMMAND_MODULES``; the function
registers parsers whose ``func`` attribute is called with the parsed arguments and returns an
exit status.
"""

from __future__ import annotations

import argparse
import importlib
import sys

# Modules that provide `add_subcommands(subparsers)`. Append yours with a one-line edit.
COMMAND_MODULES = [
    "insectmodel.validation",
    "insectmodel.stepping.cli",
    "insectmodel.report.cli",
    "insectmodel.virtual_lab.cli",
    "insectmodel.ddf_import",
]


def version() -> str:
    """The installed distribution's version (pyproject.toml), else the package's ``__version__``."""
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import version as _dist_version

    try:
        return _dist_version("insectmodel")
    except PackageNotFoundError:  # running from a source tree that is not installed
        from insectmodel import __version__

        return __version__


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="insectmodel", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"insectmodel {version()}")
    sub = parser.add_subparsers(dest="command", required=True)
    for name in COMMAND_MODULES:
        importlib.import_module(name).add_subcommands(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return int(args.func(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
