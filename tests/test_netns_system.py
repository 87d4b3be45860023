"""
System test over a real network stack: the leader and each member in its own network namespace.

The test makes one namespace per node with :mod:`hrl_search_tools.netns` (the fault
bench's cut-link runs use it too), ``hrl-<run>-<node>``, each with a veth pair whose inside
end is ``eth0`` (10.77.0.x/24) and whose outside end is on a bridge in the namespace
``hrl-<run>-hub``; it removes them all at the end, whatever happens. DDS discovers across the
bridge (``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET``, multicast). The leader's namespace also
runs a /clock publisher (the sim's host, without the frames: heartbeats are enough to find a
robot gone). ``scripts/inject_fault.sh member_2 cut-link`` takes member_2's ``eth0`` down (it
finds the namespace by the name's ``-member_2`` ending); the leader must put it on standby
within the heartbeat timeout plus one period of sim time, and after ``restore-link`` hear it
again and give it work. With two teams' namespaces side by side the script cuts the link of
the team on the shell's domain (the namespace its member runs in), refuses when that says
nothing, and takes ``--netns NAME``. Needs root and ``ip`` (iproute2).
"""

from __future__ import annotations

from collections.abc import Iterator
import os
from pathlib import Path
import re
import shutil
import subprocess
import sys
import time

from harness import executable, Processes, SCRIPTS, SUPPORT
from hrl_search_core.building import load_building
from hrl_search_core.member import MemberMDP
from hrl_search_core.policy_cache import default_cache_dir, member_values
from hrl_search_core.team import order_source
from hrl_search_core.vocabulary import Reason
from hrl_search_tools.domains import claim_domain
from hrl_search_tools.netns import bridged_namespaces, in_namespace
import pytest

pytestmark = [pytest.mark.system, pytest.mark.skipif(
    os.geteuid() != 0 or shutil.which('ip') is None,
    reason='network namespaces need root and ip (iproute2)')]

HEARTBEAT_TIMEOUT_S = 2.0
HEARTBEAT_PERIOD_S = 0.5
CLOCK_TICK_S = 0.04  # the clock publisher's sim-time step at rate 2
NODES = ('leader', 'member_1', 'member_2')


@pytest.fixture
def netns() -> Iterator[dict[str, str]]:
    """Yield node -> namespace, all bridged; every namespace is removed at the end."""
    with bridged_namespaces(NODES) as spaces:
        yield spaces


def _lines(log: str, pattern: str) -> list[re.Match[str]]:
    return [m for m in (re.search(pattern, line) for line in log.splitlines()) if m]


