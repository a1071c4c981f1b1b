"""delp.program: reading programs, includes, combination, validation, round-trips."""

import pytest

from delp import DelpError, Program, ProgramError
from helpers import PROGRAMS


def test_round_trip_of_the_paper_program():
    p = Program.from_files([PROGRAMS / "paper" / "example3_khep1_modelling.delp"])
    assert Program.from_text(str(p)) == p


def test_includes_are_relative_to_the_including_file(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "rules.delp").write_text("flies(X) -< bird(X).\n")
    main = tmp_path / "main.delp"
    main.write_text('#include "sub/rules.delp".\nbird(tweety).\n')
    p = Program.from_files([main])
    assert [str(r) for r in p.rules] == ["flies(X) -< bird(X).", "bird(tweety)."]


def test_circular_include_is_an_error(tmp_path):
    (tmp_path / "a.delp").write_text('#include "b.delp".\n')
    (tmp_path / "b.delp").write_text('#include "a.delp".\n')
    with pytest.raises(ProgramError, match="circular #include"):
        Program.from_files([tmp_path / "a.delp"])


def test_missing_and_unreadable_files(tmp_path):
    with pytest.raises(ProgramError, match="no such file"):
        Program.from_files([tmp_path / "nope.delp"])
    with pytest.raises(ProgramError, match="directory"):
        Program.from_files([tmp_path])
    bad = tmp_path / "bin.delp"
    bad.write_bytes(b"\xff\xfe p.")
    with pytest.raises(ProgramError, match="not UTF-8"):
        Program.from_files([bad])


def test_combination_keeps_order():
    a = Program.from_text("p.")
    b = Program.from_text("q -< p.")
    assert str(a + b) == "p.\nq -< p.\n"


@pytest.mark.parametrize(
    "text,fragment",
    [
        ("@a p -< q. @a r -< s.", "used twice"),
        ("@a p -< q. @a > @b.", "no rule has that label"),
        ("@a p <- q. @b r -< s. @a > @b.", "not a defeasible rule"),
        ("@a p -< q. @b r -< s. @a > @b. @b > @a.", "cycle"),
        ("@a p -< q. @a > @a.", "over itself"),
    ],
)
def test_label_and_priority_validation(text, fragment):
    with pytest.raises(DelpError, match=fragment):
        Program.from_text(text)


def test_fact_labels_map_each_labelled_ground_fact_to_its_first_label():
    # (1) and (2) label the facts of the paper's Example 1 style; an unlabelled fact and a labelled rule
    # have no entry, and a fact written twice keeps its first label
    p = Program.from_text("(1) box(box1). (2) small(box1). near(box1, store). (3) box(box1). (9) p(X) -< box(X).")
    labels = {str(k): v for k, v in p.fact_labels().items()}
    assert labels == {"box(box1)": "1", "small(box1)": "2"}
