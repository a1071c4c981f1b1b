"""cli/jsondoc.py: the JSON documents, and their serialisation (the text json.dumps gives, at any depth)."""

from __future__ import annotations

import json

from hypothesis import given, settings
from hypothesis import strategies as st

from delp.cli.jsondoc import dumps, encode

SCALARS = st.none() | st.booleans() | st.integers() | st.floats(allow_nan=True) | st.text()
VALUES = st.recursive(
    SCALARS,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=5), inner, max_size=4),
    max_leaves=30,
)


@settings(max_examples=300, deadline=None)
@given(VALUES)
def test_encode_is_json_dumps(value):
    # the law: byte for byte the standard encoder's text (indent 2, UTF-8 kept), for every JSON value
    assert encode(value) == json.dumps(value, indent=2, ensure_ascii=False)


def test_tuples_and_non_string_keys_as_json_dumps():
    value = {"t": (1, 2), 3: "x", 1.5: None, True: [], None: {}}
    assert encode(value) == json.dumps(value, indent=2, ensure_ascii=False)


def _nested(depth: int) -> dict:
    doc: dict = {"children": []}
    node = doc
    for _ in range(depth):
        child: dict = {"children": []}
        node["children"].append(child)
        node = child
    return doc


def test_a_document_of_any_depth_is_written():
    # a dialectical tree's depth is the length of its longest argumentation line: json.dumps stops at the
    # recursion limit, the document must print all the same.  At a depth json.dumps reaches, the same text;
    # at 5,000 levels, the same shape: each level one line deeper, closed in reverse
    assert dumps(_nested(200)) == json.dumps(_nested(200), indent=2, ensure_ascii=False) + "\n"
    lines = dumps(_nested(5_000)).splitlines()
    assert lines[0] == "{" and lines[-1] == "}"
    assert sum(1 for l in lines if l.strip() == '"children": [') == 5_000
    assert lines[2 * 5_000 + 1].strip() == '"children": []'  # the innermost node
