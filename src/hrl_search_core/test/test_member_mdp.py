"""Tests of the member MDP (section 3.2): eq. (4) encoding, Fig. 3 moves, eq. (6), Fig. 4."""

from hrl_search_core.building import load_building
from hrl_search_core.building import parse_building
from hrl_search_core.mdp import greedy_actions
from hrl_search_core.member import MemberMDP
from hrl_search_core.member import MemberParams
from hrl_search_core.member import MemberState
from hrl_search_core.solvers import split_backup, value_iteration
import numpy as np
import pytest

ONE_PARTITION = """\
name: one-partition
grid: |
  1.1 1.2
survivors: [[1, 2]]
robots:
  - {name: m, start: [1, 1]}
"""

TWO_PARTITIONS = """\
name: two-partitions
grid: |
  1.1 1.2 2.1 2.2
doors: [[[1, 2], [2, 1]]]
survivors: [[2, 2]]
robots:
  - {name: m, start: [1, 1]}
"""

UNEQUAL = """\
name: unequal
grid: |
  1.1 1.2 1.3 2.1 2.2
doors: [[[1, 3], [2, 1]]]
survivors: [[2, 2]]
robots:
  - {name: m, start: [1, 1]}
"""
"""Partitions of three and two blocks: Bc has three digits, partition 2's third is padding."""

# Probabilities away from 0 and 1 so that every branch of Fig. 4 is exercised.
MIXED = MemberParams(observe_probability=0.8, hazard_prior=0.3, goal_probability=0.7,
                     fault_probability_hazardous=0.4, fault_probability_friendly=0.05,
                     fault_probability_unknown=0.2)

LEFT, RIGHT, STRAIGHT, BACK, STAY = range(5)


@pytest.fixture(scope='module')
def paper() -> MemberMDP:
    # The paper's member model (as hrl_search_tools.member_paper_cases.paper_goal_likelihood):
    # goal k at survivor k's block; the live team reads priors.
    building = load_building()
    likelihood = tuple(
        tuple(tuple(1.0 if (p, b) == survivor else 0.0
                    for b in range(1, building.blocks_per_partition + 1))
              for p in range(1, building.n_partitions + 1))
        for survivor in building.survivors)
    return MemberMDP(building, MemberParams(goal_likelihood=likelihood))


def row(text: str) -> MemberState:
    return MemberState.from_paper_row(text)


def test_paper_size(paper: MemberMDP) -> None:
    assert paper.n_states == 2 * 2 * 2 ** 2 * 3 * 3 * 7 * 3 ** 7 * 2 == 4_408_992
    assert paper.n_actions == 5


def test_encode_decode_round_trip(paper: MemberMDP) -> None:
    rng = np.random.default_rng(7)
    for index in rng.integers(0, paper.n_states, size=200):
        state = paper.decode(int(index))
        assert paper.encode(state) == index
    assert paper.encode(paper.decode(0)) == 0
    assert paper.encode(paper.decode(paper.n_states - 1)) == paper.n_states - 1


def test_encode_formula(paper: MemberMDP) -> None:
    # index = ((((((ps*r + cp-1)*2^q + G)*(y+1) + e)*(r+1) + cs)*x + block-1)*3^x + Bc)*2 + f
    state = row('1 2 10 1 2 3 1111211 1')
    bc = int('1111211', 3)
    expected = ((((((1 * 2 + 1) * 4 + 2) * 3 + 1) * 3 + 2) * 7 + 2) * 2187 + bc) * 2 + 1
    assert paper.encode(state) == expected
    assert paper.decode(expected) == state
    assert state.paper_row() == '1 2 10 1 2 3 1111211 1'


def test_encode_refuses_out_of_range(paper: MemberMDP) -> None:
    with pytest.raises(ValueError, match='block'):
        paper.encode(row('0 1 00 0 0 8 1111111 0'))
    with pytest.raises(ValueError, match='block_status'):
        paper.encode(row('0 1 00 0 0 1 111111 0'))
    with pytest.raises(ValueError, match='companion'):
        paper.encode(row('0 1 00 0 3 1 1111111 0'))


