"""Tests of Q-table files: round trip, refusal, torn-write safety."""

from hrl_search_core import qtable_io
from hrl_search_core.qtable_io import load_qtable, QTableError, save_qtable
import numpy as np
import pytest


def test_round_trip(tmp_path):
    q = np.arange(12, dtype=float).reshape(4, 3)
    path = tmp_path / 'q.npz'
    save_qtable(path, q, 'leader', {'n_agents': 3}, {'gamma': 0.9})
    loaded = load_qtable(path, 'leader', {'n_agents': 3, 'n_states': 4})
    np.testing.assert_array_equal(loaded.q, q)
    assert loaded.params == {'gamma': 0.9} and loaded.sizes['n_actions'] == 3


def test_refuses_other_model_and_size(tmp_path):
    path = tmp_path / 'q.npz'
    save_qtable(path, np.zeros((4, 3)), 'leader')
    with pytest.raises(QTableError, match="model 'leader'"):
        load_qtable(path, 'member')
    with pytest.raises(QTableError, match='n_states=4'):
        load_qtable(path, 'leader', {'n_states': 5})


def test_refuses_damaged_and_missing(tmp_path):
    path = tmp_path / 'q.npz'
    save_qtable(path, np.ones((4, 3)), 'leader')
    data = path.read_bytes()
    path.write_bytes(data[:len(data) // 2])
    with pytest.raises(QTableError):
        load_qtable(path)
    with pytest.raises(QTableError, match='no such'):
        load_qtable(tmp_path / 'missing.npz')


def test_old_file_survives_failed_save(tmp_path, monkeypatch):
    path = tmp_path / 'q.npz'
    save_qtable(path, np.ones((4, 3)), 'leader')

    def crash(handle, **arrays):
        handle.write(b'half a zip file')
        raise OSError('disk full')

    monkeypatch.setattr(qtable_io.np, 'savez_compressed', crash)
    with pytest.raises(OSError, match='disk full'):
        save_qtable(path, np.zeros((4, 3)), 'leader')
    monkeypatch.undo()
    np.testing.assert_array_equal(load_qtable(path, 'leader').q, np.ones((4, 3)))
    assert [p.name for p in tmp_path.iterdir()] == ['q.npz']


def test_failed_rename_leaves_old_file(tmp_path, monkeypatch):
    path = tmp_path / 'q.npz'
    save_qtable(path, np.ones((2, 2)), 'member')

    def no_replace(src, dst):
        raise OSError('crash before rename')

    monkeypatch.setattr(qtable_io.os, 'replace', no_replace)
    with pytest.raises(OSError):
        save_qtable(path, np.zeros((2, 2)), 'member')
    monkeypatch.undo()
    np.testing.assert_array_equal(load_qtable(path).q, np.ones((2, 2)))
    assert len(list(tmp_path.iterdir())) == 1
