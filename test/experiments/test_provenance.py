"""The code digest in run fingerprints: blind to prose, not to code."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import psp_ros
from psp_ros.config import config_dir
from psp_ros.experiments import provenance, runner
from psp_ros.experiments.spec import ExperimentSpec, Method

TEAM = '''"""A team."""

# the shape
DEEPEST = -40.0


class Team:
    """Holds a line."""

    def line(self) -> float:
        """Where."""
        return DEEPEST
'''


def _digest(tmp_path: Path, text: str, name: str = "team.py") -> str:
    path = tmp_path / name
    path.write_text(text)
    return provenance.source_digest(tmp_path, [path])


def test_prose_does_not_change_the_digest(tmp_path: Path) -> None:
    base = _digest(tmp_path, TEAM)
    reworded = (TEAM.replace('"""A team."""', '"""A team that defends.\n\nAt length."""')
                .replace("# the shape", "# where the back four stand")
                .replace('"""Where."""', "'''The x of the line.'''"))
    assert _digest(tmp_path, reworded) == base
    # A function whose only statement was its docstring still parses the same way.
    undocumented = TEAM.replace('        """Where."""\n', "")
    assert _digest(tmp_path, undocumented) == base


def test_code_changes_the_digest(tmp_path: Path) -> None:
    base = _digest(tmp_path, TEAM)
    assert _digest(tmp_path, TEAM.replace("-40.0", "-38.0")) != base
    assert _digest(tmp_path, TEAM.replace("return DEEPEST", "return -DEEPEST")) != base
    assert _digest(tmp_path, TEAM, name="other.py") != base


def test_the_match_code_includes_the_teams_and_the_simulator() -> None:
    root = Path(psp_ros.__file__).resolve().parent
    names = {p.relative_to(root).as_posix() for p in provenance.match_files(root)}
    assert {"teams/opponents.py", "sim/referee.py", "learning/gpomdp.py",
            "experiments/match.py"} <= names
    assert all((root / n).is_file() for n in names)
    assert len(provenance.match_code_digest()) == 16


def test_a_code_change_replays_every_method(monkeypatch, tmp_path: Path) -> None:
    spec = ExperimentSpec("f", "t", "opp_a", (Method("psp", "psp", "plans/pool30"),
                                              Method("np", "non-planning")))
    before = [runner.fingerprint(spec, m, 1, tmp_path) for m in spec.methods]
    assert all(json.loads(fp)["code"] == provenance.match_code_digest() for fp in before)
    monkeypatch.setattr(runner, "match_code_digest", lambda: "0123456789abcdef")
    after = [runner.fingerprint(spec, m, 1, tmp_path) for m in spec.methods]
    assert all(a != b for a, b in zip(after, before, strict=True))


def test_config_files_count_by_content_not_comments(monkeypatch, tmp_path: Path) -> None:
    shutil.copytree(config_dir(), tmp_path / "config")
    monkeypatch.setattr(runner, "config_dir", lambda: tmp_path / "config")
    spec = ExperimentSpec("f", "t", "opp_a", (Method("psp", "psp", "plans/pool30"),))
    (psp,) = spec.methods
    learning = tmp_path / "config" / "learning.yaml"
    before = runner.fingerprint(spec, psp, 1, tmp_path)
    learning.write_text("# a reworded note\n" + learning.read_text())
    assert runner.fingerprint(spec, psp, 1, tmp_path) == before
    learning.write_text(learning.read_text().replace("gamma: 0.95", "gamma: 0.9"))
    assert runner.fingerprint(spec, psp, 1, tmp_path) != before


def test_a_pool_counts_with_the_pools_it_includes(monkeypatch, tmp_path: Path) -> None:
    """pool45 includes pool30: a changed pool30 plan replays the pool45 runs too, a
    reworded comment in it replays nothing."""
    shutil.copytree(config_dir(), tmp_path / "config")
    monkeypatch.setattr(runner, "config_dir", lambda: tmp_path / "config")
    spec = ExperimentSpec("f", "t", "opp_a", (Method("p30", "psp", "plans/pool30"),
                                              Method("p45", "psp", "plans/pool45")))
    before = [runner.fingerprint(spec, m, 1, tmp_path) for m in spec.methods]
    centre = tmp_path / "config" / "plans" / "pool30" / "centre.plan"
    text = centre.read_text()
    centre.write_text("; a reworded note\n" + text)
    assert [runner.fingerprint(spec, m, 1, tmp_path) for m in spec.methods] == before
    assert "(< (dist striker opp_goal) 20)" in text
    centre.write_text(text.replace("(< (dist striker opp_goal) 20)",
                                   "(< (dist striker opp_goal) 21)", 1))
    after = [runner.fingerprint(spec, m, 1, tmp_path) for m in spec.methods]
    assert all(a != b for a, b in zip(after, before, strict=True))
    # pool45's own plans count as before
    extra = tmp_path / "config" / "plans" / "pool45" / "extra_wing.plan"
    extra.write_text(extra.read_text().replace("(define (left_wing_early_cross)",
                                               "(define (left_wing_earlier_cross)"))
    assert runner.fingerprint(spec, spec.methods[1], 1, tmp_path) != after[1]
    assert runner.fingerprint(spec, spec.methods[0], 1, tmp_path) == after[0]
