"""config/sros2_policy.xml grants each node exactly its topics of the
docs/ros-interface.md's "Topics" table: only the planner publishes /plan, only the
simulator the states and /clock, robot i only its own command and /ready."""
import xml.etree.ElementTree as ET
from pathlib import Path

from transport_common.ros import interfaces as topics

POLICY = Path(__file__).resolve().parent.parent / 'config' / 'sros2_policy.xml'
HOUSEKEEPING = {'/rosout', '/parameter_events'}


def _grants() -> dict[str, dict[str, set[str]]]:
    out = {}
    for enclave in ET.parse(POLICY).getroot().iter('enclave'):
        grants: dict[str, set[str]] = {'publish': set(), 'subscribe': set()}
        for block in enclave.iter('topics'):
            for kind in grants:
                if block.get(kind) == 'ALLOW':
                    grants[kind] |= {t.text or '' for t in block.iter('topic')} - HOUSEKEEPING
        out[str(enclave.get('path')).rsplit('/', 1)[1]] = grants
    return out


def test_each_node_may_publish_only_its_own_topics():
    grants = _grants()
    assert grants['planner']['publish'] == {topics.PLAN, topics.PLAN_MARKERS}
    publishers = {topic: {node for node, g in grants.items() if topic in g['publish']}
                  for topic in (topics.PLAN, topics.OBJECT_ODOM, topics.CLOCK, topics.READY)}
    assert publishers[topics.PLAN] == {'planner'}
    assert publishers[topics.OBJECT_ODOM] == publishers[topics.CLOCK] == {'sim'}
    assert publishers[topics.READY] == {f'robot_{k}' for k in range(4)}
    for k in range(4):
        assert grants[f'robot_{k}']['publish'] == {topics.EFFORT_COMMAND, topics.READY}
        assert topics.robot_topic(k, topics.EFFORT_COMMAND) in grants['sim']['subscribe']
        assert topics.robot_topic(k, topics.JOINT_STATES) in grants['sim']['publish']
    assert grants['transport_run_monitor']['publish'] == set()
