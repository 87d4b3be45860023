"""
The interface package builds with BUILD_TESTING=ON, with or without the ament linters.

A user who builds the workspace with testing on (colcon's default) may have none of the
ament_cmake linters that rosidl's ADD_LINTER_TESTS requires; CMake's
``CMAKE_DISABLE_FIND_PACKAGE_<name>`` makes them absent here. The build goes to a temporary
build and install base, away from ros_ws.
"""

from __future__ import annotations

import os
from pathlib import Path
import subprocess
import sys

from harness import ROOT

LINTERS = ['ament_cmake_cppcheck', 'ament_cmake_cpplint', 'ament_cmake_flake8',
           'ament_cmake_pep257', 'ament_cmake_uncrustify']
VENV = ROOT / 'ros_ws' / 'venv'


def _run(command: list[str], cwd: Path, env: dict[str, str]) -> str:
    result = subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True,
                            timeout=600)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return result.stdout


def test_interfaces_build_with_testing_on_and_no_linters(tmp_path: Path) -> None:
    env = dict(os.environ)
    env['CMAKE_PREFIX_PATH'] = os.pathsep.join(
        p for p in [str(VENV), env.get('CMAKE_PREFIX_PATH', '')] if p)
    build, install = tmp_path / 'build', tmp_path / 'install'
    absent = [f'-DCMAKE_DISABLE_FIND_PACKAGE_{linter}=ON' for linter in LINTERS]
    _run([str(Path(sys.executable).parent / 'colcon'), '--log-base', str(tmp_path / 'log'),
          'build', '--base-paths', 'src/hrl_search_msgs', '--build-base', str(build),
          '--install-base', str(install), '--event-handlers', 'console_direct+',
          '--cmake-args', '-DBUILD_TESTING=ON', f'-DPython3_EXECUTABLE={sys.executable}',
          *absent], ROOT, env)
    generated = install / 'hrl_search_msgs' / 'lib'
    assert list(generated.rglob('hrl_search_msgs/msg/_heartbeat.py'))
    assert list(generated.rglob('hrl_search_msgs/srv/_inject_fault.py'))
    package_build = build / 'hrl_search_msgs'
    assert 'cppcheck' not in _run(['ctest', '-N'], package_build, env)

    # The same build with the linters present registers their tests.
    _run(['cmake', str(package_build),
          *[f'-DCMAKE_DISABLE_FIND_PACKAGE_{linter}=OFF' for linter in LINTERS]],
         package_build, env)
    tests = _run(['ctest', '-N'], package_build, env)
    assert 'cppcheck' in tests and 'flake8' in tests, tests
