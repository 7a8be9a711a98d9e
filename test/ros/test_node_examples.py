"""config/nodes/*.yaml are the examples the docs and the nodes' errors point to: each
sets every parameter its node declares, to the declared default or a value the node
accepts, and nothing else."""

from __future__ import annotations

import pytest
import yaml

from psp_ros.config import config_dir
from psp_ros.ros import opponent_node, player_node, referee_node

NODES = {"player": player_node.PARAMS, "referee": referee_node.PARAMS,
         "opponent": opponent_node.PARAMS}


@pytest.mark.parametrize("name", sorted(NODES))
def test_an_example_params_file_sets_every_parameter_of_its_node(name: str) -> None:
    data = yaml.safe_load((config_dir() / "nodes" / f"{name}.yaml").read_text())
    params = data["/**"]["ros__parameters"]
    specs = {spec.name: spec for spec in NODES[name]}
    assert sorted(params) == sorted(specs)
    for key, value in params.items():
        spec = specs[key]
        assert type(value) is type(spec.default), key
        spec.validate(value)
        if spec.range is not None:
            lo, hi = spec.range
            assert all(lo <= v <= hi for v in (value if isinstance(value, list) else [value]))
