"""
The launch files follow the YAML format of ``ros2 launch`` (Jazzy) and name what exists.

There is no ``launch`` package among the PyPI wheels, so this is a validator of the subset we
use, with the tags and attributes the Jazzy parsers read (``launch`` and ``launch_ros``:
``arg``, ``let``, ``node``, ``group``, ``push_ros_namespace``, ``include``, ``param``,
``remap``; ``if``/``unless`` on every action). It also checks what ``ros2 launch`` would find
only at run time: each ``$(var X)`` is declared before it is used, each node's executable
is installed, each file a default names exists, each include names a launch file of ours
and only its arguments.
"""

from __future__ import annotations

from pathlib import Path
import re
from typing import Any

from ament_index_python.packages import get_package_prefix, get_package_share_directory
import pytest
import yaml

LAUNCH_DIR = Path(__file__).resolve().parents[1] / 'launch'
FILES = sorted(LAUNCH_DIR.glob('*.launch.yaml'))
CONDITIONS = {'if', 'unless'}
# Tag -> (required attributes, optional attributes), as the Jazzy parsers read them.
ACTIONS: dict[str, tuple[set[str], set[str]]] = {
    'arg': ({'name'}, {'default', 'description', 'choice'}),
    'let': ({'name', 'value'}, set()),
    'node': ({'exec'}, {'pkg', 'name', 'namespace', 'output', 'args', 'ros_args', 'exec_name',
                        'launch-prefix', 'respawn', 'respawn_delay', 'emulate_tty', 'env',
                        'param', 'remap', 'cwd', 'sigterm_timeout', 'sigkill_timeout'}),
    'group': (set(), {'scoped', 'forwarding', 'keep', 'children'}),
    'push_ros_namespace': ({'namespace'}, set()),
    'include': ({'file'}, {'arg'}),
}
SUBSTITUTIONS = {'var', 'find-pkg-share', 'find-pkg-prefix', 'env', 'eval', 'dirname',
                 'not-equals', 'equals', 'not', 'and', 'or', 'anon'}
SUBSTITUTION = re.compile(r'\$\(([\w-]+)\s*([^()]*)\)')


def _check_attributes(tag: str, entity: dict[str, Any], required: set[str],
                      optional: set[str]) -> None:
    keys = set(entity)
    assert required <= keys, f'{tag} lacks {required - keys}'
    assert keys <= required | optional, f'{tag} has unknown {keys - required - optional}'


def _strings(value: Any) -> list[str]:
    if isinstance(value, str):
        return [value]
    if isinstance(value, list):
        return [s for item in value for s in _strings(item)]
    if isinstance(value, dict):
        return [s for item in value.values() for s in _strings(item)]
    return []


class LaunchFile:
    """One launch file walked in order: its arguments, nodes and includes."""

    def __init__(self, path: Path, given: dict[str, str] | None = None) -> None:
        document = yaml.safe_load(path.read_text())
        assert isinstance(document, dict) and list(document) == ['launch'], path.name
        self.path = path
        self.args: dict[str, str | None] = {}
        self.values: dict[str, str] = dict(given or {})
        self.nodes: list[dict[str, Any]] = []
        self.includes: list[tuple[Path, dict[str, str]]] = []
        self._walk(document['launch'], [])

    def evaluate(self, text: str) -> str | None:
        """Return ``text`` with var and find-pkg-share substituted, None if it cannot be."""
        unknown = False

        def substitute(match: re.Match[str]) -> str:
            nonlocal unknown
            kind, argument = match.group(1), match.group(2).strip()
            if kind == 'var' and argument in self.values:
                return self.values[argument]
            if kind == 'find-pkg-share':
                return get_package_share_directory(argument)
            unknown = True
            return ''
        result = SUBSTITUTION.sub(substitute, text)
        return None if unknown else result

    def _use(self, value: Any) -> None:
        for text in _strings(value):
            for kind, argument in SUBSTITUTION.findall(text):
                assert kind in SUBSTITUTIONS, f'{self.path.name}: unknown $({kind})'
                if kind == 'var':
                    assert argument.strip() in self.args or argument.strip() in self.values, \
                        f'{self.path.name}: $(var {argument}) used before it is declared'

    def _walk(self, entities: Any, namespaces: list[str]) -> None:
        assert isinstance(entities, list), f'{self.path.name}: expected a list of actions'
        for item in entities:
            assert isinstance(item, dict) and len(item) == 1, f'{self.path.name}: {item}'
            ((tag, entity),) = item.items()
            if tag == 'group' and isinstance(entity, list):
                self._walk(entity, list(namespaces))
                continue
            assert tag in ACTIONS, f'{self.path.name}: unknown tag {tag!r}'
            assert isinstance(entity, dict), f'{self.path.name}: {tag} must be a mapping'
            required, optional = ACTIONS[tag]
            _check_attributes(tag, entity, required, optional | CONDITIONS)
            self._use(entity)
            getattr(self, f'_on_{tag}')(entity, namespaces)

    def _on_arg(self, entity: dict[str, Any], namespaces: list[str]) -> None:
        default = entity.get('default')
        self.args[entity['name']] = default
        if entity['name'] not in self.values and default is not None:
            value = self.evaluate(str(default))
            if value is not None:
                self.values[entity['name']] = value
        for choice in entity.get('choice', []):
            _check_attributes('choice', choice, {'value'}, set())

    def _on_let(self, entity: dict[str, Any], namespaces: list[str]) -> None:
        value = self.evaluate(str(entity['value']))
        assert value is not None, f'{self.path.name}: let {entity["name"]} cannot be known'
        self.values[entity['name']] = value

    def _on_group(self, entity: dict[str, Any], namespaces: list[str]) -> None:
        self._walk(entity.get('children', []), list(namespaces))

    def _on_push_ros_namespace(self, entity: dict[str, Any], namespaces: list[str]) -> None:
        namespaces.append(self.evaluate(str(entity['namespace'])) or '')

    def _on_node(self, entity: dict[str, Any], namespaces: list[str]) -> None:
        for param in entity.get('param', []):
            if 'from' in param:
                _check_attributes('param', param, {'from'}, {'allow_substs'})
            else:
                _check_attributes('param', param, {'name'}, {'value', 'type', 'param'})
                assert ('value' in param) != ('param' in param), param
        for remap in entity.get('remap', []):
            _check_attributes('remap', remap, {'from', 'to'}, set())
        for env in entity.get('env', []):
            _check_attributes('env', env, {'name', 'value'}, set())
        namespace = '/'.join(n.strip('/') for n in namespaces if n.strip('/'))
        self.nodes.append({**entity, 'resolved_namespace': '/' + namespace})

    def _on_include(self, entity: dict[str, Any], namespaces: list[str]) -> None:
        given = {}
        for argument in entity.get('arg', []):
            _check_attributes('include arg', argument, {'name', 'value'}, set())
            value = self.evaluate(str(argument['value']))
            given[argument['name']] = value if value is not None else ''
        path = self.evaluate(str(entity['file']))
        assert path is not None, f'{self.path.name}: include file cannot be known'
        self.includes.append((Path(path), given))


