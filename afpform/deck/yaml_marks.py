"""YAML parsing that remembers where every key and value came from.

``parse_yaml(text, filename)`` returns plain Python data (dict / list / str /
int / float / bool / None) and a ``MarkMap``: for every key path (a tuple of str
keys and int list indices from the document root) the ``Mark`` (file, line,
col; 1-based) of the key and of the value. Duplicate keys, non-string keys and
YAML syntax errors become ``DeckError`` located where PyYAML saw them.

Numbers: unlike plain PyYAML (YAML 1.1), ``1e-3`` and ``5E6`` (no decimal
point) are read as floats, as every engineer expects.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import yaml
from yaml.events import MappingStartEvent, SequenceStartEvent
from yaml.nodes import MappingNode, ScalarNode, SequenceNode

from ..errors import DeckError

__all__ = ["Mark", "MarkMap", "MarkedLoader", "parse_yaml", "make_excerpt", "describe_value"]

# Parser limits (docs/deck-format.md, "Limits"): each makes a DeckError located where the
# parser stands, so that no input can exhaust the recursion limit, the memory or the time of
# the pure-Python parser (about 0.2 MB/s). Decks are a few kB; big tables belong in csv files.
MAX_DOCUMENT_BYTES = 1 << 20     # characters of one YAML text (a deck, an include, a --set value)
MAX_DEPTH = 50                   # nesting of mappings and lists (the shipped decks use 8 at most)
MAX_NODES = 100_000              # values (keys not counted) of one document after alias expansion
MAX_ALIAS_NODES = 10_000         # values that alias expansion adds (alias bombs)
EXCERPT_WIDTH = 100              # characters of a source line shown under an error


@dataclass(frozen=True)
class Mark:
    """A source position: file (path string, or "--set"), 1-based line/col (None for --set).

    ``override`` holds the override text ("path=value") for values given by --set.
    """

    file: str
    line: int | None
    col: int | None
    override: str | None = None

    def __str__(self) -> str:
        if self.override is not None:
            return f"--set {self.override}"
        return f"{self.file}:{self.line}:{self.col}"


class MarkMap:
    """Key and value marks by key path; `key` has no entry for list items and the root."""

    def __init__(self):
        self.key: dict[tuple, Mark] = {}
        self.value: dict[tuple, Mark] = {}

    def prefixed(self, prefix: tuple) -> MarkMap:
        """A copy with every key path prefixed by `prefix`."""
        out = MarkMap()
        out.key = {prefix + k: m for k, m in self.key.items()}
        out.value = {prefix + k: m for k, m in self.value.items()}
        return out

    def drop_under(self, prefix: tuple, keep_self: bool = False) -> None:
        """Forget the marks of `prefix`'s descendants (and of `prefix` unless keep_self)."""
        n = len(prefix)
        for d in (self.key, self.value):
            for k in [k for k in d if k[:n] == prefix and (len(k) > n or not keep_self)]:
                del d[k]

    def update(self, other: MarkMap) -> None:
        self.key.update(other.key)
        self.value.update(other.value)

    def lookup(self, keypath: tuple, prefer: str = "value") -> tuple[Mark | None, tuple]:
        """(mark, path it belongs to) of keypath or its nearest parent that has one.

        prefer="key": the key's mark when there is one, else the value's.
        prefer="value": the value's mark. A parent found instead of keypath
        itself is always located at its key (where it is named).
        """
        kp = tuple(keypath)
        first = True
        while True:
            if first and prefer == "value":
                m = self.value.get(kp)
            else:
                m = self.key.get(kp) or self.value.get(kp)
            if m is not None:
                return m, kp
            if not kp:
                return None, ()
            kp = kp[:-1]
            first = False


# ---------------------------------------------------------------------------- loader

_FLOAT_RE = re.compile(r"""^(?:
     [-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+\.[0-9_]*
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""", re.X)


