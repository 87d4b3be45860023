"""Travel: the member's route into a partition, its risk, and the orders valued with it."""

from dataclasses import replace

from hrl_search_core.building import load_building, route_into, routes_into
from hrl_search_core.leader import LeaderMDP, LeaderParams
from hrl_search_core.leader_policy import LeaderPolicy
from hrl_search_core.member import MemberMDP
from hrl_search_core.member_agent import MemberAgent
from hrl_search_core.team import Team
from hrl_search_core.transit import TransitRisk
from hrl_search_core.vocabulary import BlockStatus, Health, Move
import numpy as np
import pytest

BUILDING = load_building()  # paper: partitions 1 and 2 joined by the one door 1.7-2.7
MDP = LeaderMDP.for_building(BUILDING)
PARAMS = LeaderParams()


def team_heard() -> Team:
    team = Team(BUILDING)
    for robot in BUILDING.robots:
        team.heartbeat(robot.name, 0.0, Health.OK, 1.0, robot.start)
    return team


def test_the_route_is_the_members_own() -> None:
    member_mdp = MemberMDP(BUILDING)
    fire = {(1, 6)}
    for start in BUILDING.blocks:
        agent = MemberAgent(member_mdp, start)
        routes = routes_into(BUILDING, start, fire)
        for partition in (1, 2):
            route = route_into(BUILDING, start, partition, fire)
            assert (route is None) == (start[0] == partition)
            assert (None if route is None else route[0]) == agent.route_to(partition, fire)
            assert routes.get(partition) == route
            if route is not None:
                blocks = (start,) + route[1]
                assert all(BUILDING.connected(a, b) and b in BUILDING.neighbours(a)
                           for a, b in zip(blocks, blocks[1:]))
                assert route[1][-1][0] == partition
                assert all(block[0] != partition for block in blocks[:-1])


def test_the_route_goes_round_known_fire_only_where_it_can() -> None:
    # From 1.1 the shortest way into 2 is 1.3, 1.5, 1.7 (Back from 1.5 reaches 1.7), then
    # through the one door to 2.7; round fire in 1.3 it is 1.2, 1.4, 1.6, 1.7, 2.7.
    assert route_into(BUILDING, (1, 1), 2) == (Move.BACK, ((1, 3), (1, 5), (1, 7), (2, 7)))
    assert route_into(BUILDING, (1, 1), 2, {(1, 3)}) == (
        Move.RIGHT, ((1, 2), (1, 4), (1, 6), (1, 7), (2, 7)))
    _, through = route_into(BUILDING, (1, 1), 2, {(1, 7)})
    assert (1, 7) in through, 'no way round the door: the shortest path'


def test_the_risk_counts_each_block_on_the_way_by_its_status() -> None:
    transit = TransitRisk(BUILDING, PARAMS)
    status = {block: BlockStatus.UNKNOWN for block in BUILDING.blocks}
    # From 1.7 into 2: no block on the way but the door's other side, which is 2's own.
    assert transit.risks((1, 7), status).tolist() == [0.0, 0.0]
    # From 1.5: 1.7 on the way, unknown.
    assert transit.risks((1, 5), status) == pytest.approx([0.0, PARAMS.p_fail_unknown])
    status[(1, 7)] = BlockStatus.FRIENDLY
    assert transit.risks((1, 5), status)[1] == pytest.approx(PARAMS.p_fail_friendly)
    status[(1, 7)] = BlockStatus.HAZARDOUS  # the only way: the paper's hostile chance
    assert transit.risks((1, 5), status)[1] == pytest.approx(0.2)
    # From 2.1 into 1: 2.3, 2.5 (or 2.4, 2.6 ...) and 2.7 before 1.7, all unknown.
    status = {block: BlockStatus.UNKNOWN for block in BUILDING.blocks}
    _, path = route_into(BUILDING, (2, 1), 1)
    assert transit.risks((2, 1), status)[0] == pytest.approx(
        1.0 - (1.0 - PARAMS.p_fail_unknown) ** (len(path) - 1))


def q_ranking_orders() -> np.ndarray:
    """Return a table where every state's orders are worth their index, NOOP 0."""
    q = np.tile(np.arange(MDP.n_actions, dtype=np.float64) / 10.0, (MDP.n_states, 1))
    q[:, MDP.noop] = 0.0
    return q


def test_an_order_that_moves_a_robot_is_valued_with_its_loss_on_the_way() -> None:
    q = np.random.default_rng(0).normal(size=(MDP.n_states, MDP.n_actions))
    team = team_heard()
    transit = TransitRisk(BUILDING, PARAMS)
    plain = LeaderPolicy(MDP, q)
    travelled = LeaderPolicy(MDP, q, transit=transit)
    state = plain.state(team)
    row, planned = plain.rows(team, state)[0], travelled.rows(team, state)[0]
    for i, robot in enumerate(BUILDING.robots):
        tau = transit.risks(robot.start, team.block_status)
        lost = MDP.encode(replace(state, working=tuple(0 if k == i else w for k, w in
                                                      enumerate(state.working))))
        for j in range(MDP.n_partitions):
            action = MDP.assign_actions[i, j]
            assert planned[action] == pytest.approx(
                (1.0 - tau[j]) * row[action] + tau[j] * q[lost, action])
    others = np.ones(MDP.n_actions, dtype=bool)
    others[MDP.assign_actions.reshape(-1)] = False
    assert np.array_equal(planned[others], row[others]), 'standby and NOOP: no travel'
    assert planned.base is not q and np.array_equal(plain.rows(team, state)[0], row)


def test_a_robot_is_not_sent_through_fire_for_what_the_order_gains() -> None:
    # member_3 (2.1) to partition 1 gains a little over NOOP; losing it costs much more.
    q = np.zeros((MDP.n_states, MDP.n_actions))
    order = MDP.assign_actions[2, 0]
    q[:, order] = 1.0
    working = MDP.digits(np.arange(MDP.n_states))[MDP.a_axes[2]]
    q[working == 0, order] = -100.0  # the table's value of the state without member_3
    team = team_heard()
    assert LeaderPolicy(MDP, q).decide(team, 0.0)[0] == order
    assert LeaderPolicy(MDP, q, transit=TransitRisk(BUILDING, PARAMS)).decide(
        team_heard(), 0.0)[0] == MDP.noop
