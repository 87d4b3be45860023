"""The shared helpers of mdp.py: the greedy tie rule and the 32-bit uniform draws."""

from hrl_search_core.mdp import bit_thresholds, greedy_actions, TIE_RTOL, uniform_bits
import numpy as np


def test_greedy_actions_take_the_lowest_of_tied_actions():
    q = np.array([[5.0, 5.0 * (1 + 1e-13), 1.0],    # rounding apart: a tie, lowest wins
                  [5.0, 5.0 * (1 + 1e-8), 1.0],     # a real difference: the larger wins
                  [0.0, 1e-12, -1.0],               # near zero the tolerance is absolute
                  [-3.0, -2.0, -2.0]])
    np.testing.assert_array_equal(greedy_actions(q), [0, 1, 0, 1])
    assert TIE_RTOL < 1e-8


def test_bit_thresholds_are_exact_at_zero_and_one():
    draws = uniform_bits(np.random.default_rng(0), (200_000,))
    assert draws.dtype == np.uint32
    never, always = bit_thresholds(0.0), bit_thresholds(1.0)
    assert not (draws < never).any()
    assert (draws < always).all()
    assert bit_thresholds(np.array([0.25, 0.5])).dtype == np.uint32
    assert always.dtype == np.int64


def test_uniform_bits_are_seeded_and_uniform():
    a = uniform_bits(np.random.default_rng(4), (3, 100_001))
    b = uniform_bits(np.random.default_rng(4), (3, 100_001))
    np.testing.assert_array_equal(a, b)
    for p in (0.01, 0.3, 0.9):
        frequency = float((a < bit_thresholds(p)).mean())
        assert abs(frequency - p) < 0.005
    # The two halves of a word are independent draws, not copies.
    assert float((a[0] == a[1]).mean()) < 1e-3