class MarkedLoader(yaml.SafeLoader):
    """SafeLoader that builds plain data while recording a MarkMap (see parse_yaml)."""

    def __init__(self, stream, filename: str = "<deck>"):
        super().__init__(stream)
        self.filename = filename
        self.markmap = MarkMap()
        self._count = 0          # values built (build), aliases expanded
        self._seen: set = set()  # ids of the nodes built once: a second visit is an alias copy
        self._aliased = 0
        self._depth = 0          # nesting of the node being composed
        self._cpath: list = []   # its key path (None for the root and for keys)
        self._composed = 0

    def compose_node(self, parent, index):
        """PyYAML's composer recurses once per nesting level: bound the depth (and count the
        values) here, before a deep document reaches Python's recursion limit."""
        # index: the item number in a list, the key node of a mapping value, None for a key
        step = (index if isinstance(index, int) else index.value
                if isinstance(index, ScalarNode) else None)
        self._cpath.append(step)
        nested = self.check_event(SequenceStartEvent, MappingStartEvent)
        self._depth += nested    # the root mapping is level 1
        try:
            if self._depth > MAX_DEPTH:
                m = self.peek_event().start_mark
                raise self._error(f"nesting too deep: more than {MAX_DEPTH} levels of "
                                  "mappings and lists", m, self._compose_path())
            self._composed += 1
            if self._composed > MAX_NODES:
                m = self.peek_event().start_mark
                raise self._error(f"document too large: more than {MAX_NODES:,} values "
                                  "(give long tables as csv files)", m, self._compose_path())
            return super().compose_node(parent, index)
        finally:
            self._depth -= nested
            self._cpath.pop()

    def _compose_path(self) -> tuple:
        return tuple(k for k in self._cpath if k is not None)

    def _mark(self, m) -> Mark:
        return Mark(self.filename, m.line + 1, m.column + 1)

    def _error(self, message: str, m, keypath: tuple) -> DeckError:
        return DeckError(message, file=self.filename, line=m.line + 1, col=m.column + 1,
                         keypath=keypath, excerpt=make_excerpt(m.buffer, m.line + 1, m.column + 1)
                         if m.buffer else None)

    def build(self, node, path: tuple = (), stack: frozenset = frozenset()):
        """Plain data of `node`, recording value marks (and key marks) under `path`."""
        self._count += 1
        if id(node) in self._seen:
            self._aliased += 1
            if self._aliased > MAX_ALIAS_NODES:
                raise self._error(f"alias expansion too large: aliases repeat more than "
                                  f"{MAX_ALIAS_NODES:,} values", node.start_mark, path)
        else:
            self._seen.add(id(node))
        if self._count > MAX_NODES:
            raise self._error(f"document too large: more than {MAX_NODES:,} values after "
                              "alias expansion", node.start_mark, path)
        if len(path) >= MAX_DEPTH and isinstance(node, (SequenceNode, MappingNode)):
            raise self._error(f"nesting too deep: more than {MAX_DEPTH} levels of mappings "
                              "and lists (after alias expansion)", node.start_mark, path)
        if id(node) in stack:
            raise self._error("recursive alias (a node that contains itself)", node.start_mark, path)
        if (isinstance(node, ScalarNode) and node.value == "" and node.style is None
                and node.start_mark.index == node.end_mark.index and path in self.markmap.key):
            # an empty value ("key:" with nothing after it): locate it at its key
            self.markmap.value[path] = self.markmap.key[path]
        else:
            self.markmap.value[path] = self._mark(node.start_mark)
        if isinstance(node, ScalarNode):
            return self.construct_object(node, deep=True)
        stack = stack | {id(node)}
        if isinstance(node, SequenceNode):
            return [self.build(child, path + (i,), stack) for i, child in enumerate(node.value)]
        if isinstance(node, MappingNode):
            self.flatten_mapping(node)  # resolves "<<" merge keys
            out: dict = {}
            first_seen: dict = {}
            for key_node, value_node in node.value:
                if not isinstance(key_node, ScalarNode):
                    raise self._error("keys must be plain names, found a "
                                      f"{'list' if isinstance(key_node, SequenceNode) else 'mapping'}",
                                      key_node.start_mark, path)
                key = self.construct_object(key_node, deep=True)
                if not isinstance(key, str):
                    raise self._error(
                        f"keys must be strings, found {describe_value(key)} "
                        f"(write it in quotes: '{key_node.value}')", key_node.start_mark, path)
                if key in first_seen:
                    fm = first_seen[key]
                    raise self._error(f"duplicate key '{key}' (first given at line {fm.line + 1}, "
                                      f"column {fm.column + 1})", key_node.start_mark, path + (key,))
                first_seen[key] = key_node.start_mark
                self.markmap.key[path + (key,)] = self._mark(key_node.start_mark)
                out[key] = self.build(value_node, path + (key,), stack)
            return out
        raise self._error(f"unsupported YAML node {node!r}", node.start_mark, path)


def _install_float_resolver(cls) -> None:
    resolvers = {}
    for ch, lst in cls.yaml_implicit_resolvers.items():
        resolvers[ch] = [(tag, rx) for tag, rx in lst if tag != "tag:yaml.org,2002:float"]
    cls.yaml_implicit_resolvers = resolvers
    cls.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_RE, list("-+0123456789."))


