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
    log.on_report((1, 1), 50, False, 1.0)
    log.on_report((9, 9), 1, False, 1.0)
    log.on_report((1, 1), 1, False, 1.0)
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


def test_the_events_say_what_happened_when_in_sim_time_order() -> None:
    log = MissionLog(BUILDING)
    start = truth_message()
    start.robot_alive = [True, True, True]
    log.on_truth(truth_of(BUILDING, start, 0.04))
    log.on_order('member_1', 0.52, 'rule-initial', 'heard', False, 1)
    moved = truth_message()
    moved.robot_alive = [True, False, True]
    moved.robot_block = [4, 2, 1]  # member_1 to 1.4; member_2 destroyed where it was
    moved.block_status = [2 if b == (1, 3) else 1 for b in BUILDING.blocks]
    log.on_truth(truth_of(BUILDING, moved, 9.32))
    survivor = BUILDING.survivors[0]
    log.on_report(survivor, 1, True, 9.52)  # the frame after the arrival; no truth since
    log.on_report(survivor, 1, True, 10.04)  # found once
    log.on_order('member_3', 9.1, 'policy', 'policy action 2', False, 2)  # heard late
    events = log.event_lines()
    assert events[:3] == ['0.04 s: member_1 in block 1.1', '0.04 s: member_2 in block 1.2',
                          '0.04 s: member_3 in block 2.1']
    assert events[3:] == [
        '0.52 s: order member_1 partition 1 (rule-initial)',
        '9.10 s: order member_3 partition 2 (policy)',
        '9.32 s: fire in block 1.3', '9.32 s: member_1 in block 1.4',
        '9.32 s: member_2 destroyed',
        f'9.52 s: survivor found in block {survivor[0]}.{survivor[1]}']
    assert log.summary('timeout', 1.0, 'map.png')['events'] == events
    assert log.summary('timeout', 1.0, 'map.png')['sim_time_s'] == 9.32  # the last truth
    assert log.last_found_s == 9.52
    second = BUILDING.survivors[1]
    log.on_report(second, 1, True, 18.52)
    assert log.exit_reason() == 'all survivors found'
    # The mission ends at the frame of the last find, not at the last truth (9.32 s).
    assert log.summary('all survivors found', 1.0, 'map.png')['sim_time_s'] == 18.52
