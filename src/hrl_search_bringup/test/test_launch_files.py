"""
The launch files follow the YAML format of ``ros2 launch`` (Jazzy) and name what exists.

There is no ``launch`` package among the PyPI wheels: ``hrl_search_tools.launch_file``
reads the subset we use with the tags and attributes of the Jazzy parsers and refuses the
rest. On top, these tests check what ``ros2 launch`` would find only at run time: each
node's executable is installed, each file a default names exists, each include names a
launch file of ours and only its arguments; and the team starts what the demo starts.
"""

from __future__ import annotations

from pathlib import Path
import re

from ament_index_python.packages import get_package_prefix, get_package_share_directory
from hrl_search_tools.launch_file import LaunchFile, LaunchFileError
import pytest

LAUNCH_DIR = Path(__file__).resolve().parents[1] / 'launch'
FILES = sorted(LAUNCH_DIR.glob('*.launch.yaml'))


def test_the_three_launch_files_are_there_and_installed() -> None:
    assert {p.name for p in FILES} == {'team.launch.yaml', 'member.launch.yaml',
                                       'leader.launch.yaml'}
    installed = Path(get_package_share_directory('hrl_search_bringup')) / 'launch'
    assert sorted(p.name for p in installed.glob('*.launch.yaml')) == [p.name for p in FILES]


@pytest.mark.parametrize('path', FILES, ids=lambda p: p.name)
def test_launch_file_follows_the_format_and_names_what_exists(path: Path) -> None:
    launch = LaunchFile(path)
    assert launch.all_nodes(), path.name
    for name, default in launch.args.items():
        if default is not None and default.startswith('$(find-pkg-share'):
            assert Path(launch.values[name]).is_file(), f'{path.name}: {name} = {default}'
    for node in launch.nodes:
        package, name = node.attributes['pkg'], node.attributes['exec']
        executable = Path(get_package_prefix(package)) / 'lib' / package / name
        assert executable.exists(), f'{path.name}: no executable {executable}'
    for included, given, _ in launch.includes:
        assert included.parent == Path(get_package_share_directory('hrl_search_bringup')) \
            / 'launch' and included.exists(), included
        unknown = set(given) - set(LaunchFile(included, given).args)
        assert not unknown, f'{included.name} has no argument {unknown}'


def test_team_starts_sim_leader_and_each_robot_in_its_namespace() -> None:
    team = LaunchFile(LAUNCH_DIR / 'team.launch.yaml', {'namespace': '/team_a'})
    started = [(n.attributes['pkg'], n.attributes['exec'], n.namespace)
               for n in team.all_nodes()]
    assert started == [('hrl_search_sim', 'sim', '/team_a'),
                       ('leader_node', 'leader', '/team_a'),
                       ('member_node', 'member', '/team_a/member_1'),
                       ('member_node', 'member', '/team_a/member_2'),
                       ('member_node', 'member', '/team_a/member_3')]
    # A second team on the domain needs its own clock (README): every node follows it.
    for node in team.all_nodes():
        assert {'from': '/clock', 'to': '$(var namespace)/clock'} in node.attributes['remap']


def test_member_remaps_its_camera() -> None:
    member = LaunchFile(LAUNCH_DIR / 'member.launch.yaml',
                        {'robot': 'scout', 'camera_topic': '/scout/front/image_raw'})
    (node,) = member.nodes
    assert node.namespace == '/scout'
    assert [(r['from'], member.evaluate(r['to'])) for r in node.attributes['remap']] == [
        ('camera/image_raw', '/scout/front/image_raw'), ('/clock', '/clock')]


@pytest.mark.parametrize('body, error', [
    ('- nodes: {pkg: leader_node, exec: leader}', "unknown tag 'nodes'"),
    ('- node: {pkg: leader_node, executable: leader}', 'node lacks'),
    ('- push_ros_namespace: {ns: a}', 'push_ros_namespace lacks'),
    ('- node: {pkg: leader_node, exec: leader, name: $(var who)}', 'used before'),
    ('- node: {pkg: leader_node, exec: leader, remap: [{from: a}]}', 'remap lacks'),
    ('- arg: {name: x, default: $(find-package-share leader_node)}', 'unknown $(find-package'),
])
def test_the_reader_refuses_what_ros2_launch_would(tmp_path: Path, body: str,
                                                   error: str) -> None:
    path = tmp_path / 'bad.launch.yaml'
    path.write_text('launch:\n' + body + '\n')
    with pytest.raises(LaunchFileError, match=re.escape(error)):
        LaunchFile(path)
