"""Lint this package with ament_flake8, the ROS 2 house profile."""

from pathlib import Path

from ament_flake8.main import main_with_errors
import pytest

PACKAGE_DIR = Path(__file__).resolve().parents[1]


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8() -> None:
    """The package passes ament_flake8."""
    rc, errors = main_with_errors(argv=[str(PACKAGE_DIR)])
    assert rc == 0, f'Found {len(errors)} code style errors / warnings:\n' + '\n'.join(errors)
