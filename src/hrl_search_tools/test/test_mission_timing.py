"""The headless missions keep the live graph's timing: MissionConfig against the nodes' YAML."""

from pathlib import Path

from hrl_search_core.inbox import INPUT_DELAY_S
from hrl_search_core.member_agent import DEFAULT_KNOWLEDGE_TTL_S, DEFAULT_STAY_PERIOD_S
from hrl_search_core.member_health import HealthConfig
from hrl_search_core.mission.runner import MissionConfig
from hrl_search_core.mission.team_policies import DWELL_S, MEMBER_ALPHA, MEMBER_EPSILON
import yaml

ROOT = Path(__file__).resolve().parents[3]


def _params(path: str) -> dict[str, object]:
    document = yaml.safe_load((ROOT / path).read_text(encoding='utf-8'))
    return document['/**']['ros__parameters']


def test_mission_timing_is_the_live_graphs() -> None:
    sim = _params('sim/config/sim.yaml')
    leader = _params('src/leader_node/config/leader.yaml')
    member = _params('src/member_node/config/member.yaml')
    config = MissionConfig()
    assert config.move_duration_s == sim['move_duration']
    assert config.frame_period_s == sim['camera_period']
    assert config.world_step_period_s == sim['world_step_period']
    assert config.battery_period_s == sim['battery_period']
    assert config.heartbeat_period_s == member['heartbeat_period'] == leader['heartbeat_period']
    assert config.heartbeat_timeout_s == leader['heartbeat_timeout']
    assert config.decision_period_s == leader['decision_period']
    assert config.team_state_period_s == leader['team_state_period']
    assert config.dynamics.destroy_probability == sim['destroy_probability']
    assert config.dynamics.energy_per_move == sim['energy_per_move']
    assert config.dynamics.energy_per_stay == sim['energy_per_stay']
    assert DWELL_S == leader['policy_dwell']
    health = HealthConfig()
    assert health.camera_timeout_s == member['camera_timeout']
    assert health.low_fuel_threshold == member['low_fuel_threshold']
    assert DEFAULT_KNOWLEDGE_TTL_S == member['knowledge_ttl']
    assert DEFAULT_STAY_PERIOD_S == member['stay_period'], 'headless members step on due()'
    # Inputs by their stamps: a frame's reports and orders are used at the next frame, in
    # the live graph (inbox, the sim's command delay) as in the runner's tick order.
    assert sim['command_delay'] == INPUT_DELAY_S < config.frame_period_s
    assert (MEMBER_ALPHA, MEMBER_EPSILON) == (member['learning_rate'], member['epsilon'])