def test_reward_hand_computed(paper: MemberMDP) -> None:
    # Case C of Table 7: 7 known blocks, companion in the same partition, energy 0,
    # friendly block, no fault: 200*7 + 100*0 + 10*0 + 100*1 + 1000*1.
    assert paper.reward_terms(row('0 1 10 0 1 4 2111221 0')) == (7.0, 0.0, 0.0, 1.0, 1.0)
    assert paper.state_reward(row('0 1 10 0 1 4 2111221 0')) == 2500.0
    # Case F: explored partition (beta_1 = 5), no companion, energy 2, hazardous block 7:
    # 200*(7 + 5) + 100 + 10*2 + 0 + 1000.
    assert paper.state_reward(row('1 2 11 2 0 7 2222212 0')) == 3520.0
    # A fault costs alpha_5 (r5 = 1 - f); an unknown block is not explored.
    assert paper.state_reward(row('0 1 00 0 0 1 1121220 1')) == 200 * 6 + 100 + 100


def test_reward_literal_r1_counts_hazardous_blocks_only() -> None:
    mdp = MemberMDP(load_building(), MemberParams(explored_threshold=2))
    assert mdp.reward_terms(row('0 1 00 0 0 1 1111211 1'))[0] == 1.0


def test_vectorised_rewards_match_eq6(paper: MemberMDP) -> None:
    rewards = paper.state_rewards()
    for index in np.random.default_rng(3).integers(0, paper.n_states, size=100):
        assert rewards[index] == pytest.approx(paper.state_reward(paper.decode(int(index))))


def test_moves_follow_fig3(paper: MemberMDP) -> None:
    def block_after(text: str, action: int) -> tuple[int, int]:
        (nxt, _), = paper.transition(row(text), action)
        return nxt.partition, nxt.block

    known = '1111111'
    assert block_after(f'0 1 00 2 0 5 {known} 1', BACK) == (1, 7)
    assert block_after(f'0 1 00 2 0 6 {known} 1', BACK) == (1, 7)
    assert block_after(f'0 1 00 2 0 2 {known} 1', LEFT) == (1, 1)
    assert block_after(f'0 1 00 2 0 1 {known} 1', LEFT) == (1, 1)
    assert block_after(f'0 1 00 2 0 3 {known} 1', RIGHT) == (1, 4)
    assert block_after(f'0 1 00 2 0 4 {known} 1', STRAIGHT) == (1, 2)
    assert block_after(f'0 2 00 2 0 1 {known} 1', STAY) == (2, 1)


def test_crossing_at_block7_resets_partition_knowledge(paper: MemberMDP) -> None:
    # Table 9, case D: action 2 from block 7 moves to partition 2, Bc restarts.
    dist = dict(paper.transition(row('1 1 01 1 1 7 2221212 1'), RIGHT))
    h = paper.params.hazard_prior
    assert dist == pytest.approx({row('0 2 01 0 1 7 0000001 1'): 1 - h,
                                  row('0 2 01 0 1 7 0000002 1'): h})


def test_transition_distribution(paper: MemberMDP) -> None:
    # Back from block 6 into unknown block 7, no fault: observed friendly / hazardous
    # by the prior, then a fault by the observed status.
    p = paper.params
    h, pf, ph = p.hazard_prior, p.fault_probability_friendly, p.fault_probability_hazardous
    dist = dict(paper.transition(row('0 1 00 2 0 6 1121220 0'), BACK))
    assert dist == pytest.approx({
        row('1 1 00 1 0 7 1121221 0'): (1 - h) * (1 - pf),
        row('1 1 00 1 0 7 1121221 1'): (1 - h) * pf,
        row('1 1 00 1 0 7 1121222 0'): h * (1 - ph),
        row('1 1 00 1 0 7 1121222 1'): h * ph,
    })
    assert sum(dist.values()) == pytest.approx(1.0)