def test_the_three_launch_files_are_there_and_installed() -> None:
    assert {p.name for p in FILES} == {'team.launch.yaml', 'member.launch.yaml',
                                       'leader.launch.yaml'}
    installed = Path(get_package_share_directory('hrl_search_bringup')) / 'launch'
    assert sorted(p.name for p in installed.glob('*.launch.yaml')) == [p.name for p in FILES]


@pytest.mark.parametrize('path', FILES, ids=lambda p: p.name)
def test_launch_file_follows_the_format_and_names_what_exists(path: Path) -> None:
    launch = LaunchFile(path)
    assert launch.nodes, path.name
    for name, default in launch.args.items():
        if default is not None and str(default).startswith('$(find-pkg-share'):
            assert Path(launch.values[name]).is_file(), f'{path.name}: {name} = {default}'
    for node in launch.nodes:
        executable = Path(get_package_prefix(node['pkg'])) / 'lib' / node['pkg'] / node['exec']
        assert executable.exists(), f'{path.name}: no executable {executable}'
    for included, given in launch.includes:
        assert included.parent == Path(get_package_share_directory('hrl_search_bringup')) \
            / 'launch' and included.exists(), included
        declared = LaunchFile(LAUNCH_DIR / included.name, given).args
        unknown = set(given) - set(declared)
        assert not unknown, f'{included.name} has no argument {unknown}'


def test_team_starts_sim_leader_and_each_robot_in_its_namespace() -> None:
    team = LaunchFile(LAUNCH_DIR / 'team.launch.yaml', {'namespace': '/team_a'})
    nodes = [(n['pkg'], n['exec'], n['resolved_namespace']) for n in team.nodes]
    assert nodes == [('hrl_search_sim', 'sim', '/team_a')]
    started = []
    for included, given in team.includes:
        for node in LaunchFile(LAUNCH_DIR / included.name, given).nodes:
            started.append((node['pkg'], node['exec'], node['resolved_namespace']))
    assert started == [('leader_node', 'leader', '/team_a'),
                       ('member_node', 'member', '/team_a/member_1'),
                       ('member_node', 'member', '/team_a/member_2'),
                       ('member_node', 'member', '/team_a/member_3')]


def test_member_remaps_its_camera() -> None:
    member = LaunchFile(LAUNCH_DIR / 'member.launch.yaml',
                        {'robot': 'scout', 'camera_topic': '/scout/front/image_raw'})
    (node,) = member.nodes
    assert node['resolved_namespace'] == '/scout'
    assert [(r['from'], member.evaluate(r['to'])) for r in node['remap']] == [
        ('camera/image_raw', '/scout/front/image_raw')]


@pytest.mark.parametrize('body, error', [
    ('- nodes: {pkg: leader_node, exec: leader}', "unknown tag 'nodes'"),
    ('- node: {pkg: leader_node, executable: leader}', 'node lacks'),
    ('- push_ros_namespace: {ns: a}', 'push_ros_namespace lacks'),
    ('- node: {pkg: leader_node, exec: leader, name: $(var who)}', 'used before'),
    ('- node: {pkg: leader_node, exec: leader, remap: [{from: a}]}', 'remap lacks'),
    ('- arg: {name: x, default: $(find-package-share leader_node)}', 'unknown $(find-package'),
])
def test_the_validator_refuses_what_ros2_launch_would(tmp_path: Path, body: str,
                                                      error: str) -> None:
    path = tmp_path / 'bad.launch.yaml'
    path.write_text('launch:\n' + body + '\n')
    with pytest.raises(AssertionError, match=re.escape(error)):
        LaunchFile(path)
