"""Reading untrusted YAML: bounded, plain, with line numbers so errors can point at the offending line.

Every YAML document gsi-assess reads from a user (dossiers, fleet files,
coefficient files) goes through :func:`read_yaml` or :func:`parse_yaml`:

* the file must be a regular file within ``yaml_file_bytes`` (:mod:`gsi_assess.inputfiles`);
* nesting deeper than ``yaml_depth`` is refused while the document is composed (before
  Python's recursion limit could be reached), as are more than ``yaml_aliases`` aliases;
* the composed node graph is then walked once, without expanding anything: more than
  ``yaml_nodes`` values *with every alias expanded* (an alias bomb), a recursive alias, a
  text longer than ``text_chars``, a key that is not text, a key given twice, or a tag other
  than the plain ones is refused with its field path and line;
* only then is the document constructed, into plain Python values only: ``str``, ``int``,
  ``float``, ``bool``, ``None``, lists and mappings with text keys. Dates stay text (pydantic
  parses them where a field is a date, so ``2026-13-45`` is a field error, not a crash);
  ``!!set``, ``!!binary``, ``!!omap``, ``!!python/…`` and other tags are refused.

The scanner and parser are libyaml's where PyYAML was built with it (several times faster),
the composer is PyYAML's with the limits above.
"""

from __future__ import annotations

import dataclasses
import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from yaml.composer import Composer
from yaml.constructor import SafeConstructor
from yaml.resolver import Resolver

from . import limits as _limits
from .errors import UserError, excerpt
from .inputfiles import decode, read_bytes

_TAG = "tag:yaml.org,2002:"
PLAIN_SCALAR_TAGS = frozenset(_TAG + t for t in ("str", "int", "float", "bool", "null", "timestamp", "merge"))
"""Scalar tags a document may use (timestamps are read as text)."""
PLAIN_HINT = "a dossier holds only text, numbers, true/false, null, lists and mappings"
KEY_TAGS = frozenset({_TAG + "str", _TAG + "merge"})
INT_DIGITS = 30
"""Longest integer accepted (Python refuses to convert very long digit strings)."""


@dataclass(frozen=True)
class YamlDocument:
    """A parsed YAML file that remembers where each value came from."""

    path: Path
    data: Any
    root: yaml.Node | None
    sha256: str = ""
    """SHA-256 of the bytes read (empty when parsed from text)."""

    def line_of(self, loc: tuple) -> int | None:
        """1-based line of the value at ``loc`` (keys and list indices), or of its nearest parent."""
        node = self.root
        line = None if node is None else node.start_mark.line + 1
        for key in loc:
            if isinstance(node, yaml.MappingNode):
                match = next((v for k, v in node.value if getattr(k, "value", None) == str(key)), None)
                if match is None:
                    return line
                node = match
            elif isinstance(node, yaml.SequenceNode) and isinstance(key, int) and 0 <= key < len(node.value):
                node = node.value[key]
            else:
                return line
            line = node.start_mark.line + 1
        return line


class _Refused(Exception):
    """A limit or rule broken while composing; carries the mark of the offending node."""

    def __init__(self, message: str, mark, hint: str | None = None, field: str | None = None) -> None:
        super().__init__(message)
        self.message, self.mark, self.hint, self.field = message, mark, hint, field or None


class _LimitedComposer(Composer):
    """PyYAML's composer with a nesting-depth and an alias cap, checked before recursing."""

    def __init__(self, limits: _limits.Limits) -> None:
        super().__init__()
        self._depth = 0
        self._aliases = 0
        self._limits = limits

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > self._limits.yaml_aliases:
                raise _Refused(_limits.exceeded("yaml_aliases", self._aliases, "the number of aliases",
                                                limits=self._limits), self.peek_event().start_mark)
            return super().compose_node(parent, index)
        self._depth += 1
        if self._depth > self._limits.yaml_depth:
            raise _Refused(_limits.exceeded("yaml_depth", self._depth, "the nesting depth", limits=self._limits),
                           self.peek_event().start_mark)
        try:
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