def test_goal_by_location(paper: MemberMDP) -> None:
    # Goal 2 is likely in block 6 of partition 1 (the building's second survivor).
    g = paper.params.goal_probability
    dist = dict(paper.transition(row('0 1 00 2 0 4 1111111 1'), BACK))
    assert dist == pytest.approx({row('1 1 00 1 0 6 1111111 1'): 1 - g,
                                  row('1 1 01 1 0 6 1111111 1'): g})


def test_energy_by_action(paper: MemberMDP) -> None:
    start = row('0 1 00 2 0 4 1111111 1')
    for action in range(5):
        (nxt, _), = [t for t in paper.transition(start, action) if t[0].goals == (0, 0)]
        assert nxt.energy == (2 if action == STAY else 1)
    low = row('0 1 00 0 0 4 1111111 1')
    (nxt, _), = paper.transition(low, LEFT)
    assert (nxt.energy, nxt.block) == (0, 3), 'level 0 is low, not empty: the robot moves'


@pytest.mark.parametrize('text', [ONE_PARTITION, TWO_PARTITIONS, UNEQUAL],
                         ids=['one', 'two', 'unequal'])
def test_transition_rows_sum_to_one_and_q_backup_matches_brute_force(text: str) -> None:
    mdp = MemberMDP(parse_building(text), MIXED)
    gamma = 0.9
    values = np.random.default_rng(1).normal(size=mdp.n_states)
    q = mdp.q_backup(values, gamma)
    assert q.shape == (mdp.n_states, 5)
    brute = np.empty_like(q)
    for s in range(mdp.n_states):
        state = mdp.decode(s)
        for a in range(5):
            dist = mdp.transition(state, a)
            assert sum(p for _, p in dist) == pytest.approx(1.0)
            brute[s, a] = sum(p * (mdp.state_reward(n) + gamma * values[mdp.encode(n)])
                              for n, p in dist)
    np.testing.assert_allclose(q, brute, rtol=1e-12, atol=1e-9)
    best, policy = mdp.greedy_backup(values, gamma)
    np.testing.assert_array_equal(best, np.asarray(q).max(axis=1))
    np.testing.assert_array_equal(policy, greedy_actions(np.asarray(q)))


@pytest.mark.parametrize('text, params', [
    (ONE_PARTITION, MIXED), (TWO_PARTITIONS, MIXED), (UNEQUAL, MIXED),
    (TWO_PARTITIONS, MemberParams(observe_probability=0.8, energy_cost=(1, 1, 1, 1, 1)))],
    ids=['one', 'two', 'unequal', 'stay-costs-energy'])
def test_split_value_backup_is_the_jacobi_form_of_the_enumerated_transitions(
        text: str, params: MemberParams) -> None:
    mdp = MemberMDP(parse_building(text), params)
    gamma = 0.9
    loops = np.zeros((mdp.n_states, 5))
    for s in range(mdp.n_states):
        for a in range(5):
            loops[s, a] = sum(p for n, p in mdp.transition(mdp.decode(s), a)
                              if mdp.encode(n) == s)
    # Every action that loops back does so with stay(s); Stay does wherever it is free.
    stay = mdp.stay_probabilities()
    assert ((loops == 0) | np.isclose(loops, stay[:, None], rtol=1e-12)).all()
    if params.energy_cost[STAY] == 0:
        np.testing.assert_allclose(loops[:, STAY], stay, rtol=1e-12)
    values = np.random.default_rng(2).normal(0.0, 10.0, size=mdp.n_states)
    expected = split_backup(np.asarray(mdp.q_backup(values, gamma)), values, loops, gamma)
    out = np.empty(mdp.n_states)
    assert mdp.split_value_backup(values, gamma, out=out) is out
    np.testing.assert_allclose(out, expected, rtol=1e-12, atol=1e-9)


