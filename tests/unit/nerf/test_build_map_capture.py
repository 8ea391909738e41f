"""scripts/build_map.py reuses a capture only when it was flown with the asked-for rings."""
import json

from support.scripts import load_script


def _capture_dir(tmp_path, altitudes, n=4):
    d = tmp_path / "cap"
    d.mkdir()
    frames = [{"file_path": f"images/{i:04d}.png", "altitude_m": altitudes[i % len(altitudes)]} for i in range(n)]
    (d / "transforms.json").write_text(json.dumps({"w": 32, "h": 24, "seed": 0, "frames": frames}))
    return d


def test_a_capture_with_the_same_rings_is_reused_and_another_is_flown_again(tmp_path, monkeypatch):
    import nerf_nav.sim.aerial as aerial

    bm = load_script("build_map.py")
    flown = []
    monkeypatch.setattr(aerial, "capture_aerial",
                        lambda world, out, **kw: flown.append(kw["altitudes_m"] if kw["pattern"] == "rings" else kw["pattern"]))
    monkeypatch.setattr(bm, "shutil", type("S", (), {"rmtree": staticmethod(lambda p: None)}))
    import nerf_nav.sim.world as world_mod
    monkeypatch.setattr(world_mod.World, "from_scenario", classmethod(lambda cls, sc: None))
    import nerf_nav.sim.scenario as scenario_mod
    monkeypatch.setattr(scenario_mod, "load_scenario", lambda path, seed=None: None)

    d = _capture_dir(tmp_path, [10.0, 25.0])
    assert bm.capture(tmp_path / "s.yaml", 0, d, 4, 32, 24, False, [25.0, 10.0]) == 0.0  # same rings: reused
    assert flown == []
    bm.capture(tmp_path / "s.yaml", 0, d, 4, 32, 24, False, [25.0, 50.0])  # other rings: flown again
    assert flown == [[25.0, 50.0]]
    bm.capture(tmp_path / "s.yaml", 0, d, 4, 32, 24, False, None)  # the default rings are not [10, 25]
    assert flown[-1] == sorted(aerial.DEFAULT_ALTITUDES_M)
    bm.capture(tmp_path / "s.yaml", 0, d, 4, 32, 24, False, [25.0, 10.0], "grid")  # same rings, other pattern
    assert flown[-1] == "grid"


def test_a_default_capture_from_before_the_options_is_still_reused(tmp_path, monkeypatch):
    import nerf_nav.sim.aerial as aerial

    bm = load_script("build_map.py")
    monkeypatch.setattr(aerial, "capture_aerial", lambda *a, **kw: (_ for _ in ()).throw(AssertionError("re-rendered")))
    d = _capture_dir(tmp_path, list(aerial.DEFAULT_ALTITUDES_M), n=10)  # no "pattern" key: the rings
    assert bm.capture(tmp_path / "s.yaml", None, d, 10, 32, 24, False) == 0.0
    assert bm.capture(tmp_path / "s.yaml", None, d, 10, 32, 24, False, [200.0, 10.0, 25.0, 50.0, 100.0, 25.0]) == 0.0


def test_a_non_default_build_needs_its_own_paths(tmp_path, capsys):
    bm = load_script("build_map.py")
    for extra in (["--altitudes", "25", "50"], ["--capture-pattern", "grid"], ["--height-cell-m", "0.25"],
                  ["--point-prior-weight", "0.001"]):
        assert bm.main(["--scenario", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "m.nerfmap"), *extra]) == 2
        assert "--capture-dir" in capsys.readouterr().err
    assert bm.main(["--scenario", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "m.nerfmap"), "--capture-dir",
                    str(tmp_path / "c"), "--points-image-size", "640", "480"]) == 2
    assert "--point-prior-weight" in capsys.readouterr().err
