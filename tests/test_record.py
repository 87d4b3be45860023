"""
scripts/record.sh writes an MCAP file in rosbag2's layout that reads back decoded.

Real publishers in other processes: support/publish_rate.py (a known number of strings)
and support/publish_samples.py (one latched message of each hrl_search_msgs type). The file
is read with the ``mcap`` reader and decoded with ``mcap-ros2-support``, as Foxglove would.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path
import signal
import sys
import time

from ament_index_python.packages import get_package_share_directory
from harness import Processes, SCRIPTS, SUPPORT
from hrl_search_tools.record import dependencies, message_definition
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import pytest
from samples import samples
import yaml

COUNT = 30


def test_message_definition_has_every_type_it_uses() -> None:
    text = message_definition('hrl_search_msgs/msg/TeamState')
    share = Path(get_package_share_directory('hrl_search_msgs'))
    assert text.startswith((share / 'msg' / 'TeamState.msg').read_text())
    assert '\nMSG: hrl_search_msgs/RobotState\n' in text
    assert '\nMSG: builtin_interfaces/Time\n' in text
    assert text.count('\nMSG: builtin_interfaces/Time\n') == 1
    assert dependencies('uint8 A=1\nfoo/Bar[<=3] b  # c\nBaz z\nstring<=5 s\n', 'p') \
        == ['foo/Bar', 'p/Baz']


@pytest.mark.system
def test_a_recording_reads_back_with_topics_counts_and_fields(
        processes: Processes, tmp_path: Path) -> None:
    output = tmp_path / 'graph.mcap'
    processes.start('samples', [sys.executable, str(SUPPORT / 'publish_samples.py')])
    recorder = processes.start('recorder', [str(SCRIPTS / 'record.sh'), str(output)])
    # The recorder subscribes once it has discovered the samples; then the counted topic.
    deadline = time.monotonic() + 60
    while 'recording /samples/heartbeat' not in processes.log(recorder):
        assert time.monotonic() < deadline and recorder.poll() is None, processes.log(recorder)
        time.sleep(0.2)
    publisher = processes.start('rate', [sys.executable, str(SUPPORT / 'publish_rate.py'),
                                         '/rate/chatter', '20', str(COUNT)])
    deadline = time.monotonic() + 60
    while 'recording /rate/chatter' not in processes.log(recorder) and time.monotonic() < deadline:
        time.sleep(0.2)
    time.sleep(COUNT / 20 + 3.0)
    recorder.send_signal(signal.SIGTERM)
    assert recorder.wait(timeout=30) == 0, processes.log(recorder)
    processes.stop(publisher)

    with output.open('rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        summary = reader.get_summary()
        assert summary is not None
        assert header.profile == 'ros2'
        channels = {c.topic: c for c in summary.channels.values()}
        schemas = summary.schemas
        assert channels['/rate/chatter'].message_encoding == 'cdr'
        chatter_schema = schemas[channels['/rate/chatter'].schema_id]
        assert chatter_schema.name == 'std_msgs/msg/String'
        assert chatter_schema.encoding == 'ros2msg'
        qos = yaml.safe_load(channels['/samples/heartbeat'].metadata['offered_qos_profiles'])
        assert qos[0]['durability'] == 'transient_local'
        counts: Counter[str] = Counter()
        chatter: list[str] = []
        heartbeat = None
        for _, channel, message, decoded in reader.iter_decoded_messages():
            counts[channel.topic] += 1
            assert message.log_time > 0
            if channel.topic == '/rate/chatter':
                chatter.append(decoded.data)
            if channel.topic == '/samples/heartbeat':
                heartbeat = decoded
    assert summary.statistics is not None
    assert summary.statistics.message_count == sum(counts.values())
    # The publisher starts once the recorder has matched, and the topic is reliable.
    assert chatter == [f'n={i}' for i in range(COUNT)]
    assert counts['/samples/heartbeat'] == 1
    sample = samples()['heartbeat']
    assert heartbeat is not None
    assert (heartbeat.robot_name, heartbeat.sequence, heartbeat.energy, heartbeat.partition) \
        == (sample.robot_name, sample.sequence, sample.energy, sample.partition)
    assert heartbeat.header.stamp.sec == sample.header.stamp.sec
