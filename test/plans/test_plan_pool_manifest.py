"""Pool manifests: a folder's pool.yaml includes other pools, whose plans come first.

pool45 is defined that way (pool30, then its own 15 plans); its plan order decides which
plan the learner's choice k means, so it is pinned here as it was when pool45 was a
folder of copies. Every manifest mistake is one PlanError at the manifest's line.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from psp_ros.cli.main import main
from psp_ros.plans import PlanError, PlanPoolError, format_plan, load_pool
from psp_ros.plans.loader import plan_files, pool_includes

PLANS = Path(__file__).resolve().parents[2] / "config" / "plans"

# pool45's plans in their order, as loaded before pool45 included pool30 (commit e61f104,
# when it held copies of pool30's seven files and three zz_extra_* files).
POOL45_ORDER = [
    "build_up_through_pivot", "build_up_hold_up_play", "centre_through_ball",
    "centre_one_two", "striker_split_run", "centre_dribble", "centre_lay_off",
    "centre_pass_into_box", "left_wing_through_ball", "left_wing_overlap",
    "left_wing_out_ball", "left_wing_cross_far_post", "left_wing_cut_inside",
    "long_ball_over_the_top", "long_ball_left_channel", "long_ball_right_channel",
    "right_wing_through_ball", "right_wing_overlap", "right_wing_out_ball",
    "right_wing_cross_far_post", "right_wing_cut_inside", "kick_in_down_the_line",
    "corner_near_post", "corner_far_post", "goal_kick_build_up", "kick_off_long_ball",
    "switch_right_to_left", "switch_left_to_right", "diagonal_switch_left_to_right",
    "diagonal_switch_right_to_left",
    # pool45's own 15: extra_centre.plan, extra_switch.plan, extra_wing.plan
    "centre_third_man_run", "centre_through_ball_left_angle",
    "centre_through_ball_right_angle", "centre_striker_drop_and_turn",
    "long_diagonal_switch_right_to_left", "long_diagonal_switch_left_to_right",
    "switch_via_centre_back", "left_wing_early_cross", "right_wing_early_cross",
    "left_wing_cut_back", "right_wing_cut_back", "left_wing_dribble_at_full_back",
    "right_wing_dribble_at_full_back", "left_wing_third_man_run",
    "right_wing_third_man_run",
]

PLAN = """(define ({name}) (:plan_precondition (ball_owner ours))
  ((:agentnumber 1) (role a (closest_to ball)))
  ((:stagenumber 1) (:stage_1_success true) (:action1 (dribble a (rel a 5 0)))))