class _PlainConstructor(SafeConstructor):
    """SafeConstructor that reads timestamps as text (the document was checked before construction)."""

    def construct_text(self, node):
        return self.construct_scalar(node)


_PlainConstructor.add_constructor(_TAG + "timestamp", _PlainConstructor.construct_text)

try:
    from yaml._yaml import CParser as _Parser  # libyaml

    class _Loader(_LimitedComposer, _Parser, _PlainConstructor, Resolver):
        def __init__(self, text: str, limits: _limits.Limits) -> None:
            _Parser.__init__(self, text)
            _LimitedComposer.__init__(self, limits)
            _PlainConstructor.__init__(self)
            Resolver.__init__(self)

        # CParser brings its own composing methods; the limited composer's must win.
        get_single_node = _LimitedComposer.get_single_node
        compose_document = _LimitedComposer.compose_document
        compose_node = _LimitedComposer.compose_node
except ImportError:  # PyYAML without libyaml: the pure-Python scanner and parser
    from yaml.parser import Parser as _PyParser
    from yaml.reader import Reader
    from yaml.scanner import Scanner

    class _Loader(Reader, Scanner, _PyParser, _LimitedComposer, _PlainConstructor, Resolver):  # type: ignore[no-redef]
        def __init__(self, text: str, limits: _limits.Limits) -> None:
            Reader.__init__(self, text)
            Scanner.__init__(self)
            _PyParser.__init__(self)
            _LimitedComposer.__init__(self, limits)
            _PlainConstructor.__init__(self)
            Resolver.__init__(self)


def _path_text(loc: tuple) -> str:
    text = ""
    for part in loc:
        text += f"[{part}]" if isinstance(part, int) else (("." if text else "") + str(part))
    return text


def _short_tag(tag: str) -> str:
    return "!!" + tag[len(_TAG):] if tag.startswith(_TAG) else tag


def check_plain(root: yaml.Node, limits: _limits.Limits) -> None:
    """Walk the composed document once, without expanding aliases; raise :class:`_Refused` at the
    first node that breaks a rule (see the module docstring). Shared (aliased) nodes are sized once."""
    size: dict[int, int] = {}
    active: set[int] = set()
    # Iterative post-order walk: (node, loc, children pushed?)
    stack: list[tuple[yaml.Node, tuple, bool]] = [(root, (), False)]
    while stack:
        node, loc, expanded = stack.pop()
        key = id(node)
        if expanded:
            active.discard(key)
            children = _children(node)
            total = 1 + sum(size[id(c)] for _, c in children)
            size[key] = total
            if total > limits.yaml_nodes:
                raise _Refused(_limits.exceeded("yaml_nodes", total, "the number of values with aliases expanded "
                                                "(at least)", limits=limits), node.start_mark,
                               hint="a document this large is refused before it is expanded")
            continue
        if key in size:
            continue
        if key in active:
            raise _Refused("an alias refers to a list or mapping that contains it (a recursive structure)",
                           node.start_mark, hint="remove the recursive alias")
        where = _path_text(loc)
        if isinstance(node, yaml.ScalarNode):
            if node.tag not in PLAIN_SCALAR_TAGS:
                raise _Refused(f"YAML tag {excerpt(_short_tag(node.tag))} is not allowed", node.start_mark,
                               hint=PLAIN_HINT, field=where)
            if len(node.value) > limits.text_chars:
                raise _Refused(_limits.exceeded("text_chars", len(node.value), "the length of this text",
                                                limits=limits), node.start_mark, hint="shorten it", field=where)
            if node.tag == _TAG + "int" and len(node.value) > INT_DIGITS:
                raise _Refused(f"this number has {len(node.value)} digits", node.start_mark,
                               hint="write a number of ordinary size", field=where)
            size[key] = 1
            continue
        expected = _TAG + ("seq" if isinstance(node, yaml.SequenceNode) else "map")
        if node.tag != expected:
            raise _Refused(f"YAML tag {excerpt(_short_tag(node.tag))} is not allowed", node.start_mark,
                           hint=PLAIN_HINT, field=where)
        active.add(key)
        stack.append((node, loc, True))
        if isinstance(node, yaml.MappingNode):
            seen: dict[str, int] = {}
            for key_node, _ in node.value:
                if not isinstance(key_node, yaml.ScalarNode) or key_node.tag not in KEY_TAGS:
                    shown = excerpt(key_node.value) if isinstance(key_node, yaml.ScalarNode) else "a list or mapping"
                    raise _Refused(f"mapping key {shown} is not text", key_node.start_mark,
                                   hint="keys are names: put a key such as 1, true or null in quotes", field=where)
                if key_node.tag == _TAG + "str" and len(key_node.value) > limits.text_chars:
                    raise _Refused(f"a mapping key has {len(key_node.value):,} characters", key_node.start_mark,
                                   hint="keys are short names", field=where)
                if key_node.value in seen:
                    raise _Refused(f"duplicate key {excerpt(key_node.value)} (first given on line "
                                   f"{seen[key_node.value]})", key_node.start_mark, hint="give each key once",
                                   field=where)
                seen[key_node.value] = key_node.start_mark.line + 1
        for child_loc, child in reversed(_children(node, loc)):
            stack.append((child, child_loc, False))


