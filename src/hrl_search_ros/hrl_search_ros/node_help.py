"""
``--help`` for the node executables: what the node does and its parameters.

ROS 2 nodes take only ROS arguments; ours also answer ``-h``/``--help`` (given before any
``--ros-args``) with the node's description and its parameter file, which lists every
parameter with its default, unit and meaning.
"""

from __future__ import annotations

from pathlib import Path


def wants_help(argv: list[str]) -> bool:
    """Return True if ``-h`` or ``--help`` comes before any ``--ros-args``."""
    own = argv[1:argv.index('--ros-args')] if '--ros-args' in argv else argv[1:]
    return '-h' in own or '--help' in own


def node_help(package: str, executable: str, description: str, config: str) -> str:
    """
    Return the help text of a node.

    :param package: the node's ROS package, e.g. ``'member_node'``.
    :param executable: its executable, e.g. ``'member'``.
    :param description: what the node does (its class docstring).
    :param config: the parameter file in ``share/<package>/config``, e.g. ``'member.yaml'``.
    """
    from ament_index_python.packages import get_package_share_directory  # only for --help

    params = Path(get_package_share_directory(package)) / 'config' / config
    lines = [f'usage: scripts/run_node.sh {package} {executable} [--ros-args ...]', '',
             ' '.join(description.split()), '',
             f'Parameters ({params}; set with -p NAME:=VALUE or --params-file FILE):', '',
             params.read_text(encoding='utf-8')]
    return '\n'.join(lines)
