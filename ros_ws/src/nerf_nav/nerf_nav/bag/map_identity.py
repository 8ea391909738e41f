"""Which NeRF map a recording needs, and whether a map file is that map (no rclpy).

A run's `nerf_nav_run.json` (beside its bag) names the map's hash and how it was
built (`map_build`: scenario, preset, training seed, threads). Map builds are
deterministic on one machine (nerf/train.py), so `--rerun` can rebuild a missing
map from that recipe and check the hash before it compares a single command.
"""
from __future__ import annotations

from pathlib import Path

from nerf_nav.errors import NerfNavError


class MapMismatchError(NerfNavError):
    """The map file at hand is not the map the recording was made with."""


def map_identity(map_path: Path | str) -> dict:
    """{'map_hash', 'train_seed', 'build'} of a map file (loads it)."""
    from nerf_nav.nerf.map import NerfMap

    m = NerfMap.load(map_path, device="cpu")
    return {"map_hash": m.map_hash, "train_seed": m.metadata.get("train_seed"), "build": m.metadata.get("build")}


def build_command(recipe: dict, scenario_file: Path, out: Path, python: str, build_script: Path) -> list[str]:
    """The scripts/build_map.py command that rebuilds a recorded map from its recipe."""
    cmd = [python, str(build_script), "--scenario", str(scenario_file), "--out", str(out),
           "--preset", str(recipe.get("preset", "tiny")), "--quiet", "--no-resume",
           "--capture-dir", str(out.with_suffix("")) + "_capture"]
    for key, flag in (("train_seed", "--seed"), ("threads", "--threads")):
        if recipe.get(key) is not None:
            cmd += [flag, str(int(recipe[key]))]
    return cmd


def check(wanted_hash: str | None, have_hash: str | None, map_path: Path) -> None:
    """Raise MapMismatchError when a recording names a map hash that `map_path` does not have."""
    if wanted_hash and have_hash != wanted_hash:
        raise MapMismatchError(
            f"the recording needs NeRF map {wanted_hash}, but {map_path} is "
            f"{have_hash or 'missing'}: a re-run on another map cannot reproduce the recorded commands "
            "(rebuild it with the recipe in nerf_nav_run.json 'map_build', or record the bag again)")