def _children(node: yaml.Node, loc: tuple = ()) -> list[tuple[tuple, yaml.Node]]:
    if isinstance(node, yaml.SequenceNode):
        return [(loc + (i,), c) for i, c in enumerate(node.value)]
    if isinstance(node, yaml.MappingNode):
        out = []
        for k, v in node.value:
            name = k.value if isinstance(k, yaml.ScalarNode) else "?"
            out.append((loc + (name,), k))
            out.append((loc + (name,), v))
        return out
    return []


def parse_yaml(text: str, *, path: str | Path, what: str = "file") -> YamlDocument:
    """Parse YAML ``text`` (from ``path``, for messages) under the limits in force."""
    path = Path(path)
    limits = _limits.active()
    if text.startswith("\ufeff"):
        text = text[1:]
    loader = _Loader(text, limits)
    try:
        root = loader.get_single_node()
        if root is not None:
            check_plain(root, limits)
        data = None if root is None else loader.construct_document(root)
    except _Refused as exc:
        raise UserError(exc.message, file=path, line=_line(exc.mark), hint=exc.hint, field=exc.field) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = (exc.problem or exc.context or "malformed YAML").strip()
        raise UserError(f"malformed YAML: {problem}", file=path, line=_line(mark),
                        hint="check indentation, colons and quotes on that line") from None
    except yaml.YAMLError as exc:
        raise UserError(f"malformed YAML: {exc}", file=path) from None
    except (ValueError, TypeError, OverflowError) as exc:  # a scalar PyYAML's constructors cannot convert
        raise UserError(f"a value cannot be read: {exc}", file=path) from None
    finally:
        dispose = getattr(loader, "dispose", None)
        if dispose is not None:
            dispose()
    return YamlDocument(path=path, data=data, root=root)


def _line(mark) -> int | None:
    return None if mark is None else mark.line + 1


def read_yaml(path: str | Path, *, what: str = "file") -> YamlDocument:
    """Read and parse the YAML file ``path``: a regular file within the limits in force; every
    problem (missing, too large, not UTF-8, malformed, refused by a limit) is a :class:`UserError`."""
    path = Path(path)
    data = read_bytes(path, what=what, kind="yaml")
    document = parse_yaml(decode(data, path=path, what=what), path=path, what=what)
    return dataclasses.replace(document, sha256=hashlib.sha256(data).hexdigest())


def yaml_format(path: str | Path) -> str | None:
    """The top-level ``format`` of a YAML file, or None when it has none or cannot be read safely
    (for sorting files by kind; reading it properly reports the problem)."""
    try:
        doc = read_yaml(path)
    except UserError:
        return None
    if isinstance(doc.data, dict) and isinstance(doc.data.get("format"), str):
        return doc.data["format"]
    return None
