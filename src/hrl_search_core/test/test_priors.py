"""Priors, not truth: the team's models read the goal priors, never the true survivors."""

from pathlib import Path

from hrl_search_core.building import (
    embedded_building_path, goal_found_at, likely_partition, load_building, parse_building)
from hrl_search_core.leader import LeaderMDP, LeaderParams, LeaderState
from hrl_search_core.leader_extension import team_leader_mdp
from hrl_search_core.member import MemberMDP
from hrl_search_core.policy_cache import building_key
from hrl_search_core.world_model import draw_truth
import numpy as np
import pytest

PAPER_TEXT = embedded_building_path('paper').read_text(encoding='utf-8')


def variant(survivors: str, hazards: str) -> str:
    text = PAPER_TEXT.replace('survivors: [[2, 4], [1, 6]]', f'survivors: {survivors}')
    return text.replace('hazards: [[1, 3], [2, 5]]', f'hazards: {hazards}')


def test_the_models_do_not_change_when_only_the_truth_does() -> None:
    paper = parse_building(PAPER_TEXT)
    moved = parse_building(variant('[[2, 1], [1, 7]]', '[[1, 4]]'))
    assert moved.survivors != paper.survivors and moved.hazards != paper.hazards
    assert building_key(moved) == building_key(paper)
    for make in (LeaderMDP.for_building, team_leader_mdp):
        a, b = make(paper), make(moved)
        assert a.goal_partitions == b.goal_partitions
        assert np.array_equal(a.state_rewards(), b.state_rewards())
    assert np.array_equal(MemberMDP(paper).goal_likelihood, MemberMDP(moved).goal_likelihood)


def test_the_models_change_when_the_priors_do() -> None:
    paper = parse_building(PAPER_TEXT)
    swapped = parse_building(PAPER_TEXT.replace('{partitions: [2]}', '{partitions: [x]}')
                             .replace('{partitions: [1]}', '{partitions: [2]}')
                             .replace('{partitions: [x]}', '{partitions: [1]}'))
    assert LeaderMDP.for_building(paper).goal_partitions == (1, 0)
    assert LeaderMDP.for_building(swapped).goal_partitions == (0, 1)
    assert building_key(swapped) != building_key(paper)
    likelihood = MemberMDP(paper).goal_likelihood
    assert likelihood.shape == (2, 2, 7)
    assert np.allclose(likelihood[0, 1], 1 / 7) and np.allclose(likelihood[0, 0], 0.0)
    assert np.allclose(likelihood.sum(axis=(1, 2)), 1.0)


TEST_BUILDINGS = Path(__file__).parent / 'buildings'


@pytest.mark.parametrize('name', ['tee', 'four_rooms'])
def test_other_shapes_load_with_their_priors(name: str) -> None:
    building = load_building(TEST_BUILDINGS / f'{name}.yaml')
    assert len(building.robots) == 4 and building.n_partitions in (3, 4)
    assert building.n_goals == len(building.survivors)
    assert all(sum(prior) == pytest.approx(1.0) for prior in building.goal_priors)
    member = MemberMDP(building)
    assert member.goal_likelihood.shape == (building.n_goals, building.n_partitions,
                                            building.blocks_per_partition)
    # Every survivor achieves a goal by place, whatever the order of finds.
    achieved = [False] * building.n_goals
    for block in reversed(building.survivors):
        goal = goal_found_at(building, block, achieved)
        assert goal is not None and not achieved[goal]
        achieved[goal] = True
    assert all(achieved)


def test_goals_by_place_on_the_tee() -> None:
    tee = load_building(TEST_BUILDINGS / 'tee.yaml')
    assert goal_found_at(tee, (1, 6), [False, False]) == 1  # the corridor's goal
    assert goal_found_at(tee, (3, 4), [False, False]) == 0
    assert [likely_partition(tee, k) for k in range(2)] == [2, 1]  # 2 and 3 tie: goal 1 -> 2
    mdp = team_leader_mdp(tee)
    assert (mdp.n_agents, mdp.n_partitions, mdp.n_goals) == (4, 3, 2)
    assert mdp.goal_partitions == (1, 0)
    uniform = load_building(TEST_BUILDINGS / 'four_rooms.yaml')
    assert [likely_partition(uniform, k) for k in range(4)] == [1, 2, 3, 4]


