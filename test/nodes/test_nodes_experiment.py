"""``psp-ros experiment --mode distributed`` gives the headless experiment's curves."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import pytest
import yaml
from nodes_harness import python_module

from psp_ros.experiments.runner import run_experiment
from psp_ros.experiments.spec import load_spec
from psp_ros.experiments.stats import write_outputs

SPECS = {
    # Like fig5 and fig6, at 3 simulated minutes with 30-s windows; theta moves (every
    # 300 cycles), and the second spec starts from the first one's legacy policy.
    "mini5": {"opponent": "opp_a", "hours": 0.05, "window_minutes": 0.5, "seeds": [2],
              "learning": {"update_every": 300, "step_size": 3000.0},
              "methods": [{"name": "random", "team": "random-plans", "pool": "plans/pool30"},
                          {"name": "psp", "team": "psp", "pool": "plans/pool30"}]},
    "mini6": {"opponent": "opp_a", "hours": 0.05, "window_minutes": 0.5, "seeds": [2],
              "learning": {"update_every": 300, "step_size": 3000.0},
              "methods": [{"name": "legacy", "team": "psp", "pool": "plans/pool45",
                           "policy_from": {"experiment": "mini5", "method": "psp"},
                           "reset_trace": True}]},
}


def write_spec(folder: Path, name: str) -> Path:
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump({"name": name, "title": name, **SPECS[name]}))
    return path


@pytest.mark.ros
def test_distributed_experiment_gives_the_headless_curves(spawn: Callable,
                                                          tmp_path: Path) -> None:
    headless, distributed = tmp_path / "headless", tmp_path / "distributed"
    for name in SPECS:
        spec_path = write_spec(tmp_path, name)
        spec = load_spec(spec_path)
        write_outputs(spec, run_experiment(spec, headless / name, jobs=1), headless / name)

        out = distributed / name
        proc = spawn(f"experiment_{name}", python_module(
            "psp_ros.cli.main", "experiment", str(spec_path), "--mode", "distributed",
            "--out", str(out), "--quiet"),
            run_dir=[out / "distributed" / f"{m['name']}_seed{seed}"
                     for m in SPECS[name]["methods"] for seed in SPECS[name]["seeds"]])
        assert proc.wait(timeout=300) == 0, proc.output()[-3000:]
        assert "Traceback" not in proc.output()

        assert (out / "curves.csv").read_text() == (headless / name / "curves.csv").read_text()
        for run in (headless / name / "runs").glob("*.json"):
            want, got = json.loads(run.read_text()), json.loads((out / "runs" / run.name)
                                                                .read_text())
            want.pop("wall_seconds"), got.pop("wall_seconds")
            assert got == want, run.name  # rates, score, theta, decisions, fingerprint
        for policy in (headless / name / "policies").glob("*.yaml"):
            assert (out / "policies" / policy.name).read_bytes() == policy.read_bytes()
        assert (out / f"{name}.png").stat().st_size > 0

    legacy = json.loads((distributed / "mini6" / "runs" / "legacy_seed2.json").read_text())
    learned = json.loads((distributed / "mini5" / "runs" / "psp_seed2.json").read_text())
    assert legacy["theta"] != learned["theta"] and any(legacy["theta"])  # it went on learning
