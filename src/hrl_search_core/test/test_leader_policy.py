"""The leader's decisions: MDP state from the team, only actions that can be carried out."""

from dataclasses import replace

from hrl_search_core.building import load_building
from hrl_search_core.leader import LeaderMDP
from hrl_search_core.leader_policy import LeaderPolicy
from hrl_search_core.team import Team
from hrl_search_core.transit import TransitRisk
from hrl_search_core.vocabulary import BlockStatus, Health, Reason, RobotMode
import numpy as np
import pytest

BUILDING = load_building()
MDP = LeaderMDP.for_building(BUILDING)


def team_heard() -> Team:
    team = Team(BUILDING)
    for robot in BUILDING.robots:
        team.heartbeat(robot.name, 0.0, Health.OK, 1.0, robot.start)
    return team


def policy_preferring(action: int) -> LeaderPolicy:
    """Return a policy whose Q-table ranks ``action`` first, then the rest by index."""
    q = np.tile(-np.arange(MDP.n_actions, dtype=np.float64), (MDP.n_states, 1))
    q[:, action] = 1.0
    return LeaderPolicy(MDP, q)


def test_state_is_read_off_the_team() -> None:
    team = team_heard()
    team.block_report((1, 3), BlockStatus.HAZARDOUS, 0.9, False)
    team.check_timeouts(5.0)
    team.heartbeat('member_1', 5.0, Health.OK, 1.0, (1, 1))
    state = policy_preferring(MDP.noop).state(team)
    assert str(state) == 'A=100 B=20 C=112 G=00 Sb=100'


def test_assigning_moves_a_robot_and_takes_it_off_standby() -> None:
    team = team_heard()
    action, [order] = policy_preferring(1).decide(team, 0.0)  # mu_1,2: agent 1 -> partition 2
    assert action == 1 and (order.robot, order.partition, order.standby) == ('member_1', 2, False)
    assert order.reason is Reason.POLICY and team.robots['member_1'].partition == 2
    team.stand_by('member_1', 'test')
    action, [order] = policy_preferring(0).decide(team, 0.0)
    assert (order.robot, order.partition) == ('member_1', 1)
    assert team.robots['member_1'].mode is RobotMode.WORKING


def test_impossible_actions_fall_through_to_the_next_best() -> None:
    team = team_heard()
    team.check_timeouts(5.0)  # every robot failed: only NOOP is possible
    assert policy_preferring(0).possible(team, 0.0).tolist() == [False] * 9 + [True]
    assert policy_preferring(0).decide(team, 0.0) == (MDP.noop, [])


def test_no_rule_keeps_the_last_searcher_of_a_partition() -> None:
    team = team_heard()
    # member_3 is alone in partition 2 with goals open: the policy may still move it or
    # put it on standby (whether it should is its model's to say, see test_leader_extension).
    possible = policy_preferring(MDP.noop).possible(team, 0.0)
    assert possible[2 * 2 + 0] and possible[3 * 2 + 2]
    action, [order] = policy_preferring(2 * 2 + 0).decide(team, 0.0)
    assert (order.robot, order.partition, order.reason) == ('member_3', 1, Reason.POLICY)


def test_a_table_of_the_wrong_shape_is_refused() -> None:
    with pytest.raises(ValueError, match='shape'):
        LeaderPolicy(MDP, np.zeros((3, 3)))


def test_a_robot_keeps_a_policy_order_for_the_dwell_time() -> None:
    team = team_heard()
    policy = LeaderPolicy(MDP, policy_preferring(1).q, dwell_s=10.0)
    assert policy.decide(team, 0.0)[0] == 1  # agent 1 -> partition 2
    q = np.tile(-np.arange(MDP.n_actions, dtype=np.float64), (MDP.n_states, 1))
    q[:, 0] = 1.0  # now the policy wants agent 1 back in partition 1
    policy.q = q
    assert not policy.possible(team, 9.9)[0]
    assert policy.decide(team, 10.0)[0] == 0
    with pytest.raises(ValueError, match='dwell_s'):
        LeaderPolicy(MDP, q, dwell_s=-1.0)


def test_a_failure_or_a_goal_lifts_the_dwell() -> None:
    team = team_heard()
    policy = LeaderPolicy(MDP, policy_preferring(1).q, dwell_s=10.0)
    assert policy.decide(team, 0.0)[0] == 1  # agent 1 -> partition 2
    assert not policy.possible(team, 1.0)[0]  # dwelling
    team.heartbeat('member_1', 2.0, Health.OK, 1.0, (1, 1))
    team.heartbeat('member_2', 2.0, Health.OK, 1.0, (1, 2))
    team.check_timeouts(2.5)  # member_3 fails: A changed
    assert policy.possible(team, 2.5)[0]
    assert policy.decide(team, 2.5)[0] == 0  # agent 1 back to partition 1
    assert not policy.possible(team, 3.0)[1]  # dwelling again
    team.block_report((2, 4), BlockStatus.FRIENDLY, 0.9, True)  # G changed
    assert policy.possible(team, 3.0)[1]


