"""Plan files and pools: order, identity, errors collected across files."""

from __future__ import annotations

from pathlib import Path

import pytest

from psp_ros.plans import PlanError, PlanPoolError, load_plan_file, load_pool

EXAMPLES = Path(__file__).resolve().parents[2] / "config" / "plans" / "examples"

PLAN = """(define ({name}) (:plan_precondition (ball_owner ours))
  ((:agentnumber 1) (role a (closest_to ball)))
  ((:stagenumber 1) (:stage_1_success true) (:action1 (dribble a (rel a {dx} 0)))))
"""


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text)
    return path


def test_directory_pool_is_sorted_by_file_name(tmp_path: Path) -> None:
    write(tmp_path, "b.plan", PLAN.format(name="from_b", dx=5))
    write(tmp_path, "a.plan", PLAN.format(name="from_a1", dx=5) + PLAN.format(name="from_a2",
                                                                              dx=5))
    write(tmp_path, "notes.txt", "not a plan")
    pool = load_pool(tmp_path)
    assert pool.names == ("from_a1", "from_a2", "from_b")
    assert pool.files == (str(tmp_path / "a.plan"), str(tmp_path / "b.plan"))
    assert pool.name == tmp_path.name and len(pool) == 3
    assert pool.index("from_b") == 2
    assert [p.name for p in pool] == list(pool.names)


def test_example_pool_loads() -> None:
    pool = load_pool(EXAMPLES)
    assert pool.name == "examples" and len(pool) >= 4
    assert pool.identity.startswith("sha256:") and len(pool.identity) == 7 + 16


def test_identity_ignores_layout_and_comments_but_not_meaning(tmp_path: Path) -> None:
    path = write(tmp_path, "p.plan", PLAN.format(name="p", dx=5))
    before = load_pool(path).identity
    path.write_text("; a comment\n" + PLAN.format(name="p", dx="5.0").replace("  ", "    "))
    assert load_pool(path).identity == before
    path.write_text(PLAN.format(name="p", dx=6))
    assert load_pool(path).identity != before
    path.write_text(PLAN.format(name="q", dx=5))
    assert load_pool(path).identity != before


def test_identity_depends_on_plan_order(tmp_path: Path) -> None:
    a = write(tmp_path, "a.plan", PLAN.format(name="a", dx=5))
    b = write(tmp_path, "b.plan", PLAN.format(name="b", dx=5))
    assert load_pool([a, b]).identity != load_pool([b, a]).identity
    assert load_pool([a, b]).name == "a+b"


def test_errors_of_every_file_are_collected(tmp_path: Path) -> None:
    write(tmp_path, "a.plan", PLAN.format(name="a", dx="foo"))
    write(tmp_path, "b.plan", PLAN.format(name="b", dx=5).replace("ours", "ourz"))
    write(tmp_path, "c.plan", PLAN.format(name="c", dx=5))
    with pytest.raises(PlanPoolError) as info:
        load_pool(tmp_path)
    assert [str(e) for e in info.value.errors] == [
        f"{tmp_path / 'a.plan'}:3:73: expected a number, found symbol 'foo'",
        f"{tmp_path / 'b.plan'}:1:45: unknown ball owner 'ourz'; did you mean 'ours'?; "
        "valid: a, none, ours, theirs",
    ]


def test_duplicate_plan_names_across_files(tmp_path: Path) -> None:
    write(tmp_path, "a.plan", PLAN.format(name="same", dx=5))
    write(tmp_path, "b.plan", "\n" + PLAN.format(name="same", dx=5))
    with pytest.raises(PlanPoolError) as info:
        load_pool(tmp_path)
    (err,) = info.value.errors
    assert str(err) == (f"{tmp_path / 'b.plan'}:2:1: duplicate plan name 'same' "
                        f"(first defined at {tmp_path / 'a.plan'}:1:1)")


def test_missing_paths_and_empty_directories(tmp_path: Path) -> None:
    with pytest.raises(PlanError) as info:
        load_pool(tmp_path)
    assert str(info.value) == f"{tmp_path}: no *.plan files in directory"
    with pytest.raises(PlanError) as info:
        load_pool(tmp_path / "nope.plan")
    assert str(info.value) == f"{tmp_path / 'nope.plan'}: no such file or directory"
    with pytest.raises(PlanError) as info:
        load_plan_file(tmp_path / "nope.plan")
    assert info.value.line == 0 and "cannot read plan file" in info.value.message


def test_bytes_that_are_not_utf8(tmp_path: Path) -> None:
    path = tmp_path / "bad.plan"
    path.write_bytes("; é\n(define \xff".encode("latin-1").replace(b"\xe9", "é".encode()))
    with pytest.raises(PlanError) as info:
        load_plan_file(path)
    assert (info.value.line, info.value.column) == (2, 9)
    assert info.value.message == "expected UTF-8 text, found byte 0xff"


def test_a_byte_order_mark_is_read_past(tmp_path: Path) -> None:
    """Some editors start UTF-8 files with one; columns are counted after it."""
    plain = write(tmp_path, "plain.plan", PLAN.format(name="p", dx=5))
    marked = tmp_path / "marked.plan"
    marked.write_bytes(b"\xef\xbb\xbf" + plain.read_bytes())
    assert load_plan_file(marked) == load_plan_file(plain)
    where = []
    for prefix in (b"", b"\xef\xbb\xbf"):
        broken = tmp_path / "broken.plan"
        broken.write_bytes(prefix + b"(define (x) oops)")
        with pytest.raises(PlanError) as info:
            load_plan_file(broken)
        where.append((info.value.line, info.value.column, info.value.message))
    assert where[0] == where[1]


@pytest.mark.parametrize("text", ["", "; only a comment\n\n  ; and another\n"])
def test_a_file_without_a_plan_is_an_error(tmp_path: Path, text: str) -> None:
    # as a directory without plan files is: a pool would silently lack what was meant
    path = tmp_path / "empty.plan"
    path.write_text(text)
    with pytest.raises(PlanError) as info:
        load_pool(path)
    assert str(info.value) == (f"{path}:1:1: no plan in this file: expected "
                               f"(define (NAME) ...)")
