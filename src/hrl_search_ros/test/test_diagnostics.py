"""The key/values of /diagnostics, built without ROS running."""

from hrl_search_ros.diagnostics import (
    drop_values, ERROR, heartbeat_values, OK, qtable_values, RateMeter, status, WARN)


def test_heartbeat_ages_warn_for_a_silent_or_never_heard_robot():
    level, text, values = heartbeat_values(10.0, {'a': 9.5, 'b': 7.0, 'c': None}, 2.0)
    assert level == WARN and 'b' in text and 'c' in text and 'a' not in text.split(': ')[1]
    assert dict(values) == {'heartbeat age a': '0.50 s', 'heartbeat age b': '3.00 s',
                            'heartbeat age c': 'never heard'}
    assert heartbeat_values(10.0, {'a': 9.5}, 2.0)[0] == OK


def test_drops_are_a_total_and_a_count_per_field():
    assert drop_values({'heartbeat.energy': 2, 'battery.percentage': 1}) == [
        ('dropped messages', '3'), ('dropped battery.percentage', '1'),
        ('dropped heartbeat.energy', '2')]
    assert drop_values({}) == [('dropped messages', '0')]


def test_qtable_state_is_ok_never_or_an_error():
    level, text, values = qtable_values('/q/member_1.npz', 12.5, 40, 2048, None)
    assert level == OK and dict(values)['qtable rows'] == '40'
    assert dict(values)['qtable bytes'] == '2048' and dict(values)['qtable save'] == 'ok'
    assert dict(qtable_values('/q', None, 0, 0, None)[2])['qtable last save'] == 'never'
    level, text, values = qtable_values('/q', None, 0, 0, 'disk full')
    assert level == ERROR and 'disk full' in text and dict(values)['qtable save'] == 'error'


def test_a_rate_is_events_per_second_over_the_window():
    meter = RateMeter(window_s=5.0)
    for tick in range(10):
        meter.tick(tick * 0.5)  # 2 per second
    assert meter.rate(4.5) == 2.0 and meter.total == 10
    assert meter.rate(100.0) == 0.0


def test_a_status_carries_level_name_and_values():
    message = status('/leader: team', 'leader', WARN, 'late', [('k', 'v')])
    assert message.level == WARN and message.name == '/leader: team'
    assert [(kv.key, kv.value) for kv in message.values] == [('k', 'v')]
