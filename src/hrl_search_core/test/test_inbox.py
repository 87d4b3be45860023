"""Inputs used by their stamps (hrl_search_core.inbox): the same actions in any arrival order."""

import itertools
import random

from hrl_search_core.inbox import Inbox, MAX_HELD
import pytest


def test_an_input_waits_until_the_delay_after_its_stamp() -> None:
    inbox: Inbox[str] = Inbox(0.25)
    inbox.put(1.0, 'a', 'report at 1.0')
    assert inbox.take(1.1) == []  # the frame at 1.1 is too soon: it may not have come yet
    assert inbox.take(1.24) == []
    assert inbox.take(1.25) == ['report at 1.0']
    assert inbox.take(5.0) == [] and len(inbox) == 0


def test_every_arrival_order_gives_the_same_actions() -> None:
    # Reports of two robots at 0.5 s steps, an order and a battery reading between them.
    inputs = [(0.52, (2, 'member_2', 0), 'm2 report 0'), (0.52, (2, 'member_1', 0), 'm1 report 0'),
              (1.04, (0, '', 3), 'order 3'), (1.04, (2, 'member_1', 1), 'm1 report 1'),
              (1.04, (3, '', 0), 'battery'), (1.52, (2, 'member_2', 1), 'm2 report 1')]
    actions = [0.52, 1.04, 1.52, 2.04]

    orders = list(itertools.permutations(inputs))
    results = set()
    for arrival in random.Random(0).sample(orders, 50) + [tuple(inputs)]:
        inbox: Inbox[str] = Inbox()
        for stamp, key, item in arrival:
            inbox.put(stamp, key, item)
        results.add(tuple(tuple(inbox.take(now)) for now in actions))
    assert results == {(
        (),
        ('m1 report 0', 'm2 report 0'),
        ('order 3', 'm1 report 1', 'battery'),
        ('m2 report 1',))}


def test_an_input_after_its_action_is_used_next_and_counted_late() -> None:
    inbox: Inbox[str] = Inbox(0.25)
    assert inbox.take(1.04) == []
    inbox.put(0.52, 'a', 'late report')  # due at 0.77, came after the action at 1.04
    inbox.put(1.04, 'a', 'in time')
    assert inbox.late == 1
    assert inbox.take(1.52) == ['late report', 'in time']


def test_a_full_inbox_drops_its_oldest_input_and_counts_it() -> None:
    inbox: Inbox[int] = Inbox(0.25)
    for i in range(MAX_HELD + 2):
        inbox.put(float(i), 0, i)
    assert len(inbox) == MAX_HELD and inbox.dropped == 2
    assert inbox.take(2.25) == [2]


def test_a_negative_delay_is_refused() -> None:
    with pytest.raises(ValueError, match='delay_s'):
        Inbox(-0.1)
