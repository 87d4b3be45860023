"""A team too large for the leader MDP even lumped, or rooms too large for the member model."""

from collections.abc import Callable
from pathlib import Path
import time
import tracemalloc

from hrl_search_core.building import load_building
from hrl_search_core.leader import (
    check_leader_size, LeaderMDP, LeaderModelTooLarge, LumpedLeaderMDP, MAX_LEADER_STATES)
from hrl_search_core.leader.lumped import lumped_states
from hrl_search_core.leader_extension import team_leader_mdp
from hrl_search_core.member import MAX_MEMBER_STATES, MemberModelTooLarge
from hrl_search_core.mission.runner import MissionConfig, run_mission
from hrl_search_core.mission.sensor_model import SensorModel
from hrl_search_core.mission.team_policies import prepare, Tables
import pytest

FOUR_ROOMS = load_building(Path(__file__).parent / 'buildings' / 'four_rooms.yaml')
CROWD = load_building(Path(__file__).parent / 'buildings' / 'crowd.yaml')
BIG_ROOMS = load_building(Path(__file__).parent / 'buildings' / 'big_rooms.yaml')


def refusal(call: Callable[[], object], error: type[Exception], max_s: float,
            max_bytes: int) -> str:
    """Return the one-line message ``call`` refuses with, checking it allocated little."""
    tracemalloc.start()
    start = time.perf_counter()
    with pytest.raises(error) as refused:
        call()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert time.perf_counter() - start < max_s and peak < max_bytes
    line = str(refused.value)
    assert '\n' not in line
    return line


def test_four_rooms_is_refused_by_the_full_encoding_before_allocating() -> None:
    line = refusal(lambda: LeaderMDP.for_building(FOUR_ROOMS), LeaderModelTooLarge, 1.0,
                   10_000_000)  # not 14 GB
    for part in ("building 'four-rooms'", '84,934,656 states', f'{MAX_LEADER_STATES:,}',
                 'policy:=greedy', 'policy:=none', 'fewer robots'):
        assert part in line


def test_the_team_plans_on_four_rooms_with_robots_alike() -> None:
    tracemalloc.start()
    mdp = team_leader_mdp(FOUR_ROOMS)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert isinstance(mdp, LumpedLeaderMDP)
    assert mdp.n_states == lumped_states(4, 4, 4) == 5_023_296  # C(19, 4) 3^4 2^4
    assert peak < 100_000_000  # tables per multiset only: its Q-table would be 845 MB


def test_a_crowd_too_large_even_lumped_is_refused_before_allocating() -> None:
    line = refusal(lambda: team_leader_mdp(CROWD), LeaderModelTooLarge, 1.0, 10_000_000)
    for part in ("building 'crowd'", '21,743,271,936 states', '70,326,144 with robots alike',
                 f'{MAX_LEADER_STATES:,}', 'policy:=greedy', 'policy:=none', 'fewer robots'):
        assert part in line


def test_the_limit_keeps_every_building_the_project_solves() -> None:
    assert check_leader_size(3, 2, 2) == 18_432  # paper.yaml
    assert check_leader_size(4, 3, 3) == 4_478_976 <= MAX_LEADER_STATES  # large.yaml
    assert lumped_states(4, 4, 2) == 1_255_824  # 4 robots in 4 partitions, lumped
    with pytest.raises(LeaderModelTooLarge, match='^team: '):
        LeaderMDP(4, 4, 4)


def test_policies_without_leader_tables_still_run_there() -> None:
    tables = Tables(CROWD, None)
    sensor = SensorModel.load()
    for name in ('greedy', 'random'):  # random rows need the actions, not the tables
        result = run_mission(CROWD, 0, prepare(name, tables), sensor,
                             MissionConfig(time_limit_s=60.0))
        assert result.seed == 0 and result.policy == name
    for name in ('mdp', 'q_learning', 'proposed'):
        with pytest.raises(LeaderModelTooLarge, match='crowd'):
            prepare(name, tables)


def test_partitions_too_large_for_the_member_model_are_refused_before_solving() -> None:
    tables = Tables(BIG_ROOMS, None)  # the model is built; nothing state-sized yet
    line = refusal(lambda: prepare('proposed', tables), MemberModelTooLarge, 5.0,
                   50_000_000)  # not 4 GB of Q
    for part in ("building 'big-rooms'", '102,036,672 states', f'{MAX_MEMBER_STATES:,}',
                 'split the partitions'):
        assert part in line
    greedy = prepare('greedy', tables)  # a baseline's members need no table
    sensor = SensorModel.load()
    assert run_mission(BIG_ROOMS, 0, greedy, sensor, MissionConfig(time_limit_s=60.0)).seed == 0
