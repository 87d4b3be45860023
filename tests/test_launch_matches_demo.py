"""
scripts/demo.sh starts its team from the bringup package's team launch file.

The demo reads ``team.launch.yaml`` (:func:`hrl_search_tools.mission_run.team_processes`)
with the mission's launch arguments, so every demo runs the file ``ros2 launch`` runs: the
same executables, namespaces and command lines (remaps, parameter files, parameters), one
member per robot of the building (``robot_4:=none`` drops the fourth), up to eight.
"""

from __future__ import annotations

from pathlib import Path

from hrl_search_core.building import default_building_path, load_building
from hrl_search_tools import mission_run
from hrl_search_tools.launch_file import LaunchFile, LaunchFileError
import pytest


def _launched(path: Path, given: dict[str, str]) -> list[tuple[str, str, str, list[str]]]:
    return [(n.attributes['pkg'], n.attributes['exec'], n.namespace, n.ros_args())
            for n in LaunchFile(path, given).all_nodes()]


def _started(processes: list[mission_run.TeamProcess]) -> list[tuple[str, str, str, list[str]]]:
    started = []
    for process in processes:
        executable = Path(process.command[0])
        assert process.command[1] == '--ros-args'
        namespace = next((arg.split(':=', 1)[1] for arg in process.command
                          if arg.startswith('__ns:=')), '/')
        started.append((executable.parent.name, executable.name, namespace,
                        process.command[2:]))
    return started


CROWD = Path(__file__).parents[1] / 'src' / 'hrl_search_core' / 'test' / 'buildings' / \
    'crowd.yaml'


@pytest.mark.parametrize('building_file, policy', [
    (str(default_building_path()), 'q_learning'),
    (str(Path(default_building_path()).with_name('large.yaml')), 'mdp'),
    (str(CROWD), 'greedy')])  # six robots, too many for the leader MDP
def test_the_demo_starts_what_the_team_launch_file_says(tmp_path: Path, building_file: str,
                                                        policy: str) -> None:
    building = load_building(building_file)
    options = mission_run.parse_args(['--seed', '3', '--real-time-factor', '1.5',
                                      '--leader-policy', policy])
    processes = mission_run.team_processes(building, options, building_file,
                                           tmp_path / 'cache', tmp_path / 'run')
    key = str(mission_run.team_key())
    robots = {f'robot_{k}': 'none' for k in range(1, 9)}
    robots.update({f'robot_{k}': name for k, name in enumerate(building.robot_names, 1)})
    given = {**robots, 'building_file': building_file, 'seed': '3', 'real_time_factor': '1.5',
             'cache_dir': str(tmp_path / 'cache'), 'team_key_file': key,
             'qtable_dir': str(tmp_path / 'cache' / 'qtables' / building.name),
             'leader_policy': policy}
    launched = _launched(mission_run.team_launch_file(), given)
    assert _started(processes) == launched
    members = [p for p in processes if Path(p.command[0]).name == 'member']
    assert [p.name for p in members] == building.robot_names
    assert [p.log_path for p in processes] == [tmp_path / 'run' / f'{p.name}.log'
                                               for p in processes]
    # What the mission needs reaches the nodes as the file's parameters.
    for member in members:
        line = ' '.join(member.command)
        for value in (f'building_file:={building_file}', f'team_key_file:={key}', 'seed:=3',
                      f'qtable_dir:={tmp_path}/cache/qtables/{building.name}',
                      'use_sim_time:=true', f'__ns:=/{member.name}', '--params-file'):
            assert value in line, (value, line)
    sim = next(p for p in processes if p.name == 'sim')
    assert 'real_time_factor:=1.5' in sim.command
    leader = next(p for p in processes if p.name == 'leader')
    assert f'policy:={policy}' in leader.command


def test_a_team_namespace_reaches_every_node_and_the_clock(tmp_path: Path) -> None:
    options = mission_run.parse_args([])
    processes = mission_run.team_processes(load_building(), options, '', tmp_path, tmp_path,
                                           ns='/team_a')
    for process in processes:
        assert any(arg.startswith('__ns:=/team_a') for arg in process.command), process
        assert '/clock:=/team_a/clock' in process.command, process


def test_a_building_with_more_robots_than_the_file_names_is_refused(tmp_path: Path) -> None:
    text = Path(default_building_path()).with_name('large.yaml').read_text()
    starts = ([1, 2], [1, 4], [1, 6], [2, 3], [2, 4])  # none burning, none taken
    more = ''.join(f'\n  - {{name: member_{k}, start: {start}}}'
                   for k, start in enumerate(starts, 5))
    nine = tmp_path / 'nine.yaml'
    nine.write_text(text.replace('robots:', f'robots:{more}', 1))
    building = load_building(nine)
    if len(building.robot_names) != 9:
        pytest.fail(f'the test building has {building.robot_names}')
    with pytest.raises(LaunchFileError, match='at most 8 robots'):
        mission_run.team_processes(building, mission_run.parse_args([]), str(nine), tmp_path,
                                   tmp_path)
