"""
Command-line options the tools share.

A building file named on a tool's command line that cannot be read or parsed ends the tool
as a usage error (exit 2, argparse's): one line with the file, the line and the reason, no
traceback (``scripts/demo.sh`` and the nodes refuse it the same way).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from hrl_search_core.building import Building, BuildingError, load_building


def building_option(parser: argparse.ArgumentParser, path: str | Path | None) -> Building:
    """
    Load the building a ``--building`` option names, or end the tool with the reason.

    :param parser: the tool's parser, whose ``error`` prints the usage and exits 2.
    :param path: the option's value; empty or None = the embedded paper building.
    :return: the building.
    """
    try:
        return load_building(path or None)
    except (BuildingError, OSError) as error:
        parser.error(f'--building: {error}')
