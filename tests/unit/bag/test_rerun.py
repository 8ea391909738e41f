"""The --rerun harness's plain parts (nerf_nav.bag.rerun): run info, inputs, comparison."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from nerf_nav.bag import rerun as rr


def test_comparison_match_and_mismatch_report():
    c = rr.CommandComparison(tolerance=1e-3)
    c.add(0, (1, 5), (0.5, 0.1), (0.5, 0.1004))
    assert c.ok and c.compared == 1
    assert c.report() == ["replay --rerun: 1 frames compared, max |command difference| 4.00e-04 "
                          "(tolerance 0.001): MATCH"]
    for k in range(1, 8):
        c.add(k, (2, k), (0.5, 0.0), (0.4, 0.0))
    assert not c.ok and len(c.mismatches) == rr.MAX_LISTED
    assert c.report()[0] == ("replay --rerun: frame 1 (t=2.000000001): recorded v=0.500 w=0.000, "
                             "re-run v=0.400 w=0.000")
    assert c.report()[-1].endswith("8 frames compared, max |command difference| 1.00e-01 (tolerance 0.001): MISMATCH")
    assert not rr.CommandComparison(1e-3).ok  # nothing compared is no match


def test_run_info_refusals(tmp_path):
    with pytest.raises(rr.RerunRefused, match="nerf_nav_run.json missing: --rerun needs a bag recorded by"):
        rr.load_run_info(tmp_path)
    (tmp_path / "nerf_nav_run.json").write_text(json.dumps({"lockstep": False}))
    with pytest.raises(rr.RerunRefused, match="only for lockstep recordings"):
        rr.load_run_info(tmp_path)
    (tmp_path / "nerf_nav_run.json").write_text(json.dumps({"lockstep": True, "params_file": "p.yaml"}))
    info = rr.load_run_info(tmp_path)
    with pytest.raises(rr.RerunRefused, match="p.yaml missing: the run used parameter overrides"):
        rr.overrides_file(tmp_path, info)
    (tmp_path / "p.yaml").write_text("{}")
    assert rr.overrides_file(tmp_path, info) == tmp_path / "p.yaml"
    assert rr.overrides_file(tmp_path, {}) is None


def test_inputs_resolve_to_this_checkout(tmp_path):
    info = {"scenario_file": "/elsewhere/tiny.yaml", "map": str(tmp_path / "gone.nerfmap")}
    scenario = rr.run_scenario_file(info)
    assert scenario.name == "tiny.yaml" and scenario.exists()
    assert rr.candidate_map(info, None, scenario).parts[-3:] == ("data", "maps", "tiny.nerfmap")
    mine = tmp_path / "mine.nerfmap"
    mine.write_text("x")
    assert rr.candidate_map(info, mine, scenario) == mine


def test_a_recorded_scenario_is_that_file_where_it_exists_else_the_shipped_one(tmp_path, monkeypatch):
    from nerf_nav.paths import REPO_ROOT, recorded_scenario, scenario_path

    mine = tmp_path / "site.yaml"
    mine.write_text("x")
    assert recorded_scenario(mine, "tiny") == mine.resolve()  # absolute and present: that file
    shipped = scenario_path("tiny")
    rel = shipped.relative_to(REPO_ROOT)
    monkeypatch.chdir(tmp_path)  # relative to the repository, from any working directory
    assert recorded_scenario(str(rel)) == shipped.resolve()
    assert recorded_scenario("site.yaml") == mine.resolve()  # relative to the working directory
    assert recorded_scenario("/elsewhere/tiny.yaml") == shipped  # gone: the shipped file of its name
    assert recorded_scenario("/elsewhere/x.yaml", "tiny") == shipped  # ... or of the run's site name
    assert recorded_scenario(None, "tiny") == shipped
    assert not recorded_scenario("/elsewhere/generated_9.yaml").exists()  # the caller reports it
    (tmp_path / "tiny.yaml").write_text("x")  # a file of that name in the working directory is not it
    assert recorded_scenario("/elsewhere/tiny.yaml") == shipped


def test_rerun_of_a_bag_without_run_info_is_exit_2_without_rclpy(tmp_path):
    code = ("import sys; from pathlib import Path; from nerf_nav.bag.rerun import rerun\n"
            f"code = rerun(Path({str(tmp_path)!r}))\n"
            "assert 'rclpy' not in sys.modules\n"
            "sys.exit(code)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 2, out.stderr
    assert out.stderr.startswith(f"replay: {tmp_path / 'nerf_nav_run.json'} missing")


def _frame_bag(path, frame_secs, frames_published):
    """A bag with complete sensor frames at `frame_secs` (default-valued messages of the
    contract's types) and a last status saying the simulator published `frames_published`."""
    from rclpy.serialization import serialize_message

    from nerf_nav.bag.replay import _FRAME_TOPICS
    from nerf_nav.bag.writer import BagWriter
    from nerf_nav.contract import topic
    from nerf_nav.nodes.recorder_node import message_class

    writer = BagWriter(path, [topic(name) for name in (*_FRAME_TOPICS, "/rover/status")])
    for sec in frame_secs:
        for name in _FRAME_TOPICS:
            msg = message_class(topic(name).msg_type)()
            msg.header.stamp.sec, msg.header.stamp.nanosec = sec, 1
            writer.write(name, sec * 10**9, serialize_message(msg))
    status = message_class("nerf_nav_msgs/msg/RoverStatus")()
    status.frames = frames_published
    writer.write("/rover/status", 10**12, serialize_message(status))
    writer.close()


def test_a_bag_that_lost_frames_is_not_re_run(tmp_path):
    """Frames missing from a bag (a recorder subscribed late) make the re-run start from
    another state: every command would differ. The harness says so instead (exit 2)."""
    from nerf_nav.bag.replay import load_recorded_run

    _frame_bag(tmp_path / "complete", [0, 1, 2], 3)
    run = load_recorded_run(tmp_path / "complete")
    assert len(run.frames) == 3 and run.frames_published == 3 and run.lost_frames() == 0
    _frame_bag(tmp_path / "lossy", [2, 3], 4)
    run = load_recorded_run(tmp_path / "lossy")
    assert run.frames_published == 4 and run.lost_frames() == 2 and run.frames[0].stamp == (2, 1)
