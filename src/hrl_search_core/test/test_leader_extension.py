"""The live team's leader model: goal cover in the reward, and the policy it gives."""

import functools

from hrl_search_core.building import load_building
from hrl_search_core.leader import LeaderMDP, LeaderParams, LeaderState
from hrl_search_core.leader_extension import team_leader_mdp, TeamLeaderMDP, TeamLeaderParams
from hrl_search_core.leader_policy import LeaderPolicy
from hrl_search_core.policy_cache import leader_policy, leader_q, leader_q_stderr
from hrl_search_core.team import BlockStatus, Health, Reason, Team
import numpy as np
import pytest

BUILDING = load_building()


@functools.lru_cache(maxsize=None)
def live_policy_q(kind: str) -> np.ndarray:
    return leader_q(team_leader_mdp(BUILDING), kind)[0]


def test_the_weight_zero_model_is_the_papers() -> None:
    paper = LeaderMDP.for_building(BUILDING)
    zero = team_leader_mdp(BUILDING, TeamLeaderParams(lambda_goal_cover=0.0))
    assert np.array_equal(paper.state_rewards(), zero.state_rewards())
    assert paper.goal_partitions == zero.goal_partitions == (1, 0)  # goal 1 in partition 2


def test_goal_cover_penalises_open_goals_without_a_searcher() -> None:
    mdp = team_leader_mdp(BUILDING)
    paper = LeaderMDP.for_building(BUILDING)
    weight = mdp.params.lambda_goal_cover

    def extra(*digits: str) -> float:
        state = LeaderState.from_strings(*digits)
        return mdp.state_reward(state) - paper.state_reward(state)

    assert extra('111', '00', '112', '00', '111') == pytest.approx(0.0)
    # member_3 (partition 2) lost: goal 1, likely in partition 2, has no searcher.
    assert extra('110', '00', '112', '00', '110') == pytest.approx(-weight * (np.e - 1))
    # ... unless goal 1 is achieved; a robot on standby searches nothing.
    assert extra('110', '00', '112', '10', '110') == pytest.approx(0.0)
    assert extra('111', '00', '112', '00', '110') == pytest.approx(-weight * (np.e - 1))
    assert extra('111', '00', '222', '00', '111') == pytest.approx(-weight * (np.e - 1))
    assert extra('001', '00', '112', '00', '001') == pytest.approx(-weight * (np.e - 1))
    assert extra('100', '00', '112', '00', '100') == pytest.approx(-weight * (np.e - 1))


def test_the_model_checks_its_parameters() -> None:
    with pytest.raises(ValueError, match='lambda_goal_cover'):
        TeamLeaderParams(lambda_goal_cover=-1.0)
    with pytest.raises(TypeError, match='TeamLeaderParams'):
        TeamLeaderMDP(3, 2, 2, LeaderParams())
    # The cache tells the two models apart (the key holds the parameters).
    assert repr(team_leader_mdp(BUILDING).params) != repr(LeaderMDP.for_building(
        BUILDING).params)


def heard() -> Team:
    team = Team(BUILDING)
    for robot in BUILDING.robots:
        team.heartbeat(robot.name, 0.0, Health.OK, 1.0, robot.start)
    for block in ((1, 3), (2, 5)):  # both partitions seen burning: both hostile
        team.block_report(block, BlockStatus.HAZARDOUS, 0.9, False)
    return team


def lose(team: Team, *names: str) -> None:
    for name in team.robots:
        if name not in names:
            team.heartbeat(name, 5.0, Health.OK, 1.0, None)
    team.check_timeouts(6.0)


def decide(team: Team, kind: str) -> list[tuple[str, int, bool]]:
    policy = LeaderPolicy(team_leader_mdp(BUILDING), live_policy_q(kind), dwell_s=0.0)
    _, orders = policy.decide(team, 6.0)
    assert all(order.reason is Reason.POLICY for order in orders)
    return [(o.robot, o.partition, o.standby) for o in orders]


def covered(team: Team) -> bool:
    """Return True when every open goal's likely partition has a working, active robot."""
    mdp = team_leader_mdp(BUILDING)
    return all(done or team.working_in(mdp.goal_partitions[k] + 1)
               for k, done in enumerate(team.goal_achieved))


@pytest.mark.parametrize('kind', ['mdp', 'q_learning'])
def test_the_policy_keeps_searchers_in_hostile_partitions(kind: str) -> None:
    # Both partitions are hostile. The policy may rest a spare robot (hostile partitions
    # fail robots), but never the searcher of an open goal's partition.
    team = heard()
    for _ in range(3):
        decide(team, kind)
        assert covered(team)


