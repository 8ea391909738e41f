"""`scripts/replay.py BAG`: republish a recorded bag's topics with their contract QoS.

Every (or the chosen) recorded contract topic is published raw with its replay QoS
(`nerf_nav.nodes.qos.replay_qos`: latched topics stay latched), at `rate` x the
recorded timing (None: as fast as possible); /clock comes from the bag, so
use_sim_time nodes follow it. rclpy is imported only when playing.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

from nerf_nav.bag.reader import iter_raw, open_reader
from nerf_nav.bag.replay import schedule
from nerf_nav.contract import TOPICS


def play(bag: Path, *, rate: float | None = 1.0, topics: list[str] | None = None, loop: bool = False,
         domain_id: int | None = None, wait_s: float = 3.0) -> int:
    """Republish the bag; the exit status (2: a topic asked for is not in the bag)."""
    import rclpy

    from nerf_nav.bag.rerun import replay_publishers

    reader = open_reader(bag)
    recorded = {c.topic for c in reader.connections}
    reader.close()
    wanted = [t for t in TOPICS if t.name in recorded and (not topics or t.name in topics)]
    if topics:
        unknown = sorted(set(topics) - {t.name for t in wanted})
        if unknown:
            print(f"replay: topics not in {bag}: {unknown}", file=sys.stderr)
            return 2
    rclpy.init(domain_id=domain_id)
    node = rclpy.create_node("bag_replay")
    pubs = replay_publishers(node, wanted)
    names = [t.name for t in wanted]
    # Discovery takes ~0.5 s: give subscribers time to match before the first
    # (volatile) message; done early once every publisher has one.
    deadline = time.monotonic() + wait_s
    while time.monotonic() < deadline and not all(p.get_subscription_count() for p in pubs.values()):
        time.sleep(0.05)
    try:
        while True:
            messages = list(iter_raw(bag, names))
            offsets = schedule([m[2] for m in messages], rate)
            t0 = time.monotonic()
            for (topic, _type, _ts, raw), offset in zip(messages, offsets):
                delay = t0 + offset - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
                pubs[topic].publish(raw)
            print(f"replay: {len(messages)} messages of {len(names)} topics in {time.monotonic() - t0:.1f} s")
            if not loop:
                break
        # Reliable messages still in flight die with the writer: wait for the acks.
        from rclpy.duration import Duration

        for pub in pubs.values():
            pub.wait_for_all_acked(Duration(seconds=2.0))
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
