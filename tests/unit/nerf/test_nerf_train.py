"""Training: a flat textured plane is recovered; checkpoints resume bit-exactly."""
from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest
import torch

from nerf_nav.errors import ConfigError
from nerf_nav.nerf.capture import load_capture
from nerf_nav.nerf.evaluate import evaluate_map
from nerf_nav.nerf.map import NerfMap
from nerf_nav.nerf.model import ModelConfig
from nerf_nav.nerf.train import TrainConfig, active_levels, fit, preset, progress_at, sharpness_at, train_nerf
from support.nerf_synthetic import SMALL_MODEL



@pytest.fixture(autouse=True)
def one_thread():
    """Small tensors: one thread is as fast and immune to a loaded machine's OpenMP stalls."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


def test_flat_plane_depth_recovered(flat_capture_dir):
    cap = load_capture(flat_capture_dir)
    # Start the elevation 0.5 m off the truth (base = mid of z range = -0.5 m; plane at 0).
    cap.aabb = cap.aabb + np.array([[0, 0, -3.0], [0, 0, 2.0]])
    cfg = TrainConfig(model=SMALL_MODEL, n_steps=100, rays_per_step=1024, sharpness_end=10.0,
                      checkpoint_every=0, device="cpu", seed=0, threads=1)
    model, metrics = fit(cap, cfg, progress=False)
    nmap = NerfMap.from_model(model, metrics["final_sharpness_per_m"])
    ev = evaluate_map(nmap, cap)
    # held-out views 10-20 m away: depth within 0.15 m (median), colours close
    assert ev["depth_median_ae_m"] < 0.15, ev
    assert ev["psnr_db"] > 20.0, ev
    _, z = nmap.surface(np.array([[0.0, 0.0], [5.0, -4.0], [-8.0, 6.0]]))
    np.testing.assert_allclose(z, 0.0, atol=0.15)


def test_resume_from_checkpoint_is_exact(terrain_capture_dir, tmp_path):
    cap = load_capture(terrain_capture_dir, with_depth=False)
    cfg = TrainConfig(model=SMALL_MODEL, n_steps=12, rays_per_step=256, checkpoint_every=6, device="cpu", seed=3, threads=1)
    ckpt = tmp_path / "run.ckpt"
    full, _ = fit(cap, cfg, ckpt, resume=False, progress=False)
    assert ckpt.is_file()  # written at step 6
    resumed, m = fit(cap, cfg, ckpt, resume=True, progress=False)
    assert m["steps"] == 12
    for a, b in zip(full.state_dict().values(), resumed.state_dict().values()):
        torch.testing.assert_close(a, b)


def test_train_nerf_writes_loadable_map(terrain_capture_dir, tmp_path):
    cfg = preset("tiny", n_steps=20, rays_per_step=512, device="cpu", threads=1)
    out = tmp_path / "maps" / "t.nerfmap"
    metrics = train_nerf(terrain_capture_dir, cfg, out, progress=False)
    assert out.is_file() and not out.with_suffix(".nerfmap.ckpt").exists()
    assert metrics["model_bytes"] == out.stat().st_size and metrics["steps"] == 20
    nmap = NerfMap.load(out)
    assert nmap.metadata["scenario"] == "synthetic"
    assert nmap.metadata["train_config"]["n_steps"] == 20
    assert TrainConfig.from_dict(nmap.metadata["train_config"]) == cfg
    assert len(nmap.metadata["capture_hash"]) == 16
    assert nmap.metadata["train_seed"] == cfg.seed and nmap.metadata["build"]["deterministic"] is True


def _busy_loop() -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", "while 1: pass"])


def test_map_hash_is_reproducible_under_load(terrain_capture_dir, tmp_path):
    """Step-based tiny preset on 2 threads: the same map hash idle and with a CPU hog beside it."""
    cfg = preset("tiny", n_steps=30, device="cpu", threads=2)
    assert cfg.time_budget_s == 0 and not cfg.schedule_by_time
    hashes = []
    for i, loaded in enumerate((False, True)):
        hog = _busy_loop() if loaded else None
        try:
            train_nerf(terrain_capture_dir, cfg, tmp_path / f"m{i}.nerfmap", resume=False, progress=False)
        finally:
            if hog is not None:
                hog.kill()
                hog.wait(timeout=10)
        hashes.append(NerfMap.load(tmp_path / f"m{i}.nerfmap").map_hash)
    assert hashes[0] == hashes[1]
    other = preset("tiny", n_steps=30, device="cpu", threads=2, seed=1)
    train_nerf(terrain_capture_dir, other, tmp_path / "m_seed1.nerfmap", resume=False, progress=False)
    assert NerfMap.load(tmp_path / "m_seed1.nerfmap").map_hash != hashes[0]  # --seed gives another map


def test_presets_are_step_based():
    for name in ("tiny", "default"):
        cfg = preset(name)
        assert cfg.time_budget_s == 0 and not cfg.schedule_by_time and cfg.threads > 0, name


def test_schedules():
    cfg = TrainConfig(n_steps=100, sharpness_start=1.0, sharpness_end=16.0, sharpness_anneal_frac=0.5,
                      coarse_to_fine_frac=0.5)
    assert sharpness_at(cfg, 0.0) == pytest.approx(1.0)
    assert sharpness_at(cfg, 0.25) == pytest.approx(4.0)  # geometric: half way -> sqrt(16)
    assert sharpness_at(cfg, 0.9) == pytest.approx(16.0)
    assert active_levels(5, cfg, 0.0) == 1
    assert active_levels(5, cfg, 0.5) == 5
    levels = [active_levels(5, cfg, p / 100) for p in range(0, 60, 5)]
    assert levels == sorted(levels)
    # step-based by default; with schedule_by_time the time fraction wins when larger
    assert progress_at(cfg, 30, elapsed_s=1e6) == pytest.approx(0.3)
    timed = dataclasses.replace(cfg, time_budget_s=100.0, schedule_by_time=True)
    assert progress_at(timed, 30, elapsed_s=50.0) == pytest.approx(0.5)
    assert progress_at(timed, 80, elapsed_s=50.0) == pytest.approx(0.8)
    with pytest.raises(ConfigError, match="schedule_by_time"):
        TrainConfig(schedule_by_time=True, time_budget_s=0.0)


def test_config_validation_names_field():
    with pytest.raises(ConfigError, match="rays_per_step"):
        TrainConfig(rays_per_step=0)
    with pytest.raises(ConfigError, match="n_samples"):
        ModelConfig(n_samples=1)
    with pytest.raises(ConfigError, match="unknown preset"):
        preset("huge")
    assert dataclasses.replace(preset("default"), seed=5).seed == 5
