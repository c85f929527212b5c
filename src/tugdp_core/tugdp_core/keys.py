"""Which scenario keys a builder reads, derived from its source, never kept by hand.

A builder takes the scenario values as its first argument `v` and reads keys as v['...'].
`keys_of` parses the builder's source and collects those string subscripts, following every
call that passes `v` on (to a function of the builder's module or of a module it imported),
so a node declares exactly the parameters of the cores it builds.
"""
from __future__ import annotations

import ast
import functools
import inspect
import textwrap
from collections.abc import Callable
from typing import Any


def _resolve(node: ast.expr, namespace: dict[str, Any]) -> Any:
    """The object a Name or dotted Attribute refers to in a module's namespace, or None."""
    if isinstance(node, ast.Name):
        return namespace.get(node.id)
    if isinstance(node, ast.Attribute):
        base = _resolve(node.value, namespace)
        return getattr(base, node.attr, None) if base is not None else None
    return None


def _walk(fn: Callable[..., Any], seen: set[Any], found: dict[str, None]) -> None:
    if fn in seen:
        return
    seen.add(fn)
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(fn)))
    except (OSError, TypeError):
        return
    func = tree.body[0]
    if not isinstance(func, ast.FunctionDef):
        return
    params = [a.arg for a in func.args.args]
    if not params:
        return
    v = params[0]
    namespace = getattr(fn, '__globals__', {})
    for node in ast.walk(func):
        if (isinstance(node, ast.Subscript) and isinstance(node.value, ast.Name) and node.value.id == v
                and isinstance(node.slice, ast.Constant) and isinstance(node.slice.value, str)):
            found[node.slice.value] = None
        elif isinstance(node, ast.Call) and any(isinstance(a, ast.Name) and a.id == v for a in node.args[:1]):
            callee = _resolve(node.func, namespace)
            if inspect.isfunction(callee):
                _walk(callee, seen, found)


@functools.lru_cache(maxsize=256)
def keys_of(*builders: Callable[..., Any]) -> tuple[str, ...]:
    """Every scenario key the builders read (in first-read order), with what they call on `v`.
    Parsed once per set of builders in a process (a source does not change while it runs)."""
    found: dict[str, None] = {}
    seen: set[Any] = set()
    for fn in builders:
        _walk(fn, seen, found)
    return tuple(found)
