"""scripts/eval_clusters.py finds a map's site among the shipped and the generated scenarios."""
import pytest

from nerf_nav.errors import ScenarioError
from support.scripts import load_script


def _script():
    return load_script("eval_clusters.py")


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
