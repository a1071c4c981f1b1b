"""Presentation: every way delp shows an answer — text with rich, JSON, DOT — behind one import.

The work is done in flat modules, one per format:

- `cli/present_common.py` — what all formats share (no rich, no click): the `Namer` that calls arguments
  A1, A2, ..., glyphs, plain-text pieces, the status line, the outcome of a tree's root and the one-line
  reason of an answer; also the plain listings of the REPL and `delp ground`;
- `cli/layout.py` — wrapping text with a hanging indent (rich);
- `cli/text.py` — `--explain`, `delp args` and the REPL's explanations as rich renderables;
- `cli/jsondoc.py` — the JSON documents (docs/json-schema.json), plain dicts (no rich, no click);
- `cli/dot.py` — DOT for Graphviz (no rich, no click).

This module re-exports their public names, so that callers (cli/main.py, cli/repl.py, the tests) keep
writing ``present.NAME``.  Renderers only read the engine's immutable results (`Answer`, `Argument`,
`TreeNode`, `NonDefeat`) and plain data handed to them (fact labels); they never call back into the
engine, so nothing here can change or recompute an answer.
"""

from __future__ import annotations

from .dot import ROW_WIDTH, answers_dot, drawings
from .jsondoc import (
    JSON_SCHEMA_VERSION,
    QueryResults,
    answer_json,
    argument_json,
    arguments_document,
    arguments_document_json,
    arguments_table_json,
    dumps,
    encode,
    query_document,
    results_document,
    results_json,
    rule_json,
    summary_json,
    tree_json,
)
from .layout import AsciiOnly, Hanging, Piece, prose, words
from .present_common import (
    ASCII,
    SYMBOLS,
    UNICODE,
    UNSETTLED,
    FactLabels,
    Glyphs,
    Namer,
    NotDefeaters,
    answer_line,
    argument_text,
    ground_program_text,
    glyphs,
    instances_summary,
    label_text,
    listing_lines,
    mark_glyph,
    name_list,
    outcome,
    outcome_text,
    preorder,
    reason,
    rule_text,
    stats_text,
    status_line,
)
from .text import (
    MARK_STYLE,
    STATUS_STYLE,
    DialecticalTree,
    argument_renderable,
    arguments_renderables,
    derivation_parts,
    explain_renderables,
    group,
    lines_renderables,
    lines_text,
    node_label,
    referenced_arguments,
    rule_pieces,
    rule_renderable,
    tree_renderable,
    why_not_items,
)

__all__ = [
    # present_common
    "ASCII", "SYMBOLS", "UNICODE", "UNSETTLED", "FactLabels", "Glyphs", "Namer", "NotDefeaters", "answer_line",
    "argument_text", "ground_program_text", "glyphs", "instances_summary", "label_text", "listing_lines",
    "mark_glyph", "name_list", "outcome", "outcome_text", "preorder", "reason", "rule_text", "stats_text", "status_line",
    # layout
    "AsciiOnly", "Hanging", "Piece", "prose", "words",
    # text
    "MARK_STYLE", "STATUS_STYLE", "DialecticalTree", "argument_renderable", "arguments_renderables",
    "derivation_parts", "explain_renderables", "group", "lines_renderables", "lines_text", "node_label",
    "referenced_arguments", "rule_pieces", "rule_renderable", "tree_renderable", "why_not_items",
    # jsondoc
    "JSON_SCHEMA_VERSION", "answer_json", "argument_json", "arguments_document", "arguments_document_json",
    "arguments_table_json", "dumps", "encode", "query_document", "results_document", "results_json", "rule_json",
    "summary_json", "tree_json", "QueryResults",
    # dot
    "ROW_WIDTH", "answers_dot", "drawings",
]