"""


def pool(folder: Path, plans: dict[str, str] | None = None, manifest: str | None = None
         ) -> Path:
    """A pool folder with plan files {file stem: plan name} and a pool.yaml text."""
    folder.mkdir(parents=True, exist_ok=True)
    for stem, name in (plans or {}).items():
        (folder / f"{stem}.plan").write_text(PLAN.format(name=name))
    if manifest is not None:
        (folder / "pool.yaml").write_text(manifest)
    return folder


def error_of(path: Path) -> str:
    with pytest.raises(PlanError) as info:
        load_pool(path)
    (err,) = info.value.errors
    return str(err)


# --- pool45 ------------------------------------------------------------------------------


def test_pool45_keeps_its_plan_order() -> None:
    pool45 = load_pool(PLANS / "pool45")
    assert list(pool45.names) == POOL45_ORDER
    assert pool45.name == "pool45"


def test_pool45_is_pool30_plus_its_own_15_plans() -> None:
    pool30, pool45 = load_pool(PLANS / "pool30"), load_pool(PLANS / "pool45")
    own = load_pool(sorted((PLANS / "pool45").glob("*.plan")))
    assert len(own) == 15
    assert [format_plan(p) for p in pool45] == [format_plan(p) for p in (*pool30, *own)]
    assert pool45.files == pool30.files + own.files
    assert pool_includes(PLANS / "pool45") == [PLANS / "pool30"]
    # No copies: pool45's own files are named for what they hold and share no plan.
    assert [Path(f).name for f in own.files] == ["extra_centre.plan", "extra_switch.plan",
                                                 "extra_wing.plan"]
    assert not set(own.names) & set(pool30.names)


def test_pool45_by_its_manifest_is_the_same_pool() -> None:
    by_folder = load_pool(PLANS / "pool45")
    by_manifest = load_pool(PLANS / "pool45" / "pool.yaml")
    assert by_manifest == by_folder and by_manifest.name == "pool45"


def test_plans_check_loads_the_included_pool(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plans", "check", str(PLANS / "pool45")]) == 0
    assert capsys.readouterr().out == "ok: 45 plans in 10 files\n"
    assert main(["plans", "check", str(PLANS / "pool30"), str(PLANS / "pool45")]) == 0
    assert capsys.readouterr().out == "ok: 45 plans in 10 files\n"  # each file once


# --- the order rule ----------------------------------------------------------------------


def test_included_pools_first_in_their_order_then_own_files_sorted(tmp_path: Path) -> None:
    pool(tmp_path / "b", {"z": "b_z", "a": "b_a"})
    pool(tmp_path / "c", {"c": "c"})
    (tmp_path / "one.plan").write_text(PLAN.format(name="one"))
    top = pool(tmp_path / "top", {"y": "top_y", "x": "top_x"},
               "# comments are fine\ninclude:\n  - ../c\n  - ../one.plan\n  - ../b\n")
    assert load_pool(top).names == ("c", "one", "b_a", "b_z", "top_x", "top_y")
    assert plan_files(top)[0] == tmp_path / "c" / "c.plan"  # not top/../c/c.plan
    assert pool_includes(top) == [tmp_path / "c", tmp_path / "one.plan", tmp_path / "b"]


def test_a_pool_reached_twice_counts_once_at_its_first_place(tmp_path: Path) -> None:
    pool(tmp_path / "base", {"base": "base"})
    pool(tmp_path / "left", {"left": "left"}, "include: ../base\n")
    pool(tmp_path / "right", {"right": "right"}, "include: [../base]\n")
    both = pool(tmp_path / "both", None, "include: [../left, ../right]\n")
    assert load_pool(both).names == ("base", "left", "right")


@pytest.mark.parametrize("manifest", ["", "# nothing yet\n", "include:\n", "include: []\n"])
def test_a_manifest_that_includes_nothing(tmp_path: Path, manifest: str) -> None:
    folder = pool(tmp_path / "p", {"a": "a"}, manifest)
    assert load_pool(folder).names == ("a",)
    assert pool_includes(folder) == []


def test_identity_covers_the_included_plans(tmp_path: Path) -> None:
    base = pool(tmp_path / "base", {"base": "base"})
    top = pool(tmp_path / "top", {"top": "top"}, "include: [../base]\n")
    before = load_pool(top).identity
    (base / "base.plan").write_text("; reworded\n" + PLAN.format(name="base"))
    assert load_pool(top).identity == before
    (base / "base.plan").write_text(PLAN.format(name="base").replace("5 0", "6 0"))
    assert load_pool(top).identity != before


# --- errors ------------------------------------------------------------------------------


def test_an_include_that_does_not_exist(tmp_path: Path) -> None:
    top = pool(tmp_path / "top", {"a": "a"}, "include: [../pool31]\n")
    assert error_of(top) == (f"{top / 'pool.yaml'}:1:11: included pool "
                             f"'{tmp_path / 'pool31'}' does not exist: expected a pool "
                             f"folder or .plan file, relative to this file")


def test_an_included_folder_without_plans(tmp_path: Path) -> None:
    (tmp_path / "empty").mkdir()
    top = pool(tmp_path / "top", {"a": "a"}, "include: ../empty\n")
    assert error_of(top) == (f"{top / 'pool.yaml'}:1:10: included pool "
                             f"'{tmp_path / 'empty'}' has no *.plan files")


def test_an_include_cycle(tmp_path: Path) -> None:
    a = pool(tmp_path / "a", {"a": "a"}, "include: [../b]\n")
    pool(tmp_path / "b", {"b": "b"}, "# b\ninclude: [../a]\n")
    assert error_of(a) == (f"{tmp_path / 'b' / 'pool.yaml'}:2:11: include cycle "
                           f"{a} -> {tmp_path / 'b'} -> {a}: a pool cannot include itself, "
                           f"even through others")
    itself = pool(tmp_path / "self", {"s": "s"}, "include: [.]\n")
    assert error_of(itself) == (f"{itself / 'pool.yaml'}:1:11: include cycle {itself} -> "
                                f"{itself}: a pool cannot include itself, even through others")


def test_a_plan_name_in_two_included_pools(tmp_path: Path) -> None:
    pool(tmp_path / "b", {"wing": "same"})
    pool(tmp_path / "c", {"other_wing": "same"})
    top = pool(tmp_path / "top", None, "include: [../b, ../c]\n")
    with pytest.raises(PlanPoolError) as info:
        load_pool(top)
    (err,) = info.value.errors
    assert str(err) == (f"{tmp_path / 'c' / 'other_wing.plan'}:1:1: duplicate plan name "
                        f"'same' (first defined at {tmp_path / 'b' / 'wing.plan'}:1:1)")


@pytest.mark.parametrize(("manifest", "where", "message"), [
    ("include: [../b]\nincludes: [../c]\n", "2:1",
     "unknown pool manifest key 'includes'; did you mean 'include'?; valid: include"),
    ("plans: [../b]\n", "1:1", "unknown pool manifest key 'plans'; valid: include"),
    ("include: ../b\ninclude: ../c\n", "2:1", "key 'include' given twice (first at {f}:1:1)"),
    ("include: [../b, 30]\n", "1:17",
     "expected a pool folder or .plan file, relative to this file, found 30"),
    ("include: [[../b]]\n", "1:11",
     "expected a pool folder or .plan file, relative to this file, found a list"),
    ("include: {pool: ../b}\n", "1:10",
     "expected a pool folder or .plan file, relative to this file, found a mapping"),
    ("include: ['']\n", "1:11",
     "expected a pool folder or .plan file, relative to this file, found an empty string"),
    ("- ../b\n", "1:1", "expected a mapping such as 'include: [../pool30]', found a list"),
    ("../b\n", "1:1", "expected a mapping such as 'include: [../pool30]', found '../b'"),
    ("[x]: ../b\n", "1:1", "expected a key (include), found a list"),
    ("include: [../b\n", "2:1", "invalid YAML (expected ',' or ']', but got '<stream end>')"),
    ("include:\n  - ../b\n - ../c\n", "3:2",
     "invalid YAML (expected <block end>, but found '<block sequence start>')"),
    ("include: [../b]\n--- \ninclude: [../c]\n", "2:1",
     "invalid YAML (expected a single document in the stream, but found another document)"),
])
def test_a_malformed_manifest(tmp_path: Path, manifest: str, where: str, message: str
                              ) -> None:
    pool(tmp_path / "b", {"b": "b"})
    pool(tmp_path / "c", {"c": "c"})
    top = pool(tmp_path / "top", {"a": "a"}, manifest)
    f = top / "pool.yaml"
    assert error_of(top) == f"{f}:{where}: {message.format(f=f)}"


def test_a_manifest_that_is_not_utf8(tmp_path: Path) -> None:
    top = pool(tmp_path / "top", {"a": "a"})
    (top / "pool.yaml").write_bytes(b"include:\n  - ../b\xff\n")
    assert error_of(top) == f"{top / 'pool.yaml'}:2:9: expected UTF-8 text, found byte 0xff"


def test_every_manifest_error_is_collected(tmp_path: Path) -> None:
    top = pool(tmp_path / "top", {"a": "a"}, "include: [3, 4]\nextra: 1\n")
    with pytest.raises(PlanPoolError) as info:
        load_pool(top)
    assert [(e.line, e.column) for e in info.value.errors] == [(1, 11), (1, 14), (2, 1)]


def test_plans_check_prints_manifest_errors_one_a_line(tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]
                                                        ) -> None:
    a = pool(tmp_path / "a", {"a": "a"}, "include: [../b]\n")
    pool(tmp_path / "b", {"b": "b"}, "include: [../a]\n")
    assert main(["plans", "check", str(a)]) == 1
    out, err = capsys.readouterr()
    assert out == (f"{tmp_path / 'b' / 'pool.yaml'}:1:11: include cycle {a} -> "
                   f"{tmp_path / 'b'} -> {a}: a pool cannot include itself, even through "
                   f"others\n")
    assert "Traceback" not in err and err.startswith("failed: 1 error")