_install_float_resolver(MarkedLoader)


def parse_yaml(text: str, filename: str = "<deck>") -> tuple[object, MarkMap]:
    """Parse one YAML document: (data, marks). Raises DeckError on any YAML problem."""
    loader = None
    if len(text) > MAX_DOCUMENT_BYTES:
        raise DeckError(f"document too large: {len(text):,} characters, at most "
                        f"{MAX_DOCUMENT_BYTES:,} (give long tables as csv files)",
                        file=filename, line=1, col=1)
    try:
        try:
            loader = MarkedLoader(text, filename)
            node = loader.get_single_node()
        except yaml.MarkedYAMLError as exc:
            raise _syntax_error(exc, text, filename) from None
        except yaml.YAMLError as exc:  # reader errors (bad characters)
            pos = getattr(exc, "position", None)
            line, col = _line_col(text, pos) if pos is not None else (None, None)
            reason = getattr(exc, "reason", None) or str(exc)
            raise DeckError(f"cannot read YAML: {reason}", file=filename, line=line, col=col,
                            excerpt=make_excerpt(text, line, col)) from None
        if node is None:
            return None, loader.markmap
        try:
            data = loader.build(node)
        except yaml.MarkedYAMLError as exc:  # constructor errors (bad tags, bad values)
            raise _syntax_error(exc, text, filename) from None
        return data, loader.markmap
    finally:
        if loader is not None:
            loader.dispose()


def parse_scalar(text: str) -> object:
    """A YAML scalar or flow value (used for --set values), with the deck's number rules."""
    data, _ = parse_yaml(text, "--set")
    return data


def _line_col(text: str, index: int) -> tuple[int, int]:
    before = text[:index]
    line = before.count("\n") + 1
    col = index - (before.rfind("\n") + 1) + 1
    return line, col


def _syntax_error(exc: yaml.MarkedYAMLError, text: str, filename: str) -> DeckError:
    m = exc.problem_mark or exc.context_mark
    problem = exc.problem or "invalid YAML"
    msg = f"YAML syntax error: {problem}"
    if exc.context:
        ctx = exc.context
        if exc.context_mark is not None and m is not None and exc.context_mark.line != m.line:
            ctx += f" at line {exc.context_mark.line + 1}"
        msg += f" ({ctx})"
    if m is None:
        return DeckError(msg, file=filename)
    line, col = m.line + 1, m.column + 1
    return DeckError(msg, file=filename, line=line, col=col, excerpt=make_excerpt(text, line, col))


def make_excerpt(text: str | None, line: int | None, col: int | None) -> str | None:
    """The source line `line` of `text` with a caret under column `col` (compiler style)."""
    if not text or line is None:
        return None
    lines = text.split("\n")
    if not 1 <= line <= len(lines):
        return None
    src = lines[line - 1].rstrip("\r\n").replace("\0", "")
    if len(src) > EXCERPT_WIDTH:
        # a window of the long line around the column, so that the message stays readable
        c = min(max(col or 1, 1), len(src) + 1)
        lo = max(0, min(c - 1 - EXCERPT_WIDTH // 2, len(src) - EXCERPT_WIDTH))
        hi = lo + EXCERPT_WIDTH
        src = ("..." if lo > 0 else "") + src[lo:hi] + ("..." if hi < len(src) else "")
        if col is not None:
            col = c - lo + (3 if lo > 0 else 0)
    num = str(line)
    gutter = " " * len(num)
    out = f" {num} | {src}"
    if col is not None:
        pad = "".join("\t" if ch == "\t" else " " for ch in src[: max(col - 1, 0)])
        out += f"\n {gutter} | {pad}^"
    return out


def describe_value(value, limit: int = 60) -> str:
    """A short description of a value for messages: "list [1, 2]", "string 'abc'", ..."""
    if value is None:
        return "an empty value (null)"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return f"number {value!r}"
    if isinstance(value, str):
        s = value if len(value) <= limit else value[: limit - 3] + "..."
        return f"string {s!r}"
    if isinstance(value, list):
        return f"list {_short(value, limit)}"
    if isinstance(value, dict):
        if not value:
            return "an empty mapping {}"
        return f"mapping {_short(value, limit)}"
    return f"{type(value).__name__} {_short(value, limit)}"


def _short(value, limit: int) -> str:
    try:
        s = yaml.safe_dump(value, default_flow_style=True, width=10**6, sort_keys=False).strip()
        if s.endswith("..."):
            s = s[:-3].strip()
    except yaml.YAMLError:
        s = repr(value)
    return s if len(s) <= limit else s[: limit - 3] + "..."
