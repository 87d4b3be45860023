"""The member's Q-table store: only changed rows are saved, fast, and reload exactly."""

from hrl_search_core.learners import LearnerConfig
from hrl_search_core.qtable_io import QTableError, save_qtable
from member_node.qtable_store import JournaledQLearner, QTableStore
import numpy as np
import pytest

N_STATES, N_ACTIONS = 50_000, 5
SIZES = {'n_states': N_STATES, 'n_actions': N_ACTIONS}


def make(tmp_path, gamma=0.9):
    values = np.linspace(0.0, 1.0, N_STATES)
    base = np.tile(values[:, None], (1, N_ACTIONS))
    store = QTableStore(tmp_path / 'member_1.npz', 'member', values, gamma, SIZES, {})
    learner = JournaledQLearner(N_STATES, N_ACTIONS, LearnerConfig(), q_init=base,
                                values=values)
    return store, learner, base


def test_saved_rows_reload_onto_the_base(tmp_path):
    store, learner, base = make(tmp_path)
    for s in (5, 17, 17, 40_000):
        learner.update(s, 1, 1.0, s + 1)
    assert learner.changed == {5, 17, 40_000}
    assert store.save(learner)
    store.save(learner, wait=True)
    assert store.path.stat().st_size < 4_000
    q = base.copy()
    rows = store.load_into(q)
    np.testing.assert_array_equal(rows, [5, 17, 40_000])
    np.testing.assert_array_equal(q, learner.q)


def test_a_save_writes_the_rows_as_they_were_when_it_was_asked_for(tmp_path):
    # The node goes on learning while the writer thread writes: it must write a snapshot.
    store, learner, base = make(tmp_path)
    learner.update(8, 0, 1.0, 8)
    expected = learner.q[8].copy()
    assert store.save(learner)
    learner.q[8] += 100.0  # what the node does next, maybe before the file is written
    learner.changed.add(9)
    store.wait()
    q = base.copy()
    np.testing.assert_array_equal(store.load_into(q), [8])
    np.testing.assert_array_equal(q[8], expected)
    assert store.last_error is None


def test_a_table_for_another_base_is_refused(tmp_path):
    store, learner, base = make(tmp_path)
    learner.update(3, 0, 1.0, 4)
    store.save(learner, wait=True)
    other, _, _ = make(tmp_path, gamma=0.5)
    with pytest.raises(QTableError, match='another base'):
        other.load_into(base.copy())


def test_a_full_table_of_an_earlier_version_is_read(tmp_path):
    store, _, base = make(tmp_path)
    full = base.copy()
    full[[9, 12]] += 1.0
    save_qtable(store.path, full, 'member', SIZES)
    q = base.copy()
    np.testing.assert_array_equal(store.load_into(q), [9, 12])
    np.testing.assert_array_equal(q, full)
