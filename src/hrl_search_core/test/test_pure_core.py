"""The core is pure: it imports with rclpy, pybullet and OpenCV unavailable."""

from pathlib import Path
import pkgutil
import subprocess
import sys

import hrl_search_core

MODULES = sorted(f'hrl_search_core.{m.name}'
                 for m in pkgutil.iter_modules([str(Path(hrl_search_core.__file__).parent)]))


def test_every_core_module_imports_without_ros_pybullet_or_opencv() -> None:
    code = ('import sys\n'
            "for blocked in ('rclpy', 'pybullet', 'cv2'):\n"
            '    sys.modules[blocked] = None\n'
            'import importlib\n'
            f'for name in {MODULES!r}:\n'
            '    importlib.import_module(name)\n')
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_the_module_list_is_not_empty() -> None:
    assert 'hrl_search_core.building' in MODULES
