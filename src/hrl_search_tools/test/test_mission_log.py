"""The demo's record of a mission: ground truth checked, orders by source, the status line."""

from hrl_search_core.building import load_building
from hrl_search_msgs.msg import GroundTruth
from hrl_search_tools.mission_log import BadTruth, make_truth, MissionLog
from hrl_search_tools.mission_run import truth_of
import pytest

BUILDING = load_building()


def truth_message(status: int = 1) -> GroundTruth:
    message = GroundTruth()
    blocks = BUILDING.blocks
    message.step = 3
    message.block_partition = [p for p, _ in blocks]
    message.block_number = [b for _, b in blocks]
    message.block_status = [status] * len(blocks)
    message.survivor_present = [b in BUILDING.survivors for b in blocks]
    message.robot_names = BUILDING.robot_names
    message.robot_partition = [r.start[0] for r in BUILDING.robots]
    message.robot_block = [r.start[1] for r in BUILDING.robots]
    message.robot_alive = [True, False, True]
    message.robot_moves = [0, 1, 2]
    return message


def test_a_good_ground_truth_message_is_read() -> None:
    truth = truth_of(BUILDING, truth_message(), 4.5)
    assert truth.step == 3 and truth.sim_time_s == 4.5
    assert truth.survivors == frozenset(BUILDING.survivors)
    assert truth.alive == {'member_1': True, 'member_2': False, 'member_3': True}
    assert truth.positions['member_2'] == (1, 2)


def test_an_out_of_range_status_is_refused_and_the_map_never_sees_it() -> None:
    with pytest.raises(BadTruth, match='status 50'):
        truth_of(BUILDING, truth_message(status=50), 1.0)
    bad = truth_message()
    bad.robot_names = ['member_1', 'member_9', 'member_3']
    with pytest.raises(BadTruth, match="robot 'member_9'"):
        truth_of(BUILDING, bad, 1.0)
    with pytest.raises(BadTruth, match='different lengths'):
        make_truth(BUILDING, 0.0, 0, [1], [1, 2], [1], [False], [], [], [], [], [])
    with pytest.raises(BadTruth, match=r'block \(3, 1\)'):
        make_truth(BUILDING, 0.0, 0, [3], [1], [1], [False], [], [], [], [], [])


def test_bad_reports_are_dropped_and_counted() -> None:
    log = MissionLog(BUILDING)
    log.on_truth(truth_of(BUILDING, truth_message(), 1.0))
    log.on_report((1, 1), 50, False)
    log.on_report((9, 9), 1, False)
    log.on_report((1, 1), 1, False)
    assert log.dropped['block_status'] == 2 and log.frames_classified == 1
    assert log.summary('timeout', 1.0, 'map.png')['dropped_messages'] == {'block_status': 2}


def test_orders_are_counted_by_source_and_shown() -> None:
    log = MissionLog(BUILDING)
    assert log.status_line(0.0).endswith('robots 3 working, 0 standby, 0 lost | '
                                         'last order: none yet')
    for robot in BUILDING.robot_names:
        log.on_order(robot, 0.5, 'rule-initial', 'heard', False, 1)
    log.on_order('member_2', 6.0, 'policy', 'policy action 4', False, 2)
    log.on_order('member_1', 9.0, 'rule-heartbeat', 'no heartbeat for 2.0 s', True, 1)
    log.on_truth(truth_of(BUILDING, truth_message(), 10.0))  # member_2 destroyed
    assert log.orders_by_source() == {'policy': 0.2, 'rule-heartbeat': 0.2,
                                      'rule-initial': 0.6}
    summary = log.summary('timeout', 1.0, 'map.png')
    assert summary['orders_total'] == 5
    assert [e['robot'] for e in summary['reassignments']] == ['member_2']
    assert summary['standby_events'][0]['reason'] == 'rule-heartbeat: no heartbeat for 2.0 s'
    assert log.status_line(10.0) == (
        'sim  10.0 s | survivors 0/2 | robots 1 working, 1 standby, 1 lost | '
        'last order: member_1 standby (rule-heartbeat)')
