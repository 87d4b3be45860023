"""
The import graph of a Python package, read from its sources: ``scripts/import_graph.sh``.

Every ``import`` and ``from ... import`` is found with :mod:`ast`, at module level and
inside functions (and under ``if TYPE_CHECKING:``), so an import that only runs later
counts too. An edge goes to the module named, not to its parent packages (whose
``__init__`` Python runs first but which only re-export). Prints, per module, the
project modules it imports and the outside top-level packages; with ``--check``, exits
1 if the core has an import cycle or imports a forbidden package
(:data:`FORBIDDEN`), naming each.
"""

from __future__ import annotations

import argparse
import ast
from pathlib import Path
import sys

FORBIDDEN = ('rclpy', 'pybullet', 'cv2', 'ament')
"""Top-level packages the core must not import (``ament`` covers every ``ament_*``)."""
ALLOWED: dict[str, str] = {}
"""Known exceptions, each with the package it still imports: none (``node_help`` moved to
the ROS-side package ``hrl_search_ros``)."""


def module_files(package_dir: Path) -> dict[str, Path]:
    """
    Return every module of a package by its dotted name.

    :param package_dir: the package's directory (the one holding ``__init__.py``).
    :return: ``{'pkg.sub.mod': path}``; a package's own name maps to its ``__init__.py``.
    """
    root = package_dir.parent
    modules = {}
    for path in sorted(package_dir.rglob('*.py')):
        parts = list(path.relative_to(root).with_suffix('').parts)
        if parts[-1] == '__init__':
            parts.pop()
        modules['.'.join(parts)] = path
    return modules


def _imported_names(module: str, path: Path) -> set[str]:
    """Return the dotted names a module's sources import, relative imports resolved."""
    tree = ast.parse(path.read_text(), filename=str(path))
    is_package = path.name == '__init__.py'
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ''
            if node.level:
                parent = module.split('.')
                parent = parent[:len(parent) - node.level + (1 if is_package else 0)]
                base = '.'.join(parent + ([base] if base else []))
            names.add(base)
            # ``from pkg import mod`` imports the module pkg.mod if there is one.
            names.update(f'{base}.{alias.name}' for alias in node.names)
    return names


def import_graph(package_dir: Path) -> tuple[dict[str, set[str]], dict[str, set[str]]]:
    """
    Read a package's imports.

    :param package_dir: the package's directory.
    :return: (module -> project modules it imports, module -> outside top-level packages).
    """
    modules = module_files(package_dir)
    project = package_dir.name
    inner: dict[str, set[str]] = {}
    outer: dict[str, set[str]] = {}
    for module, path in modules.items():
        names = _imported_names(module, path)
        inner[module] = {n for n in names if n in modules and n != module}
        outer[module] = {n.split('.')[0] for n in names
                         if n and n.split('.')[0] not in (project, '__future__')}
    return inner, outer


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """
    Return one import cycle, as modules from the first back to it, or None.

    :param graph: module -> modules it imports.
    :return: e.g. ``['a', 'b', 'a']``, or None if the graph has no cycle.
    """
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None


def forbidden_imports(outer: dict[str, set[str]]) -> dict[str, set[str]]:
    """
    Return the forbidden packages each module imports, beyond :data:`ALLOWED`.

    :param outer: module -> outside top-level packages.
    :return: module -> forbidden packages; empty if the core is pure.
    """
    found = {}
    for module, packages in outer.items():
        bad = {p for p in packages if p.startswith(FORBIDDEN)} - {ALLOWED.get(module, '')}
        if bad:
            found[module] = bad
    return found


def core_dir() -> Path:
    """Return the source directory of ``hrl_search_core`` (the installed one links to it)."""
    import hrl_search_core

    return Path(hrl_search_core.__file__).resolve().parent


def main(argv: list[str] | None = None) -> int:
    """
    Print the core's import graph; with ``--check``, fail on a cycle or a forbidden import.

    :param argv: command-line arguments.
    :return: exit status.
    """
    parser = argparse.ArgumentParser(
        prog='import_graph.sh',
        description='Print the import graph of hrl_search_core (or another package '
                    'directory): per module, the project modules and outside packages '
                    'it imports, anywhere in its source.')
    parser.add_argument('package_dir', nargs='?', type=Path, default=None,
                        help='package directory (default: hrl_search_core)')
    parser.add_argument('--check', action='store_true',
                        help='exit 1 on an import cycle or a forbidden import')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    inner, outer = import_graph(args.package_dir or core_dir())
    for module in sorted(inner):
        print(f'{module}')
        print(f'  imports: {", ".join(sorted(inner[module])) or "-"}')
        print(f'  outside: {", ".join(sorted(outer[module])) or "-"}')
    cycle = find_cycle(inner)
    bad = forbidden_imports(outer)
    print(f'cycle: {" -> ".join(cycle) if cycle else "none"}')
    print(f'forbidden: {bad or "none"}')
    return 1 if args.check and (cycle or bad) else 0


if __name__ == '__main__':
    sys.exit(main())
