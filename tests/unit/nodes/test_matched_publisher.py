"""runtime.MatchedPublisher: the first messages wait until the topic's subscriptions are matched."""
from __future__ import annotations

import pytest

from nerf_nav.nodes import runtime


class FakePub:
    def __init__(self):
        self.topic_name = "/local_costmap"
        self.matched = 0
        self.sent = []

    def get_subscription_count(self):
        return self.matched

    def publish(self, msg):
        self.sent.append(msg)


class FakeTimer:
    def __init__(self, fn):
        self.fn, self.running = fn, True

    def cancel(self):
        self.running = False

    def reset(self):
        self.running = True


class FakeLogger:
    def __init__(self):
        self.warnings = []

    def warning(self, text):
        self.warnings.append(text)


class FakeEndpoint:
    def __init__(self, node_name):
        self.node_name = node_name


class FakeNode:
    def __init__(self):
        self.pub, self.seen, self.logger = FakePub(), ["updater", "arc_selector"], FakeLogger()

    def create_publisher(self, _msg_type, _topic, _qos):
        return self.pub

    def count_subscribers(self, _topic):
        return len(self.seen)

    def get_subscriptions_info_by_topic(self, _topic):
        return [FakeEndpoint(n) for n in self.seen]

    def get_logger(self):
        return self.logger


class FakeGuard:
    def timer(self, _period, fn, _what):
        self.made = FakeTimer(fn)
        return self.made


@pytest.fixture
def clock(monkeypatch):
    now = [100.0]
    monkeypatch.setattr(runtime.time, "monotonic", lambda: now[0])
    return now


def test_messages_wait_for_the_match_and_keep_their_order(clock):
    node, guard = FakeNode(), FakeGuard()
    pub = runtime.MatchedPublisher(node, guard, object, "/local_costmap", None)
    assert not guard.made.running  # idle until a message waits
    pub.publish("frame 0")
    pub.publish("frame 1")
    assert node.pub.sent == [] and guard.made.running
    node.pub.matched = 1
    guard.made.fn()
    assert node.pub.sent == []  # one of the two seen subscriptions still unmatched
    node.pub.matched = 2
    guard.made.fn()
    assert node.pub.sent == ["frame 0", "frame 1"] and not guard.made.running
    node.pub.matched = 0  # a subscription gone or a later one: the gate stays open
    pub.publish("frame 2")
    assert node.pub.sent[-1] == "frame 2" and node.logger.warnings == []


def test_an_unmatched_subscription_delays_only_up_to_the_wait(clock):
    node, guard = FakeNode(), FakeGuard()
    pub = runtime.MatchedPublisher(node, guard, object, "/local_costmap", None, max_wait_s=10.0)
    pub.publish("frame 0")
    clock[0] += 9.0
    guard.made.fn()
    assert node.pub.sent == []
    clock[0] += 2.0
    guard.made.fn()
    assert node.pub.sent == ["frame 0"] and "publishing anyway" in node.logger.warnings[0]
    pub.publish("frame 1")  # never waits again
    assert node.pub.sent == ["frame 0", "frame 1"]


def test_a_matched_topic_publishes_at_once(clock):
    node, guard = FakeNode(), FakeGuard()
    node.pub.matched = 2
    pub = runtime.MatchedPublisher(node, guard, object, "/local_costmap", None)
    pub.publish("frame 0")
    assert node.pub.sent == ["frame 0"] and not guard.made.running


def test_an_outside_subscriber_does_not_stand_in_for_an_expected_node(clock):
    # the launcher and a test node are seen and matched; the recorder is neither yet
    node, guard = FakeNode(), FakeGuard()
    node.seen, node.pub.matched = ["launcher", "test_node"], 2
    pub = runtime.MatchedPublisher(node, guard, object, "/cmd_vel_stamped", None,
                                   expected=frozenset({"recorder"}))
    pub.publish("frame 0")
    assert node.pub.sent == []
    node.seen = ["launcher", "test_node", "recorder"]  # seen, not matched yet
    guard.made.fn()
    assert node.pub.sent == []
    node.pub.matched = 3
    guard.made.fn()
    assert node.pub.sent == ["frame 0"]


def test_expected_nodes_are_a_set_of_names_not_a_string():
    with pytest.raises(TypeError, match="set of node names"):
        runtime.MatchedPublisher(FakeNode(), FakeGuard(), object, "/cmd_vel_stamped", None, expected="recorder")


def test_wanted_subscriptions_are_the_seen_ones_plus_the_unseen_expected_nodes():
    node = FakeNode()
    node.seen = ["launcher", "sim_node"]
    assert runtime.wanted_subscriptions(node, "/cmd_vel_stamped") == 2
    assert runtime.wanted_subscriptions(node, "/cmd_vel_stamped", frozenset({"sim_node", "recorder"})) == 3
    node.seen = ["launcher", "sim_node", "sim_node"]  # two subscriptions of one node count twice
    assert runtime.wanted_subscriptions(node, "/cmd_vel_stamped", frozenset({"sim_node"})) == 3


def test_expected_subscribers_come_from_the_contract_and_the_started_nodes():
    from nerf_nav.contract import expected_subscribers
    from nerf_nav.launch.graph import ALL_NODES, PLANNING_NODES, graph_params, mission_nodes
    from nerf_nav.paths import scenario_path

    assert expected_subscribers("/odom", ALL_NODES) == {"stereo_costmap", "global_planner", "arc_selector", "recorder"}
    assert expected_subscribers("/local_costmap", ALL_NODES) == {"costmap_updater", "arc_selector", "sim_node",
                                                                 "recorder"}
    assert expected_subscribers("/local_costmap", PLANNING_NODES) == {"costmap_updater", "arc_selector"}  # a re-run
    assert expected_subscribers("/cmd_vel_stamped", ALL_NODES) == {"sim_node", "recorder"}  # lockstep sim + recorder
    assert expected_subscribers("/cmd_vel_stamped", ALL_NODES, lockstep=False) == {"recorder"}
    assert expected_subscribers("/plan", ALL_NODES) == set()  # latched: nothing is lost to a late match
    assert "recorder" not in mission_nodes(None) and mission_nodes("bag")[0] == "recorder"
    params = graph_params(scenario_path("tiny.yaml"), scenario_path("tiny.yaml"), "none", True, 0, None)
    assert params["sim_node"]["graph_nodes"] == ",".join(mission_nodes(None))
    assert graph_params(scenario_path("tiny.yaml"), scenario_path("tiny.yaml"), "none", True, 0, None,
                        PLANNING_NODES)["stereo_costmap"]["graph_nodes"] == ",".join(PLANNING_NODES)
