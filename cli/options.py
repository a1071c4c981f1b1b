"""The command line's shared options: the resource budgets and the input cap, gathered into one `Limits`.

Every command that loads a program takes the same limits (``delp query``, ``check``, ``ground``, ``args``,
``repl``); `limit_options` adds them and hands the command one ``limits`` argument instead of eight.
"""

from __future__ import annotations

import functools
from typing import Any, Callable

import click

from delp import Budget
from delp.source import DEFAULT_MAX_INPUT_BYTES

_DEFAULT = Budget()


class Limits:
    """What a command may spend: the engine's `Budget` and the bytes of input it may read.  (A plain class:
    a dataclass costs about 1 ms to create at every start.)"""

    __slots__ = ("budget", "max_input_bytes")

    def __init__(self, budget: Budget = _DEFAULT, max_input_bytes: int = DEFAULT_MAX_INPUT_BYTES) -> None:
        self.budget = budget
        self.max_input_bytes = max_input_bytes

    def __repr__(self) -> str:
        return f"Limits(budget={self.budget!r}, max_input_bytes={self.max_input_bytes!r})"


_OPTIONS: list[tuple[str, str, Any, str]] = [
    # (option, Budget field or "input", click type, help)
    ("--max-seconds", "seconds", click.FloatRange(min=0, min_open=True),
     "Wall-clock seconds for parsing, for loading, and for each query ('inf': none)."),
    ("--max-tree-nodes", "max_tree_nodes", click.IntRange(min=1), "Dialectical-tree nodes per query."),
    ("--max-arguments", "max_arguments", click.IntRange(min=1),
     "Arguments built in all (the arguments of the literals they are built from count too)."),
    ("--max-candidates", "max_candidates", click.IntRange(min=1),
     "Candidate rule sets examined while building arguments."),
    ("--max-activation-sets", "max_activation_sets", click.IntRange(min=1),
     "Activation sets built per specificity comparison."),
    ("--max-instances", "max_instances", click.IntRange(min=1),
     "Ground instances of one query with variables (choose(X) has one per constant)."),
    ("--max-ground-rules", "max_ground_rules", click.IntRange(min=1),
     "Ground rule instances (counted as the joins find them)."),
    ("--max-memory", "max_memory_mb", click.FloatRange(min=0, min_open=True),
     "MiB the process may grow by while loading or answering one query ('inf': none)."),
    ("--max-input-bytes", "input", click.IntRange(min=1),
     "Bytes of program text read in all (files, includes, standard input)."),
]


def _default(field: str) -> Any:
    return DEFAULT_MAX_INPUT_BYTES if field == "input" else getattr(_DEFAULT, field)


def _param(option: str) -> str:
    return option[2:].replace("-", "_")


def limit_options(f: Callable[..., Any]) -> Callable[..., Any]:
    """Add the budget and input options to a click command, passed to it as one ``limits`` argument."""

    @functools.wraps(f)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        fields: dict[str, Any] = {}
        max_input = DEFAULT_MAX_INPUT_BYTES
        for option, field, _type, _help in _OPTIONS:
            value = kwargs.pop(_param(option))
            if field == "input":
                max_input = value
            else:
                fields[field] = value
        return f(*args, limits=Limits(Budget(**fields), max_input), **kwargs)

    for option, field, type_, help_ in reversed(_OPTIONS):
        default = _default(field)
        wrapper = click.option(
            option,
            _param(option),
            type=type_,
            default=default,
            show_default=True,
            help=help_,
        )(wrapper)
    return wrapper


budget_options = limit_options  # the name the REPL imports
