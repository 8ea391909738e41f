"""The node YAML files carry exactly the defaults of the core config dataclasses."""
import dataclasses
from pathlib import Path

import pytest
import yaml

from nerf_nav.nerf.map import NerfServerConfig
from nerf_nav.planning.arcs import GLOBAL_LAYER_INFLATION, ArcSelectorConfig
from nerf_nav.planning.astar import AStarConfig
from nerf_nav.planning.clusters import ClusterConfig
from nerf_nav.planning.global_costmap import GlobalCostmapConfig
from nerf_nav.planning.inflation import InflationConfig
from nerf_nav.planning.replanner import ReplannerConfig
from nerf_nav.planning.stereo_costmap import StereoCostmapConfig

CONFIG_DIR = Path(__file__).resolve().parents[3] / "ros_ws" / "src" / "nerf_nav" / "config"


@pytest.mark.parametrize("node, parts", [
    ("stereo_costmap", {"": StereoCostmapConfig}),
    ("arc_selector", {"": ArcSelectorConfig, "global_inflation": GLOBAL_LAYER_INFLATION}),
    ("costmap_updater", {"": GlobalCostmapConfig, "clusters": ClusterConfig}),
    ("global_planner", {"": (AStarConfig, ReplannerConfig), "inflation": InflationConfig}),
    ("nerf_server", {"": NerfServerConfig}),
])
def test_config_yaml_matches_dataclass_defaults(node, parts):
    """parts: YAML section -> config class (its defaults), config instance (the node's defaults)
    or a tuple of classes whose fields share the section."""
    params = yaml.safe_load((CONFIG_DIR / f"{node}.yaml").read_text())[node]["ros__parameters"]
    for prefix, part in parts.items():
        values = params[prefix] if prefix else {k: v for k, v in params.items() if not isinstance(v, dict)}
        classes = part if isinstance(part, tuple) else (part,)
        expected = {}
        for cls in classes:
            expected.update(dataclasses.asdict(cls() if isinstance(cls, type) else cls))
        assert values == expected
        for cls in classes:
            cls = cls if isinstance(cls, type) else type(cls)
            for f in dataclasses.fields(cls):
                assert f.metadata.get("doc"), f"{cls.__name__}.{f.name} has no doc line"