def test_sample_step_is_seeded_and_follows_the_distribution() -> None:
    mdp = MemberMDP(parse_building(TWO_PARTITIONS), MIXED)
    state = row('0 1 0 2 0 2 10 0')
    s = mdp.encode(state)
    n = 20_000
    states = np.full(n, s, dtype=np.int64)
    actions = np.full(n, RIGHT, dtype=np.int64)
    nxt, rewards = mdp.sample_step(states, actions, np.random.default_rng(42))
    again, rewards_again = mdp.sample_step(states, actions, np.random.default_rng(42))
    np.testing.assert_array_equal(nxt, again)
    np.testing.assert_array_equal(rewards, rewards_again)
    expected = {mdp.encode(ns): p for ns, p in mdp.transition(state, RIGHT)}
    seen, counts = np.unique(nxt, return_counts=True)
    assert set(seen.tolist()) <= set(expected)
    for index, count in zip(seen.tolist(), counts.tolist()):
        assert count / n == pytest.approx(expected[index], abs=0.015)
        assert rewards[nxt == index][0] == mdp.state_reward(mdp.decode(index))


def test_a_smaller_partition_is_entered_with_its_padding_known_and_unrewarded() -> None:
    mdp = MemberMDP(parse_building(UNEQUAL), MIXED)
    assert mdp.x == 3 and mdp.padding.tolist() == [0, 1]
    assert mdp.entry_status(1) == (0, 0, 0) and mdp.entry_status(2) == (0, 0, 1)
    assert mdp.initial_state((2, 1)).block_status == (0, 0, 1)
    # Crossing the door from 1.3 starts partition 2 with 2.3 (padding) friendly.
    at_door = MemberState(1, 1, (0,), 2, 0, 3, (1, 1, 1), 0)
    entered = {n.block_status for n, _ in mdp.transition(at_door, RIGHT)}
    assert entered == {(0, 0, 1), (1, 0, 1), (2, 0, 1)}
    # r1 counts the partition's own blocks: nothing known in 2 is worth 0, as in 1.
    fresh = [mdp.reward_terms(mdp.initial_state(start))[0] for start in ((1, 1), (2, 1))]
    assert fresh == [0.0, 0.0]
    # Every block of partition 2 known latches ps; no move reaches the padding block.
    known = MemberState(0, 2, (0,), 2, 0, 1, (1, 0, 1), 0)
    assert {n.partition_explored for n, _ in mdp.transition(known, RIGHT)
            if n.block_status == (1, 1, 1)} == {1}
    into_padding = (mdp.dest_partition == 1) & (mdp.dest_block == 2)
    assert into_padding[1, 2].all() and into_padding.sum() == 5  # only from itself


def test_value_iteration_on_a_small_building_converges() -> None:
    mdp = MemberMDP(parse_building(TWO_PARTITIONS))
    solution = value_iteration(mdp, 0.9, 1e-6, 2000)
    assert solution.converged
    # A fault-free robot in a known hazardous block leaves it for the known friendly one.
    s = mdp.encode(row('0 1 0 2 0 1 21 0'))
    assert solution.policy[s] == RIGHT


@pytest.mark.parametrize('field, value', [
    ('alpha_1', -1.0), ('beta_1', 0.0), ('hazard_prior', 1.5), ('energy_levels', 0),
    ('energy_cost', (1, 1, 1, 1)), ('explored_threshold', 3),
    ('fault_probability_hazardous', -0.1)])
def test_params_are_validated(field: str, value: object) -> None:
    with pytest.raises(ValueError, match=field):
        MemberParams(**{field: value})


def test_goal_likelihood_shape_is_checked() -> None:
    with pytest.raises(ValueError, match='goal_likelihood'):
        MemberMDP(parse_building(ONE_PARTITION), MemberParams(goal_likelihood=(((1.0,),),)))