def _wait(condition: object, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():  # type: ignore[operator]
            return True
        time.sleep(0.2)
    return bool(condition())  # type: ignore[operator]


def test_a_cut_link_is_detected_in_time_and_a_restored_one_recovers(
        processes: Processes, netns: dict[str, str], tmp_path: Path,
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'SUBNET')
    building = load_building()
    cache = default_cache_dir()
    member_values(MemberMDP(building), cache_dir=cache)  # solved once, before the members
    timed = ['-p', 'use_sim_time:=true']
    processes.start('clock', in_namespace(netns['leader'], [sys.executable,
                                                   str(SUPPORT / 'clock.py'), '2.0']))
    leader = processes.start('leader', in_namespace(netns['leader'], [
        executable('leader_node', 'leader'), '--ros-args', *timed]))
    for name in ('member_1', 'member_2'):
        processes.start(name, in_namespace(netns[name], [
            executable('member_node', 'member'), '--ros-args', '-r', f'__ns:=/{name}', *timed,
            '-p', 'camera_timeout:=600.0', '-p', f'cache_dir:={cache}',
            '-p', f'qtable_dir:={tmp_path}']))

    def ordered(robot: str, reason: Reason) -> list[re.Match[str]]:
        return _lines(processes.log(leader), rf'\] \[leader\]: {robot}: (partition \d+|standby)'
                                             rf' \({re.escape(order_source(reason))}: ([^)]*)\)')

    try:
        # heard across the bridge: both members get their first order from the leader
        assert _wait(lambda: all(ordered(m, Reason.INITIAL) for m in ('member_1', 'member_2')),
                     120.0), processes.log(leader)
        time.sleep(3.0)  # a few heartbeats on the wire
        assert not ordered('member_2', Reason.HEARTBEAT_LOST), processes.log(leader)
        assert not ordered('member_1', Reason.HEARTBEAT_LOST), processes.log(leader)
        cut = subprocess.run([str(SCRIPTS / 'inject_fault.sh'), 'member_2', 'cut-link'],
                             capture_output=True, text=True)
        assert cut.returncode == 0 and 'down' in cut.stdout, cut.stdout + cut.stderr
        assert _wait(lambda: ordered('member_2', Reason.HEARTBEAT_LOST), 30.0), (
            processes.log(leader))
        silence = ordered('member_2', Reason.HEARTBEAT_LOST)[0].group(2)
        silent_s = float(re.search(r'no heartbeat for ([\d.]+) s', silence).group(1))
        assert silent_s <= HEARTBEAT_TIMEOUT_S + HEARTBEAT_PERIOD_S + CLOCK_TICK_S, silence
        assert not ordered('member_1', Reason.HEARTBEAT_LOST), processes.log(leader)

        restore = subprocess.run([str(SCRIPTS / 'inject_fault.sh'), 'member_2', 'restore-link'],
                                 capture_output=True, text=True)
        assert restore.returncode == 0 and 'up' in restore.stdout, restore.stdout + restore.stderr
        assert _wait(lambda: ordered('member_2', Reason.RECOVERED), 60.0), processes.log(leader)
        assert ordered('member_2', Reason.RECOVERED)[0].group(1).startswith('partition')
    finally:
        processes.stop_all()  # before the namespaces go


def _link_up(space: str) -> bool:
    shown = subprocess.run(['ip', '-n', space, '-o', 'link', 'show', 'eth0'],
                           capture_output=True, text=True, check=True).stdout
    flags = re.search(r'<([^>]*)>', shown)
    return flags is not None and 'UP' in flags.group(1).split(',')


def test_cut_link_takes_the_namespace_of_the_team_on_its_domain(
        processes: Processes, ros_domain: int, tmp_path: Path) -> None:
    # Two teams side by side, each with a member_2 in a namespace *-member_2 of its own run,
    # on two domains: the script must cut the link of the one on the shell's domain.
    building = load_building()
    cache = default_cache_dir()
    member_values(MemberMDP(building), cache_dir=cache)
    with (claim_domain() as other_domain, claim_domain() as idle_domain,
          bridged_namespaces(['member_2']) as team_a,
          bridged_namespaces(['member_2']) as team_b):
        spaces = {ros_domain: team_a['member_2'], other_domain: team_b['member_2']}
        members = [processes.start(f'member_2-{domain}', in_namespace(space, [
            'env', f'ROS_DOMAIN_ID={domain}', executable('member_node', 'member'),
            '--ros-args', '-r', '__ns:=/member_2', '-p', 'camera_timeout:=600.0',
            '-p', f'cache_dir:={cache}', '-p', f'qtable_dir:={tmp_path / str(domain)}']))
            for domain, space in spaces.items()]

        def members_running() -> bool:  # ip netns exec and env exec the member in place
            return all(b'lib/member_node/member' in Path(f'/proc/{m.pid}/cmdline').read_bytes()
                       for m in members if m.poll() is None) and all(
                m.poll() is None for m in members)

        def inject(kind: str, domain: int, *extra: str) -> subprocess.CompletedProcess[str]:
            return subprocess.run([str(SCRIPTS / 'inject_fault.sh'), 'member_2', kind, *extra],
                                  capture_output=True, text=True,
                                  env=dict(os.environ, ROS_DOMAIN_ID=str(domain)))

        try:
            assert _wait(members_running, 30.0)
            for domain, space in spaces.items():
                cut = inject('cut-link', domain)
                assert cut.returncode == 0 and space in cut.stdout, cut.stdout + cut.stderr
                assert [_link_up(s) for s in spaces.values()] == [
                    s != space for s in spaces.values()]
                restore = inject('restore-link', domain)
                assert restore.returncode == 0 and 'is up' in restore.stdout, restore.stderr
                assert all(_link_up(s) for s in spaces.values())
            # a domain with no member_2: which team is meant is unknown, so it refuses
            refused = inject('cut-link', idle_domain)
            assert refused.returncode == 1, refused.stdout + refused.stderr
            assert 'several network namespaces for member_2' in refused.stderr
            assert '--netns NAME' in refused.stderr
            assert all(_link_up(s) for s in spaces.values())
            # ... unless the namespace is named
            named = inject('cut-link', idle_domain, '--netns', team_b['member_2'])
            assert named.returncode == 0, named.stdout + named.stderr
            assert not _link_up(team_b['member_2']) and _link_up(team_a['member_2'])
            missing = inject('cut-link', idle_domain, '--netns', 'hrl-nosuch-member_2')
            assert missing.returncode == 1 and 'no network namespace named' in missing.stderr
        finally:
            processes.stop_all()  # before the namespaces go
