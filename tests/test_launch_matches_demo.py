"""
The team launch file starts the processes scripts/demo.sh starts.

Same executables, same namespaces, one member per robot of the (default) building. The
demo does not read the launch file yet (it builds its own command lines, with the mission's
cache and log paths); this test keeps the two from drifting apart.
"""

from __future__ import annotations

from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from hrl_search_core.building import load_building
from hrl_search_tools import mission_run
from hrl_search_tools.launch_file import LaunchFile


def _demo_processes(tmp_path: Path) -> list[tuple[str, str, str]]:
    processes = mission_run.team_processes(load_building(), mission_run.parse_args([]), '',
                                           tmp_path / 'cache', tmp_path / 'run')
    started = []
    for process in processes:
        executable = Path(process.command[0])
        namespace = next((arg.split(':=', 1)[1] for arg in process.command
                          if arg.startswith('__ns:=')), '/')
        started.append((executable.parent.name, executable.name, namespace))
    return started


def test_team_launch_starts_what_the_demo_starts(tmp_path: Path) -> None:
    team = LaunchFile(Path(get_package_share_directory('hrl_search_bringup')) / 'launch'
                      / 'team.launch.yaml')
    launched = [(n.attributes['pkg'], n.attributes['exec'], n.namespace)
                for n in team.all_nodes()]
    assert sorted(launched) == sorted(_demo_processes(tmp_path))
    robots = {n.namespace.strip('/') for n in team.all_nodes()
              if n.attributes['pkg'] == 'member_node'}
    assert robots == set(load_building().robot_names)
