"""
Network namespaces for a team over a real network stack: one per node, joined by a bridge.

Each node gets a namespace ``hrl-<run>-<node>`` with a veth pair whose inside end is
``eth0`` (10.77.0.x/24) and whose outside end is on a bridge ``br0`` in the namespace
``hrl-<run>-hub``. DDS discovers across the bridge by multicast
(``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET``). Taking a node's ``eth0`` down cuts its link
(``scripts/inject_fault.sh ROBOT cut-link`` finds the namespace by its ``-ROBOT`` ending and,
when two runs have one, by the namespace the robot's member process on the shell's domain
runs in).
Used by ``scripts/bench.sh faults`` (cut-link runs) and ``tests/test_netns_system.py``;
both remove every namespace they made. Needs root and ``ip`` (iproute2).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from contextlib import contextmanager
import os
import secrets
import shutil
import subprocess

PREFIX = 'hrl-'
SUBNET = '10.77.0'
MULTICAST = '224.0.0.0/4'


def unavailable() -> str:
    """Return why namespaces cannot be made here, or '' when they can."""
    if os.geteuid() != 0:
        return 'network namespaces need root'
    if shutil.which('ip') is None:
        return 'network namespaces need ip (iproute2; scripts/setup.sh installs it)'
    return ''


def ip(*args: str) -> None:
    """
    Run one ``ip`` command.

    :raises subprocess.CalledProcessError: if it fails (its stderr is kept).
    """
    subprocess.run(['ip', *args], check=True, capture_output=True)


def space_name(run: str, node: str) -> str:
    """Return the namespace name of ``node`` in run ``run``."""
    return f'{PREFIX}{run}-{node}'


@contextmanager
def bridged_namespaces(nodes: Iterable[str], run: str = '') -> Iterator[dict[str, str]]:
    """
    Yield node -> namespace, all bridged; every namespace is removed at the end.

    :param nodes: node names (at most 250), e.g. ``['leader', 'member_1']``.
    :param run: the run's tag in the names (default: 6 random hex digits).
    """
    run = run or secrets.token_hex(3)
    hub = space_name(run, 'hub')
    spaces = {node: space_name(run, node) for node in nodes}
    made: list[str] = []
    try:
        for name in (hub, *spaces.values()):
            ip('netns', 'add', name)
            made.append(name)
            ip('-n', name, 'link', 'set', 'lo', 'up')
        ip('-n', hub, 'link', 'add', 'br0', 'type', 'bridge')
        ip('-n', hub, 'link', 'set', 'br0', 'up')
        for index, space in enumerate(spaces.values()):
            outside = f'v{run}{index}'
            ip('-n', hub, 'link', 'add', outside, 'type', 'veth', 'peer', 'name', 'eth0',
               'netns', space)
            ip('-n', hub, 'link', 'set', outside, 'master', 'br0', 'up')
            ip('-n', space, 'addr', 'add', f'{SUBNET}.{index + 1}/24', 'dev', 'eth0')
            ip('-n', space, 'link', 'set', 'eth0', 'up', 'multicast', 'on')
            # DDS discovery multicasts: route it out of eth0 (there is no default route)
            ip('-n', space, 'route', 'add', MULTICAST, 'dev', 'eth0')
        yield spaces
    finally:
        for name in made:  # deleting a namespace deletes the veth ends inside it
            subprocess.run(['ip', 'netns', 'del', name], capture_output=True)


def in_namespace(space: str, command: list[str]) -> list[str]:
    """Return ``command`` run inside network namespace ``space``."""
    return ['ip', 'netns', 'exec', space, *command]


def set_link(space: str, up: bool) -> None:
    """Take ``eth0`` of namespace ``space`` up or down (up: with its multicast route)."""
    ip('-n', space, 'link', 'set', 'eth0', 'up' if up else 'down')
    if up:  # the kernel drops a downed link's routes; DDS discovery needs this one
        ip('-n', space, 'route', 'replace', MULTICAST, 'dev', 'eth0')


def leftover(run: str) -> list[str]:
    """Return the namespaces of run ``run`` that still exist."""
    listed = subprocess.run(['ip', 'netns', 'list'], capture_output=True, text=True).stdout
    return [line.split()[0] for line in listed.splitlines()
            if line.startswith(f'{PREFIX}{run}-')]
