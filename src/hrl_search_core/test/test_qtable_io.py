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


SIZES = {'n_states': 10, 'n_actions': 3}


def test_delta_round_trip_sorts_rows_and_checks_base(tmp_path):
    path = tmp_path / 'd.npz'
    base = qtable_io.base_id(np.arange(10.0), 0.9, SIZES)
    rows = np.array([7, 2], dtype=np.int64)
    q_rows = np.array([[7.0, 7.0, 7.0], [2.0, 2.0, 2.0]])
    qtable_io.save_qtable_delta(path, rows, q_rows, 'member', base, SIZES, {'robot': 'm'})
    assert qtable_io.read_header(path)['format'] == qtable_io.DELTA_FORMAT_VERSION
    delta = qtable_io.load_qtable_delta(path, 'member', base, SIZES)
    np.testing.assert_array_equal(delta.rows, [2, 7])
    np.testing.assert_array_equal(delta.q_rows[:, 0], [2.0, 7.0])
    assert delta.params == {'robot': 'm'}
    other = qtable_io.base_id(np.arange(10.0), 0.8, SIZES)
    with pytest.raises(QTableError, match='another base'):
        qtable_io.load_qtable_delta(path, 'member', other, SIZES)
    with pytest.raises(QTableError, match='n_states'):
        qtable_io.load_qtable_delta(path, 'member', base, {'n_states': 11, 'n_actions': 3})


def test_delta_refuses_bad_rows_and_damage(tmp_path):
    path = tmp_path / 'd.npz'
    base = qtable_io.base_id(np.zeros(10), 0.9, SIZES)
    with pytest.raises(ValueError, match='unique'):
        qtable_io.save_qtable_delta(path, np.array([1, 1]), np.zeros((2, 3)), 'member', base,
                                    SIZES)
    with pytest.raises(ValueError, match='unique'):
        qtable_io.save_qtable_delta(path, np.array([10]), np.zeros((1, 3)), 'member', base,
                                    SIZES)
    with pytest.raises(ValueError, match='shape'):
        qtable_io.save_qtable_delta(path, np.array([1]), np.zeros((1, 2)), 'member', base,
                                    SIZES)
    qtable_io.save_qtable_delta(path, np.array([1, 4]), np.ones((2, 3)), 'member', base, SIZES)
    data = bytearray(path.read_bytes())
    data[len(data) // 3] ^= 0xFF  # flip a byte inside the arrays
    path.write_bytes(bytes(data))
    with pytest.raises(QTableError):
        qtable_io.load_qtable_delta(path, 'member', base, SIZES)


def test_a_crash_while_writing_a_delta_leaves_the_old_one(tmp_path, monkeypatch):
    path = tmp_path / 'd.npz'
    base = qtable_io.base_id(np.zeros(10), 0.9, SIZES)
    qtable_io.save_qtable_delta(path, np.array([3]), np.ones((1, 3)), 'member', base, SIZES)

    def crash(handle, **arrays):
        handle.write(b'half a zip file')
        raise OSError('killed')

    monkeypatch.setattr(qtable_io.np, 'savez', crash)
    with pytest.raises(OSError, match='killed'):
        qtable_io.save_qtable_delta(path, np.array([3, 5]), np.zeros((2, 3)), 'member', base,
                                    SIZES)
    monkeypatch.undo()
    delta = qtable_io.load_qtable_delta(path, 'member', base, SIZES)
    np.testing.assert_array_equal(delta.rows, [3])
    assert [p.name for p in tmp_path.iterdir()] == ['d.npz']
