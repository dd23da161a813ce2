"""config/foxglove_layout.json (README and docs/usage.md: opening run.mcap in Foxglove) refers
only to topics the recording has, with fields their message types have."""
import json
import re
from pathlib import Path

from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry

from transport_common.ros import interfaces as topics
from transport_msgs.msg import Ready, SafetyStatus

LAYOUT = Path(__file__).resolve().parent.parent / 'config' / 'foxglove_layout.json'
TYPES = {topics.OBJECT_ODOM: Odometry, topics.READY: Ready, topics.SAFETY: SafetyStatus,
         **{topics.robot_topic(k, topics.GRASP_WRENCH): WrenchStamped for k in range(4)}}
MARKERS = {topics.WORKSPACE_MARKERS, topics.PLAN_MARKERS, topics.FOOTPRINT}


def _message_paths(layout) -> list[str]:
    out = []
    for config in layout['configById'].values():
        out += [p['value'] for p in config.get('paths', [])]
        if 'topicPath' in config:
            out.append(config['topicPath'])
    return out


def test_every_path_names_a_recorded_topic_and_a_real_field():
    layout = json.loads(LAYOUT.read_text())
    assert set(layout['configById']['3D!transport']['topics']) == MARKERS
    for path in _message_paths(layout):
        topic, _, fields = re.match(r'(/[\w/]+?)(\.|$)(.*)', path).groups()
        msg = TYPES[topic]()
        for name in filter(None, fields.split('.')):
            assert hasattr(msg, name), path
            msg = getattr(msg, name)