@pytest.mark.parametrize('kind', ['mdp', 'q_learning'])
def test_a_lost_robots_partition_gets_a_searcher(kind: str) -> None:
    # member_3, alone in partition 2 (goal 1 likely there), is lost: the old cover_orphans
    # rule reassigned a robot; now the policy does.
    team = heard()
    lose(team, 'member_3')
    [(robot, partition, standby)] = decide(team, kind)
    assert robot in ('member_1', 'member_2') and partition == 2 and not standby


@pytest.mark.parametrize('kind', ['mdp', 'q_learning'])
def test_the_last_robot_goes_where_the_open_goal_is(kind: str) -> None:
    # Only member_3 is left and finds partition 2's survivor: the old rule kept it in
    # partition 2 ("last working robot of a partition"), the policy sends it to partition 1.
    team = heard()
    lose(team, 'member_1', 'member_2')
    team.block_report((2, 4), BlockStatus.HAZARDOUS, 0.9, True)
    assert team.goal_achieved == [True, False]
    assert decide(team, kind) == [('member_3', 1, False)]


@pytest.mark.parametrize('kind', ['mdp', 'q_learning'])
def test_the_last_searcher_of_a_goals_partition_stays(kind: str) -> None:
    # member_3 alone in partition 2 with goal 1 open there: the policy does not take it
    # away (the old rule forbade it; now the model says so).
    team = heard()
    lose(team, 'member_2')
    orders = decide(team, kind)
    assert ('member_3', 1, False) not in orders and ('member_3', 2, True) not in orders


def test_the_team_model_rates_fire_as_the_unknown_and_the_paper_model_keeps_its_own() -> None:
    # With the paper's 0.2 per step in a hostile partition the policy fled every partition
    # with fire, sending robots back and forth (docs/results.md); the team model's risk
    # there is the unknown partition's, and the paper tables keep the paper's.
    assert team_leader_mdp(BUILDING).params.p_fail_hostile == TeamLeaderParams(
    ).p_fail_unknown == 0.05
    assert LeaderMDP.for_building(BUILDING).params.p_fail_hostile == 0.2


@pytest.mark.parametrize('kind', ['mdp', 'q_learning'])
def test_a_team_searching_hostile_partitions_is_left_to_search(kind: str) -> None:
    # Both partitions hostile, every robot working where it started, both goals open: no
    # robot is rested (the value-iteration policy gives no order at all; the trained one
    # may move the third robot, the model's crowding trade-off).
    orders = decide(heard(), kind)
    assert not any(standby for _, _, standby in orders)
    assert kind != 'mdp' or orders == []


def heard_friendly() -> Team:
    """Return the team of the first decision: every start block reported friendly."""
    team = Team(BUILDING)
    for robot in BUILDING.robots:
        team.heartbeat(robot.name, 0.5, Health.OK, 1.0, robot.start)
        team.block_report(robot.start, BlockStatus.FRIENDLY, 0.9, False)
    return team


def test_the_trained_leader_gives_no_order_on_its_noise_alone(tmp_path) -> None:
    # The first decision of every paper-building mission: the model ties every order with
    # NOOP; the eq. (8) table, trained from it, rates member_1 -> partition 2 above NOOP
    # by its noise alone (docs/results.md), which its own standard errors show.
    mdp = team_leader_mdp(BUILDING)
    q, reference = leader_q(mdp, 'q_learning', cache_dir=tmp_path)[0], live_policy_q('mdp')
    stderr = leader_q_stderr(mdp, cache_dir=tmp_path)
    assert len(list(tmp_path.iterdir())) == 2, 'one training stored the table and its noise'
    s = mdp.encode(LeaderState.from_strings('111', '11', '112', '00', '111'))
    assert np.allclose(reference[s, :4], reference[s, mdp.noop])
    assert q[s, 1] - q[s, mdp.noop] > 1.0
    assert LeaderPolicy(mdp, q).decide(heard_friendly(), 1.0)[0] != mdp.noop
    tested = LeaderPolicy(mdp, q, q_stderr=stderr, reference=reference)
    assert tested.decide(heard_friendly(), 1.0) == (mdp.noop, [])
    live, computed = leader_policy(mdp, 'q_learning', 10.0, cache_dir=tmp_path)
    assert not computed and np.array_equal(live.q, q) and live.reference is not None
    assert live.fresh().decide(heard_friendly(), 1.0) == (mdp.noop, [])
