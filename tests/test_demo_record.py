"""
``scripts/demo.sh --record FILE.mcap`` records the mission: every node's topics, decoded.

The demo runs a short mission (its timeout ends it), the recorder is one more process it
starts and stops like the nodes; the file is read back with ``mcap`` and
``mcap-ros2-support``. Topic names are matched by their last part, so the test holds
whether the team runs in the root namespace or in one of its own.
"""

from __future__ import annotations

from collections import Counter
import json
from pathlib import Path
import subprocess

from harness import SCRIPTS
from hrl_search_core.building import load_building
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import pytest

pytestmark = pytest.mark.system


def test_demo_records_every_node_to_mcap(ros_domain: int, tmp_path: Path) -> None:
    output = tmp_path / 'mission.mcap'
    result = subprocess.run(
        [str(SCRIPTS / 'demo.sh'), '--seed', '1', '--timeout', '40', '--run-dir',
         str(tmp_path / 'run'), '--record', str(output)],
        capture_output=True, text=True, timeout=400, stdin=subprocess.DEVNULL)
    assert 'Traceback' not in result.stdout + result.stderr, result.stderr[-3000:]
    json.loads(result.stdout.strip().splitlines()[-1])
    assert output.exists(), (tmp_path / 'run' / 'recorder.log').read_text()

    robots = set(load_building().robot_names)
    counts: Counter[str] = Counter()
    heartbeat_names: set[str] = set()
    with output.open('rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        for schema, channel, _, decoded in reader.iter_decoded_messages():
            counts[channel.topic] += 1
            if channel.topic.endswith('/heartbeat'):
                assert schema.name == 'hrl_search_msgs/msg/Heartbeat'
                heartbeat_names.add(decoded.robot_name)
    assert summary.statistics.message_count == sum(counts.values())
    topics = set(counts)
    assert '/clock' in topics
    assert any(t.endswith('team_state') for t in topics), sorted(topics)
    assert any(t.endswith('/camera/image_raw') for t in topics), sorted(topics)
    assert heartbeat_names == robots, (heartbeat_names, sorted(topics))
    assert counts['/clock'] > 10
