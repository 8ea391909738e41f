"""One QoS table (nerf_nav.qos_table) behind the rclpy profiles (nodes/qos.py), the bag's
stored QoS (bag/writer.py), the recorder's and the replay's profiles."""
from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rosbags.interfaces import QosDurability, QosReliability

from nerf_nav import qos_table
from nerf_nav.contract import TOPICS
from nerf_nav.nodes import qos
from support.tests_contract import EXPECTED_QOS

R, BE = ReliabilityPolicy.RELIABLE, ReliabilityPolicy.BEST_EFFORT
V, TL = DurabilityPolicy.VOLATILE, DurabilityPolicy.TRANSIENT_LOCAL


def _p(depth, rel, dur):
    return QoSProfile(depth=depth, reliability=rel, durability=dur, history=HistoryPolicy.KEEP_LAST)


def test_rclpy_profiles_are_the_contract():
    assert qos.SENSOR == qos_profile_sensor_data
    assert qos.SENSOR_OUT == _p(10, R, V)
    assert qos.RELIABLE == _p(10, R, V) and qos.CLOCK == _p(10, R, V)
    assert qos.LOCAL_COSTMAP == _p(1, R, V) and qos.LATCHED == _p(1, R, TL)
    assert qos.LOCAL_COSTMAP_IN == _p(20, R, V) and qos.LATCHED_IN == _p(20, R, TL)
    assert set(qos.BY_NAME) == set(qos.PUBLISHED_BY_NAME) == set(qos_table.PROFILES) == set(qos_table.PUBLISHED)
    assert {t.qos for t in TOPICS} <= set(qos.BY_NAME)
    assert qos.BY_NAME["sensor"] == qos.SENSOR and qos.PUBLISHED_BY_NAME["sensor"] == qos.SENSOR_OUT


def test_published_table_agrees_with_the_contract_tests_oracle():
    # tests/support/tests_contract.EXPECTED_QOS is written independently (docs/graph.md)
    for name, (reliability, durability) in EXPECTED_QOS.items():
        p = qos.PUBLISHED_BY_NAME[name]
        assert (p.reliability, p.durability) == (reliability, durability), name


def test_bag_stores_the_contract_profiles():
    from nerf_nav.bag.writer import QOS_PROFILES

    expected = {"sensor": (QosReliability.BEST_EFFORT, QosDurability.VOLATILE, 5),
                "reliable": (QosReliability.RELIABLE, QosDurability.VOLATILE, 10),
                "local_costmap": (QosReliability.RELIABLE, QosDurability.VOLATILE, 1),
                "latched": (QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL, 1),
                "clock": (QosReliability.RELIABLE, QosDurability.VOLATILE, 10)}
    assert {n: (q.reliability, q.durability, q.depth) for n, q in QOS_PROFILES.items()} == expected


def test_recorder_and_replay_profiles():
    from nerf_nav.nodes.recorder_node import recording_qos

    assert recording_qos("sensor") == _p(200, R, V)  # asks for reliable: lose no frame
    assert recording_qos("latched") == _p(200, R, TL)
    assert recording_qos("local_costmap") == _p(200, R, V)
    assert qos.replay_qos("sensor") == _p(1000, R, V)
    assert qos.replay_qos("clock") == _p(1000, R, V)
    assert qos.replay_qos("latched") == qos.LATCHED  # latched keeps depth 1


def test_writer_and_table_need_no_rclpy():
    import subprocess
    import sys

    code = "import sys, nerf_nav.qos_table, nerf_nav.bag.writer; assert 'rclpy' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)
