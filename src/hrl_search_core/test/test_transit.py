"""Travel: the member's route into a partition and its risk (the orders: test_leader_policy)."""

from hrl_search_core.building import load_building, route_into, routes_into
from hrl_search_core.member import MemberMDP
from hrl_search_core.member_agent import MemberAgent
from hrl_search_core.transit import CROSSING_FIRE, TransitRisk
from hrl_search_core.vocabulary import BlockStatus, Move
import pytest

BUILDING = load_building()  # paper: partitions 1 and 2 joined by the one door 1.7-2.7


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


def test_the_risk_counts_each_block_on_the_way_by_what_is_known_of_it() -> None:
    transit = TransitRisk(BUILDING)
    fire = CROSSING_FIRE
    assert fire == pytest.approx(0.1492, abs=1e-4)
    status = {block: BlockStatus.UNKNOWN for block in BUILDING.blocks}
    # From 1.7 into 2: no block on the way but the door's other side, which is 2's own.
    assert transit.risks((1, 7), status).tolist() == [0.0, 0.0]
    # From 1.5: 1.7 on the way, unknown; nothing reported: a share of 1/2 burns.
    assert transit.risks((1, 5), status) == pytest.approx([0.0, fire / 2])
    status[(1, 1)] = status[(1, 2)] = BlockStatus.FRIENDLY
    status[(2, 2)] = BlockStatus.HAZARDOUS  # 1 of 3 reported burns: (1 + 1) / (3 + 2)
    assert transit.risks((1, 5), status)[1] == pytest.approx(fire * 2 / 5)
    status[(1, 7)] = BlockStatus.FRIENDLY
    assert transit.risks((1, 5), status)[1] == 0.0
    status[(1, 7)] = BlockStatus.HAZARDOUS  # the only way: through the fire
    assert transit.risks((1, 5), status)[1] == pytest.approx(fire)
    # From 2.1 into 1: 2.3, 2.5 and 2.7 before 1.7, all unknown.
    status = {block: BlockStatus.UNKNOWN for block in BUILDING.blocks}
    _, path = route_into(BUILDING, (2, 1), 1)
    assert transit.risks((2, 1), status)[0] == pytest.approx(
        1.0 - (1.0 - fire / 2) ** (len(path) - 1))
    with pytest.raises(ValueError, match='crossing_fire'):
        TransitRisk(BUILDING, 1.5)