def test_an_order_tied_with_noop_is_not_given() -> None:
    # Robots alike make swaps worth exactly nothing in the model; a tie must not move one.
    q = np.zeros((MDP.n_states, MDP.n_actions))
    q[:, 1] = 1e-14  # mu_1,2 ahead of NOOP by rounding only
    assert LeaderPolicy(MDP, q).decide(team_heard(), 0.0) == (MDP.noop, [])
    q[:, 1] = 0.05  # a real gain, 5%
    assert LeaderPolicy(MDP, q).decide(team_heard(), 0.0)[0] == 1
    assert LeaderPolicy(MDP, q, switch_rtol=0.1).decide(team_heard(), 0.0) == (MDP.noop, [])
    with pytest.raises(ValueError, match='switch_rtol'):
        LeaderPolicy(MDP, q, switch_rtol=-1.0)


def test_an_adopted_order_is_kept_for_the_dwell_time() -> None:
    team = team_heard()
    policy = LeaderPolicy(MDP, policy_preferring(1).q, dwell_s=10.0)  # agent 1 -> partition 2
    policy.keep(team, 'member_1', 5.0)  # a restarted leader adopted member_1's order
    assert not policy.possible(team, 14.9)[1]
    assert policy.decide(team, 14.9)[0] != 1
    assert policy.decide(team, 15.0)[0] == 1


def test_a_learned_order_within_its_training_noise_is_not_given() -> None:
    reference = np.zeros((MDP.n_states, MDP.n_actions))  # the model: every order tied
    q = reference.copy()
    q[:, 1] = 3.0  # learned: mu_1,2 ahead of NOOP by 3
    ones = np.ones_like(q)

    def decide(stderr: np.ndarray, ref: np.ndarray | None = reference) -> int:
        policy = LeaderPolicy(MDP, q, q_stderr=stderr, reference=ref)
        return policy.decide(team_heard(), 0.0)[0]

    # 3 > 1.96 sqrt(1 + 1) = 2.77: beyond the noise; 3 < 1.96 sqrt(4 + 4): within it.
    assert decide(ones) == 1 and decide(2.0 * ones) == MDP.noop
    assert decide(2.0 * ones, None) == MDP.noop, 'without a reference NOOP stands'
    reference[:, 3] = 1.0  # the model orders mu_2,2 (member_2 to partition 2)
    assert decide(2.0 * ones) == 3, "within the noise the model's choice stands"
    assert decide(0.1 * ones) == 1, 'a learned advantage beyond the noise overrules it'
    with pytest.raises(ValueError, match='q_stderr'):
        LeaderPolicy(MDP, q, q_stderr=np.ones((2, 2)))


def test_an_order_that_moves_a_robot_is_valued_with_its_loss_on_the_way() -> None:
    q = np.random.default_rng(0).normal(size=(MDP.n_states, MDP.n_actions))
    team = team_heard()
    transit = TransitRisk(BUILDING)
    plain = LeaderPolicy(MDP, q)
    travelled = LeaderPolicy(MDP, q, transit=transit)
    state = plain.state(team)
    row, planned = plain.rows(team, state)[0], travelled.rows(team, state)[0]
    for i, robot in enumerate(BUILDING.robots):
        tau = transit.risks(robot.start, team.block_status)
        working = tuple(0 if k == i else w for k, w in enumerate(state.working))
        lost = MDP.encode(replace(state, working=working))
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
    assert LeaderPolicy(MDP, q, transit=TransitRisk(BUILDING)).decide(
        team_heard(), 0.0)[0] == MDP.noop


class CountingRows:
    """A table that counts its reads (as ``random``'s rows are drawn at each read)."""

    def __init__(self) -> None:
        self.reads = 0
        self.shape = (MDP.n_states, MDP.n_actions)

    def __getitem__(self, index: int) -> np.ndarray:
        self.reads += 1
        return np.zeros(MDP.n_actions)


def test_a_table_is_read_at_each_decision_and_its_rows_kept_only_for_travel() -> None:
    table = CountingRows()
    policy = LeaderPolicy(MDP, table)  # type: ignore[arg-type]
    for t in range(3):
        policy.decide(team_heard(), float(t))
    assert table.reads == 3, 'without travel every decision reads its row'
    table = CountingRows()
    policy = LeaderPolicy(MDP, table, transit=TransitRisk(BUILDING))  # type: ignore[arg-type]
    for t in range(3):
        policy.decide(team_heard(), float(t))
    assert 1 < table.reads < 3 * (1 + len(BUILDING.robots)), 'the same states: rows kept'
