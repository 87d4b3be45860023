"""
Packaging checks: what ``rosdep`` and an outer colcon workspace see of the repository.

Every module a package imports (its own Python files, read with ``ast`` so an import inside
a function counts) is declared in its package.xml with its rosdep key, and nothing
declared at run time goes unused; each package.xml names the license of the root LICENSE;
the venv, build, install and log folders are hidden from colcon's crawl.
"""

from __future__ import annotations

import argparse
import ast
from pathlib import Path
import sys
import xml.etree.ElementTree as ElementTree

from colcon_core.package_discovery import add_package_discovery_arguments, discover_packages
from colcon_core.package_identification import get_package_identification_extensions
import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE_DIRS = sorted(p.parent for p in [*ROOT.glob('src/*/package.xml'),
                                         ROOT / 'sim' / 'package.xml'])

# Top-level Python module -> its rosdep key. ROS packages are their own keys (the
# message packages, rclpy, ament_index_python, the workspace's packages) and need no
# entry; a third-party module missing here fails the test, so a new import is a decision.
# The two mcap keys follow the `-pip` convention of rosdep's python.yaml; a rosdep that
# lacks them is served by `pip install -r ros_ws/requirements.txt`.
ROSDEP_KEYS = {
    'cv2': 'python3-opencv',
    'hypothesis': 'python3-hypothesis',
    'mcap': 'python3-mcap-pip',
    'mcap_ros2': 'python3-mcap-ros2-support-pip',
    'numpy': 'python3-numpy',
    'pybullet': 'python3-pybullet-pip',
    'pybullet_utils': 'python3-pybullet-pip',
    'pytest': 'python3-pytest',
    'yaml': 'python3-yaml',
}
ROS_MODULES = {'ament_flake8', 'ament_index_python', 'ament_pep257', 'launch', 'launch_ros',
               'rclpy', 'rosidl_runtime_py'}
# Installed by colcon itself, never a dependency of a package's code.
BUILD_ONLY = {'setuptools'}
# Imported inside a function by an optional feature only, installed on demand from
# ros_ws/requirements-bench.txt: the benchmark's reference solver (scripts/bench.sh).
OPTIONAL = {'mdptoolbox', 'scipy'}
# Run dependencies no import shows: packages whose executables a package starts by name,
# and what runs a package's launch files.
STARTS = {'hrl_search_tools': {'hrl_search_sim', 'leader_node', 'member_node'},
          'hrl_search_bringup': {'hrl_search_sim', 'leader_node', 'member_node', 'launch_ros',
                                 'launch_yaml', 'ros2launch'}}
RUN_KINDS = ('depend', 'exec_depend', 'build_export_depend')
TEST_KINDS = ('test_depend',)


def _is_ros_package_name(module: str) -> bool:
    return (module in ROS_MODULES or module.endswith(('_msgs', '_interfaces'))
            or module in {_package_name(d) for d in PACKAGE_DIRS})


def _package_name(package_dir: Path) -> str:
    name = ElementTree.parse(package_dir / 'package.xml').getroot().findtext('name')
    assert name, package_dir
    return name


def _dependencies(package_dir: Path, kinds: tuple[str, ...]) -> set[str]:
    root = ElementTree.parse(package_dir / 'package.xml').getroot()
    return {(element.text or '').strip() for kind in kinds for element in root.iter(kind)}


