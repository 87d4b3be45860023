"""Every tool refuses a building file it cannot read or parse: exit 2, the line and the reason."""

import importlib

import pytest

TOOLS = ['mission_bench', 'live_bench', 'fault_bench', 'qtable_save_bench', 'measure_sensor']
BAD = """\
name: twice
grid: |
  1.1 1.2 2.1 2.2
doors: [[[1, 2], [2, 1]]]
goals: 2
survivors: [[1, 2], [1, 2]]
robots:
  - {name: a, start: [1, 1]}
"""


@pytest.mark.parametrize('tool', TOOLS)
def test_a_malformed_building_is_a_usage_error(tool, tmp_path, capsys):
    path = tmp_path / 'twice.yaml'
    path.write_text(BAD)
    main = importlib.import_module(f'hrl_search_tools.{tool}').main
    with pytest.raises(SystemExit) as ended:
        main(['--building', str(path)])
    assert ended.value.code == 2
    err = capsys.readouterr().err
    assert f'error: --building: {path}:6: survivor [1, 2] is listed twice' in err
    assert 'Traceback' not in err
    assert list(tmp_path.iterdir()) == [path]  # nothing started, nothing written


@pytest.mark.parametrize('tool', TOOLS)
def test_a_missing_building_is_a_usage_error(tool, tmp_path, capsys):
    main = importlib.import_module(f'hrl_search_tools.{tool}').main
    with pytest.raises(SystemExit) as ended:
        main(['--building', str(tmp_path / 'none.yaml')])
    assert ended.value.code == 2
    assert 'none.yaml' in capsys.readouterr().err
