"""The core's imports, read from its sources: no cycle, nothing of ROS, PyBullet or OpenCV."""

from pathlib import Path

from hrl_search_tools.import_graph import (core_dir, find_cycle, forbidden_imports,
                                           import_graph)


def test_the_core_has_no_import_cycle() -> None:
    inner, _ = import_graph(core_dir())
    assert 'hrl_search_core.leader.model' in inner
    assert find_cycle(inner) is None


def test_the_core_imports_no_ros_pybullet_opencv_or_ament() -> None:
    _, outer = import_graph(core_dir())
    assert 'numpy' in outer['hrl_search_core.solvers']
    assert forbidden_imports(outer) == {}


def test_a_model_never_imports_its_kernel_or_sampler() -> None:
    inner, _ = import_graph(core_dir())
    for model in ('leader', 'member'):
        imported = inner[f'hrl_search_core.{model}.model']
        assert not {f'hrl_search_core.{model}.kernel',
                    f'hrl_search_core.{model}.sampler'} & imported


def test_imports_inside_functions_and_cycles_are_found(tmp_path: Path) -> None:
    package = tmp_path / 'pkg'
    package.mkdir()
    (package / '__init__.py').write_text('')
    (package / 'a.py').write_text('from pkg import b\n')
    (package / 'b.py').write_text('def f():\n    import rclpy\n    from . import a\n')
    inner, outer = import_graph(package)
    assert inner['pkg.b'] == {'pkg', 'pkg.a'}
    assert find_cycle(inner) == ['pkg.a', 'pkg.b', 'pkg.a']
    assert forbidden_imports(outer) == {'pkg.b': {'rclpy'}}