def test_a_goal_spread_over_partitions_counts_in_each() -> None:
    # tee.yaml: goal 1 is in partition 2 or 3 (half each), goal 2 in partition 1. The
    # live model spreads goal 1 over both wings (docs/paper_readings.md), not the tie's 2.
    tee = load_building(TEST_BUILDINGS / 'tee.yaml')
    mdp, paper = team_leader_mdp(tee), LeaderMDP.for_building(tee)
    assert np.allclose(mdp.goal_mass, [[0.0, 0.5, 0.5], [1.0, 0.0, 0.0]])
    weight = mdp.params.lambda_goal_cover

    def extra(*digits: str) -> float:
        state = LeaderState.from_strings(*digits)
        return mdp.state_reward(state) - paper.state_reward(state)

    assert extra('1111', '000', '1123', '00', '1111') == pytest.approx(0.0)
    # Nobody in partition 3: half of goal 1 is unsearched (the old model saw none).
    assert extra('1111', '000', '1122', '00', '1111') == pytest.approx(
        -weight * (np.exp(0.5) - 1))
    assert extra('1111', '000', '1122', '10', '1111') == pytest.approx(0.0)
    assert extra('1111', '000', '2222', '00', '1111') == pytest.approx(
        -weight * (np.exp(1.5) - 1))
    # A searcher of either wing achieves goal 1 alike, with the mixture's chance.
    prm = mdp.params
    chance = 0.5 * prm.p_goal_likely + 0.5 * prm.p_goal_elsewhere
    a, sb = np.ones((4, 1), dtype=np.int64), np.array([[1], [0], [0], [0]])
    for j in (1, 2):
        c = np.full((4, 1), j)
        assert mdp.goal_prob(0, a, c, sb)[0] == pytest.approx(chance)
    assert mdp.goal_prob(0, a, np.zeros((4, 1), dtype=np.int64), sb)[0] == pytest.approx(
        prm.p_goal_elsewhere)


def test_a_goal_in_one_partition_is_the_papers_model() -> None:
    # paper.yaml and large.yaml give each goal one partition: the mixture is the paper's
    # p_goal_likely / p_goal_elsewhere, so the transitions are those of the paper's model
    # with the team's hostile risk (one likely partition per goal).
    for building in (load_building(), load_building(embedded_building_path('large'))):
        mdp = team_leader_mdp(building)
        paper = LeaderMDP.for_building(building, LeaderParams(p_fail_hostile=0.05))
        assert mdp.goal_partitions == paper.goal_partitions
        states = np.random.default_rng(0).integers(0, mdp.n_states, 50)
        for action in (0, mdp.noop):
            ours, theirs = mdp.transition_entries(action, states), paper.transition_entries(
                action, states)
            assert all(np.array_equal(x, y) for x, y in zip(ours, theirs))


def test_drawn_survivors_follow_the_priors() -> None:
    # paper.yaml: goal 1 in partition 2, goal 2 in partition 1, so every drawn mission has
    # one survivor in each; with uniform goals both fall in one partition about half the time.
    paper = load_building()
    uniform = parse_building(PAPER_TEXT.replace('{partitions: [2]}', 'any')
                             .replace('{partitions: [1]}', 'any'))
    same = 0
    for seed in range(60):
        fire, survivors = draw_truth(paper, np.random.default_rng(seed))
        assert sorted(p for p, _ in survivors) == [1, 2]
        assert not set(fire) & set(survivors)
        _, anywhere = draw_truth(uniform, np.random.default_rng(seed))
        same += anywhere[0][0] == anywhere[1][0]
    assert 15 <= same <= 45


def test_uniform_goals_spread_over_every_partition() -> None:
    uniform = load_building(TEST_BUILDINGS / 'paper_any.yaml')
    assert building_key(uniform) != building_key(load_building())
    assert np.allclose(team_leader_mdp(uniform).goal_mass, 0.5)
