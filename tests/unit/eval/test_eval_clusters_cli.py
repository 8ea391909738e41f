"""scripts/eval_clusters.py finds a map's site among the shipped and the generated scenarios."""
import importlib.util

import pytest

from nerf_nav.errors import ScenarioError
from nerf_nav.paths import REPO_ROOT


def _script():
    spec = importlib.util.spec_from_file_location("eval_clusters", REPO_ROOT / "scripts" / "eval_clusters.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_a_site_is_a_generated_scenario_in_data_scenarios_or_a_shipped_one(tmp_path, monkeypatch):
    ec = _script()
    monkeypatch.setattr(ec, "REPO_ROOT", tmp_path)
    (tmp_path / "data" / "scenarios").mkdir(parents=True)
    generated = tmp_path / "data" / "scenarios" / "generated_7_small.yaml"
    generated.write_text("name: generated_7_small\n")
    assert ec.site_scenario("generated_7_small") == generated
    assert ec.site_scenario("small_rocks").name == "small_rocks.yaml"  # shipped
    with pytest.raises(ScenarioError, match="not found"):
        ec.load_scenario(ec.site_scenario("generated_8_small"))  # neither: the error names what is shipped
