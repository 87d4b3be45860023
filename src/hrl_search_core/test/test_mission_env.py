"""The learner's interface to headless missions: reset, step, observation, reward, done."""

from pathlib import Path

from hrl_search_core.building import load_building, parse_building
from hrl_search_core.mission.env import MissionEnv
from hrl_search_core.mission.runner import MissionConfig, run_mission
from hrl_search_core.mission.sensor_model import SensorModel
from hrl_search_core.mission.team_policies import prepare, Tables
import numpy as np
import pytest

PAPER = load_building()
SENSOR = SensorModel.load()
CONFIG = MissionConfig(time_limit_s=200.0)

SIX_ROBOTS = """
name: six
grid: |
  1.1 1.2 2.1 2.2
  1.3 1.4 2.3 2.4
doors: [[[1, 2], [2, 1]]]
hazards: [[2, 4]]
survivors: [[1, 4], [2, 3]]
robots:
""" + ''.join(f'  - {{name: r{i}, start: [{1 + i % 2}, 1]}}\n' for i in range(6))


@pytest.mark.parametrize('name', ['greedy', 'mdp'])
def test_the_policys_own_decisions_replay_run_mission(name: str) -> None:
    policy = prepare(name, Tables(PAPER, None))
    env = MissionEnv(PAPER, policy, SENSOR, CONFIG)
    for seed in (0, 5):
        env.reset(seed)
        rewards, steps = 0.0, 0
        while not env.done:
            step = env.step_policy()
            rewards += step.reward
            steps += 1
        alone = run_mission(PAPER, seed, policy, SENSOR, CONFIG)
        assert env.result.events == alone.events
        assert (env.result.exit_reason, env.result.survivors_found) == (
            alone.exit_reason, alone.survivors_found)
        assert rewards == alone.survivors_found - alone.robots_lost
        assert steps >= 1 and step.done
        with pytest.raises(RuntimeError, match='reset'):
            env.step(None)


def test_per_robot_orders_and_team_actions_reach_the_team() -> None:
    env = MissionEnv(PAPER, prepare('greedy', Tables(PAPER, None)), SENSOR, CONFIG)
    first = env.reset(0)
    assert first.robots == ('member_1', 'member_2', 'member_3')
    assert first.time_s == 1.0 and list(first.partition) == [1, 1, 2]
    assert list(first.working) == [1, 1, 1] and list(first.goals) == [0, 0]
    assert first.block_status.shape == (len(PAPER.blocks),)
    step = env.step({'member_1': 2, 'member_3': 2})  # member_3 is already there
    assert step.refused == 1 and list(step.observation.partition) == [2, 1, 2]
    assert env.result.orders_by_source['policy'] == 1
    # Team action p r + i: robot i on standby (0-based); then p r + p is NOOP.
    step = env.step(3 * 2 + 1)
    assert list(step.observation.active) == [1, 0, 1]
    assert env.step(3 * 2 + 1).refused == 1  # already on standby
    step = env.step(1 * 2 + 0)  # robot 1 (member_2) to partition 1: active again
    assert list(step.observation.active) == [1, 1, 1]
    assert env.step(9).refused == 0  # NOOP
    for bad in ({'nobody': 1}, {'member_1': 3}, 10):
        with pytest.raises(ValueError):
            env.step(bad)


def test_a_team_of_any_size_steps() -> None:
    six = parse_building(SIX_ROBOTS, 'six.yaml')
    env = MissionEnv(six, prepare('greedy', Tables(six, None)), SENSOR, CONFIG)
    observation = env.reset(1)
    assert len(observation.robots) == 6 and observation.working.shape == (6,)
    total = 0.0
    rng = np.random.default_rng(0)
    while not env.done:
        orders = {name: int(rng.integers(0, 3)) for name in observation.robots[:3]}
        step = env.step(orders)
        observation, total = step.observation, total + step.reward
    assert total == env.result.survivors_found - env.result.robots_lost
    assert env.result.exit_reason in ('all survivors found', 'all robots lost', 'timeout')


def test_the_planned_members_serve_a_team_too_large_for_the_leader_model() -> None:
    # crowd.yaml: six robots whose leader MDP is too large even with robots alike; the
    # proposed members come without it, under the frontier leader's policy name.
    crowd = load_building(Path(__file__).parent / 'buildings' / 'crowd.yaml')
    tables = Tables(crowd, None)
    env = MissionEnv(crowd, prepare('greedy/proposed', tables), SENSOR, CONFIG)
    assert tables._leader is None
    observation = env.reset(0)
    assert len(observation.robots) == 6
    step = env.step({observation.robots[0]: 2})
    assert step.observation.partition[0] == 2 and not step.refused
    while not env.done:
        env.step(None)
    assert env.result.survivors_found >= 1
