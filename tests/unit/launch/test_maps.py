"""Ensuring a run's NeRF map (nerf_nav.launch.maps), with a stand-in for build_map.py."""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

from nerf_nav.launch import maps
from nerf_nav.launch.mission import ensure_map as launch_ensure_map


def _writer(path: Path, code: int = 0) -> list[str]:
    """A command that writes `path` (when code is 0) and exits `code`."""
    body = f"import sys; print('building'); open({str(path)!r}, 'w').write('map')" if code == 0 else ""
    return [sys.executable, "-c", f"{body}\nimport sys; sys.exit({code})"]


def test_defaults():
    assert maps.default_preset("tiny") == "tiny" and maps.default_preset("tiny_cycle") == "tiny"
    assert maps.default_preset("small_rocks") == "default"
    assert maps.default_map_path("small_rocks").parts[-3:] == ("data", "maps", "small_rocks.nerfmap")


def test_build_map_command():
    cmd = maps.build_map_command(Path("s.yaml"), Path("o.nerfmap"), "tiny")
    assert cmd == [sys.executable, str(maps.BUILD_SCRIPT), "--scenario", "s.yaml", "--out", "o.nerfmap",
                   "--preset", "tiny"]
    cmd = maps.build_map_command(Path("s.yaml"), Path("o.nerfmap"), "default", capture_dir=Path("c"), quiet=True,
                                 seed=0, threads=2, steps=None)
    assert cmd[8:] == ["--capture-dir", "c", "--quiet", "--seed", "0", "--threads", "2"]


def test_ensure_map_builds_only_when_missing(tmp_path):
    out = tmp_path / "maps" / "m.nerfmap"
    log = tmp_path / "build.log"
    assert maps.ensure_map(out, _writer(out), log_path=log, lock=True) is True
    assert out.read_text() == "map" and "building" in log.read_text()
    assert maps.ensure_map(out, _writer(out, code=3), lock=True) is False  # there already: not run


def test_ensure_map_failure_names_command_and_log(tmp_path):
    out = tmp_path / "m.nerfmap"
    log = tmp_path / "build.log"
    with pytest.raises(maps.MapBuildError) as exc:
        maps.ensure_map(out, _writer(out, code=3), log_path=log)
    assert exc.value.code == 3 and exc.value.log_path == log
    # exit 0 without a map file is a failure too
    with pytest.raises(maps.MapBuildError):
        maps.ensure_map(out, [sys.executable, "-c", "pass"])


def test_launch_ensure_map(tmp_path, monkeypatch, capsys):
    existing = tmp_path / "have.nerfmap"
    existing.write_text("x")
    assert launch_ensure_map(existing, None, Path("s.yaml"), "tiny") == existing
    missing = tmp_path / "missing.nerfmap"
    monkeypatch.setattr(maps, "build_map_command", lambda *a, **k: [sys.executable, "-c", "raise SystemExit(1)"])
    with pytest.raises(SystemExit) as exc:
        launch_ensure_map(missing, None, Path("s.yaml"), "small_rocks")
    assert str(exc.value).startswith("[launch] building the map failed: ")
    assert f"[launch] map {missing} missing: building it (preset default) ..." in capsys.readouterr().out


def test_experiment_runner_builds_through_the_same_ensure_map(tmp_path, monkeypatch):
    from types import SimpleNamespace

    from nerf_nav.experiment import runner

    out = tmp_path / "maps" / "site_seed0.nerfmap"
    job = SimpleNamespace(scenario_file=tmp_path / "s.yaml", generate=None, path=out, threads=1, key="site_seed0")
    calls = []
    real = maps.ensure_map
    monkeypatch.setattr(maps, "ensure_map", lambda *a, **k: calls.append(k) or real(*a, **k))
    monkeypatch.setattr(runner, "build_map_command", lambda j: _writer(j.path))
    monkeypatch.setattr(runner, "map_info", lambda path: {"map_path": str(path)})
    info = runner.ensure_map(job)
    assert info["built"] is True and out.exists() and calls[0]["lock"] is True
    assert (tmp_path / "maps" / "site_seed0.build.log").read_text().strip() == "building"
    monkeypatch.setattr(runner, "build_map_command", lambda j: _writer(j.path, code=5))
    out.unlink()
    with pytest.raises(RuntimeError, match=r"map build failed for site_seed0 \(exit 5"):
        runner.ensure_map(job)
