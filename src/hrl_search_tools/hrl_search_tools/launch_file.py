"""
Read a YAML launch file of ``ros2 launch`` (Jazzy) into the nodes it starts, without launch.

The PyPI wheels carry no ``launch`` package. This reader knows the subset our launch files
use, with the tags and attributes the Jazzy parsers (``launch``, ``launch_ros``) read:
``arg``, ``let``, ``node``, ``group``, ``push_ros_namespace``, ``include``, a node's
``param`` and ``remap``, ``if``/``unless`` on every action. It refuses anything else, and
what ``ros2 launch`` would refuse only at run time: a ``$(var X)`` used before X is
declared, an unknown substitution, an include of a file it cannot name, a condition that
is not true or false. It evaluates ``$(var)``, ``$(find-pkg-share)``, ``$(equals A B)``
and ``$(not-equals A B)`` (nested too); a value with another substitution stays unknown.
An action whose ``if`` is false (or ``unless`` true) is skipped, as ``ros2 launch`` skips
it. :meth:`LaunchNode.ros_args` is the command line ``ros2 launch`` gives a node, so
``scripts/demo.sh`` starts its team from the same file.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
import re
from typing import Any

from ament_index_python.packages import get_package_share_directory
import yaml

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


class LaunchFileError(ValueError):
    """A launch file that ``ros2 launch`` would refuse (or this reader cannot follow)."""


def _require(condition: bool, message: str) -> None:
    if not condition:
        raise LaunchFileError(message)


def _check_attributes(tag: str, entity: dict[str, Any], required: set[str],
                      optional: set[str]) -> None:
    keys = set(entity)
    _require(required <= keys, f'{tag} lacks {sorted(required - keys)}')
    unknown = keys - required - optional
    _require(not unknown, f'{tag} has unknown {sorted(unknown)}')


def _strings(value: Any) -> list[str]:
    if isinstance(value, str):
        return [value]
    if isinstance(value, list):
        return [s for item in value for s in _strings(item)]
    if isinstance(value, dict):
        return [s for item in value.values() for s in _strings(item)]
    return []


@dataclass
class LaunchNode:
    """A node the file starts: its attributes as written, namespace, params and remaps."""

    attributes: dict[str, Any]
    namespace: str
    param_files: list[str | None] = field(default_factory=list)
    params: list[tuple[str, str | None]] = field(default_factory=list)
    remaps: list[tuple[str | None, str | None]] = field(default_factory=list)
    """Evaluated when the file reached the node; None where a value cannot be known."""

    def ros_args(self) -> list[str]:
        """
        Return the node's arguments after ``--ros-args``, as ``ros2 launch`` sets them.

        Namespace and name, remaps, then the parameter files and the parameters in file
        order (a later one wins, as in ``ros2 launch``).

        :raises LaunchFileError: if a value cannot be known (another substitution).
        """
        args = ['-r', f'__ns:={self.namespace}'] if self.namespace != '/' else []
        if 'name' in self.attributes:
            args += ['-r', f'__node:={self.attributes["name"]}']
        for source, target in self.remaps:
            _require(source is not None and target is not None,
                     f'node {self.attributes["exec"]}: a remap cannot be known')
            args += ['-r', f'{source}:={target}']
        for path in self.param_files:
            _require(path is not None, f'node {self.attributes["exec"]}: a params file '
                     'cannot be known')
            args += ['--params-file', str(path)]
        for name, value in self.params:
            _require(value is not None, f'node {self.attributes["exec"]}: param {name} '
                     'cannot be known')
            args += ['-p', f'{name}:={value if value else repr("")}']
        return args


@dataclass
class LaunchFile:
    """
    One launch file walked in order: its arguments, nodes and includes.

    :param path: the ``.launch.yaml`` file.
    :param given: argument values, as ``ros2 launch`` takes them (``name:=value``).
    """

    path: Path
    given: dict[str, str] = field(default_factory=dict)
    args: dict[str, str | None] = field(default_factory=dict)
    values: dict[str, str] = field(default_factory=dict)
    nodes: list[LaunchNode] = field(default_factory=list)
    includes: list[tuple[Path, dict[str, str], str]] = field(default_factory=list)

    def __post_init__(self) -> None:
        """Read and check the file."""
        document = yaml.safe_load(self.path.read_text())
        _require(isinstance(document, dict) and list(document) == ['launch'],
                 f'{self.path.name}: the document must be one mapping, launch:')
        self.values.update(self.given)
        self._walk(document['launch'], [])

    def evaluate(self, text: str) -> str | None:
        """Return ``text`` with its substitutions made (innermost first), None if unknown."""
        unknown = False

        def substitute(match: re.Match[str]) -> str:
            nonlocal unknown
            kind, argument = match.group(1), match.group(2).strip()
            if kind == 'var' and argument in self.values:
                return self.values[argument]
            if kind == 'find-pkg-share':
                return get_package_share_directory(argument)
            operands = argument.split()
            if kind in ('equals', 'not-equals') and len(operands) == 2:
                return str((operands[0] == operands[1]) == (kind == 'equals')).lower()
            unknown = True
            return ''
        previous = None
        while text != previous and not unknown:
            previous, text = text, SUBSTITUTION.sub(substitute, text)
        return None if unknown else text

    def _active(self, entity: dict[str, Any]) -> bool:
        """Return False for an action its ``if``/``unless`` skips."""
        for key, runs_when in (('if', True), ('unless', False)):
            if key in entity:
                value = self.evaluate(str(entity[key]))
                _require(value is not None, f'{self.path.name}: {key} {entity[key]!r} '
                         'cannot be known')
                truth = str(value).strip().lower()
                _require(truth in ('true', 'false', '1', '0'),
                         f'{self.path.name}: {key} is {value!r}, not true or false')
                if (truth in ('true', '1')) != runs_when:
                    return False
        return True

    def _use(self, value: Any) -> None:
        for text in _strings(value):
            for kind, argument in SUBSTITUTION.findall(text):
                _require(kind in SUBSTITUTIONS, f'{self.path.name}: unknown $({kind})')
                name = argument.strip()
                _require(kind != 'var' or name in self.args or name in self.values,
                         f'{self.path.name}: $(var {name}) used before it is declared')

    def _walk(self, entities: Any, namespaces: list[str]) -> None:
        _require(isinstance(entities, list), f'{self.path.name}: expected a list of actions')
        for item in entities:
            _require(isinstance(item, dict) and len(item) == 1,
                     f'{self.path.name}: an action is a mapping of one tag: {item}')
            ((tag, entity),) = item.items()
            if tag == 'group' and isinstance(entity, list):
                self._walk(entity, list(namespaces))
                continue
            _require(tag in ACTIONS, f'{self.path.name}: unknown tag {tag!r}')
            _require(isinstance(entity, dict), f'{self.path.name}: {tag} must be a mapping')
            required, optional = ACTIONS[tag]
            _check_attributes(tag, entity, required, optional | CONDITIONS)
            self._use(entity)
            if self._active(entity):
                getattr(self, f'_on_{tag}')(entity, namespaces)

    def _on_arg(self, entity: dict[str, Any], namespaces: list[str]) -> None:
        default = entity.get('default')
        self.args[entity['name']] = None if default is None else str(default)
        if entity['name'] not in self.values and default is not None:
            value = self.evaluate(str(default))
            if value is not None:
                self.values[entity['name']] = value
        for choice in entity.get('choice', []):
            _check_attributes('choice', choice, {'value'}, set())

    def _on_let(self, entity: dict[str, Any], namespaces: list[str]) -> None:
        value = self.evaluate(str(entity['value']))
        _require(value is not None, f'{self.path.name}: let {entity["name"]} cannot be known')
        self.values[entity['name']] = str(value)

    def _on_group(self, entity: dict[str, Any], namespaces: list[str]) -> None:
        self._walk(entity.get('children', []), list(namespaces))

    def _on_push_ros_namespace(self, entity: dict[str, Any], namespaces: list[str]) -> None:
        namespaces.append(self.evaluate(str(entity['namespace'])) or '')

    def _on_node(self, entity: dict[str, Any], namespaces: list[str]) -> None:
        parts = [n.strip('/') for n in namespaces if n.strip('/')]
        node = LaunchNode(entity, '/' + '/'.join(parts))
        for param in entity.get('param', []):
            if 'from' in param:
                _check_attributes('param', param, {'from'}, {'allow_substs'})
                node.param_files.append(self.evaluate(str(param['from'])))
            else:
                _check_attributes('param', param, {'name'}, {'value', 'type', 'param'})
                _require(('value' in param) != ('param' in param),
                         f'{self.path.name}: param {param["name"]} needs value or param')
                node.params.append((param['name'], self.evaluate(str(param.get('value', '')))
                                    if 'value' in param else None))
        for remap in entity.get('remap', []):
            _check_attributes('remap', remap, {'from', 'to'}, set())
            node.remaps.append((self.evaluate(str(remap['from'])),
                                self.evaluate(str(remap['to']))))
        for env in entity.get('env', []):
            _check_attributes('env', env, {'name', 'value'}, set())
        self.nodes.append(node)

    def _on_include(self, entity: dict[str, Any], namespaces: list[str]) -> None:
        given = {}
        for argument in entity.get('arg', []):
            _check_attributes('include arg', argument, {'name', 'value'}, set())
            value = self.evaluate(str(argument['value']))
            given[argument['name']] = value if value is not None else ''
        path = self.evaluate(str(entity['file']))
        _require(path is not None, f'{self.path.name}: the included file cannot be known')
        parts = [n.strip('/') for n in namespaces if n.strip('/')]
        self.includes.append((Path(str(path)), given, '/' + '/'.join(parts)))

    def all_nodes(self) -> list[LaunchNode]:
        """Return the nodes of this file, then those of each file it includes (recursively)."""
        nodes = list(self.nodes)
        for path, given, namespace in self.includes:
            for node in LaunchFile(path, given).all_nodes():
                inner = f'{namespace.rstrip("/")}/{node.namespace.lstrip("/")}'
                nodes.append(replace(node, namespace=inner.rstrip('/') or '/'))
        return nodes