def _imported_modules(files: list[Path]) -> set[str]:
    modules: set[str] = set()
    for path in files:
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                modules.update(alias.name.split('.')[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
                modules.add(node.module.split('.')[0])
    return modules - set(sys.stdlib_module_names) - {'__future__'} - BUILD_ONLY - OPTIONAL


def _keys(package_dir: Path, modules: set[str]) -> dict[str, str]:
    """Map each imported module to its rosdep key; fail on a module of no known key."""
    own = _package_name(package_dir)
    keys = {}
    for module in sorted(modules - {own}):
        if module in ROSDEP_KEYS:
            keys[module] = ROSDEP_KEYS[module]
        else:
            assert _is_ros_package_name(module), (
                f'{own} imports {module!r}: add its rosdep key to ROSDEP_KEYS in {__file__}')
            keys[module] = module
    return keys


def _python_files(package_dir: Path) -> tuple[list[Path], list[Path]]:
    """Return the package's code files and its test files (setup.py is neither)."""
    files = [p for p in package_dir.rglob('*.py')
             if p.name != 'setup.py' and '.egg-info' not in str(p)]
    tests = [p for p in files if 'test' in p.relative_to(package_dir).parts[:1]]
    return [p for p in files if p not in tests], tests


def _python_packages() -> list[Path]:
    return [d for d in PACKAGE_DIRS if (d / 'setup.py').exists()]


def test_every_package_is_found() -> None:
    names = {_package_name(d) for d in PACKAGE_DIRS}
    assert {'hrl_search_bringup', 'hrl_search_core', 'hrl_search_msgs', 'hrl_search_sim', 'hrl_search_tools',
            'leader_node', 'member_node'} <= names


@pytest.mark.parametrize('package_dir', _python_packages(), ids=lambda d: d.name)
def test_code_imports_are_run_dependencies(package_dir: Path) -> None:
    code, _ = _python_files(package_dir)
    declared = _dependencies(package_dir, RUN_KINDS)
    keys = _keys(package_dir, _imported_modules(code))
    keys.update({name: name for name in STARTS.get(_package_name(package_dir), set())})
    missing = {module: key for module, key in keys.items() if key not in declared}
    assert not missing, f'{package_dir.name}/package.xml lacks <exec_depend> for {missing}'


@pytest.mark.parametrize('package_dir', _python_packages(), ids=lambda d: d.name)
def test_test_imports_are_declared(package_dir: Path) -> None:
    _, tests = _python_files(package_dir)
    declared = _dependencies(package_dir, RUN_KINDS + TEST_KINDS)
    keys = _keys(package_dir, _imported_modules(tests))
    missing = {module: key for module, key in keys.items() if key not in declared}
    assert not missing, f'{package_dir.name}/package.xml lacks <test_depend> for {missing}'


@pytest.mark.parametrize('package_dir', _python_packages(), ids=lambda d: d.name)
def test_no_unused_run_dependency(package_dir: Path) -> None:
    code, _ = _python_files(package_dir)
    used = set(_keys(package_dir, _imported_modules(code)).values())
    used |= STARTS.get(_package_name(package_dir), set())
    unused = _dependencies(package_dir, RUN_KINDS) - used
    assert not unused, f'{package_dir.name}/package.xml declares unused {sorted(unused)}'


def test_buildings_install_under_share_and_stay_package_data() -> None:
    from ament_index_python.packages import get_package_share_directory
    from hrl_search_core import building

    sources = sorted(p.name for p in (ROOT / 'src' / 'hrl_search_core' / 'hrl_search_core'
                                      / 'buildings').glob('*.yaml'))
    share = Path(get_package_share_directory('hrl_search_core')) / 'buildings'
    assert 'paper.yaml' in sources
    assert sorted(p.name for p in share.glob('*.yaml')) == sources
    for name in sources:
        assert building.embedded_building_path(Path(name).stem).read_text() \
            == (share / name).read_text()


def test_license_file_and_every_package_xml() -> None:
    text = (ROOT / 'LICENSE').read_text()
    assert 'Apache License' in text and 'Version 2.0, January 2004' in text
    assert 'END OF TERMS AND CONDITIONS' in text
    for package_dir in PACKAGE_DIRS:
        root = ElementTree.parse(package_dir / 'package.xml').getroot()
        assert [e.text for e in root.iter('license')] == ['Apache-2.0'], package_dir.name


def test_colcon_crawl_of_the_clone_finds_only_our_packages() -> None:
    """An outer workspace crawling the clone (venv, build, install included) sees no copies."""
    for folder in ('venv', 'build', 'install', 'log'):
        if (ROOT / 'ros_ws' / folder).exists():
            assert (ROOT / 'ros_ws' / folder / 'COLCON_IGNORE').exists(), folder
    # colcon's own discovery, as `colcon build --base-paths <clone>` runs it (the wheels
    # have no `colcon list` verb). Without the venv's marker it finds over a hundred.
    parser = argparse.ArgumentParser()
    add_package_discovery_arguments(parser)
    found = discover_packages(parser.parse_args(['--base-paths', str(ROOT)]),
                              get_package_identification_extensions())
    assert sorted(p.name for p in found) == sorted(_package_name(d) for d in PACKAGE_DIRS)
