"""Load a deck: read, include, override, validate, convert units, fill defaults, check.

``load_deck(path, overrides)`` returns a ``Deck`` whose ``data`` is exactly what
docs/deck-format.md promises the model builder. Every mistake becomes a
``DeckError`` located at the offending key or value (file:line:col, or the
``--set`` override that gave it). Nothing here imports numba; pint is imported
only when a unit string is met.
"""

from __future__ import annotations

import difflib
import math
import os
import re
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path

import yaml

from ..errors import DeckError
from . import schema as _schema
from .units import DEFAULT_UNITS, UnitError, UnitSystem
from .yaml_marks import Mark, MarkMap, describe_value, make_excerpt, parse_yaml

__all__ = ["Deck", "load_deck"]

SECTIONS = ("curves", "materials", "parts", "sets", "boundary", "loads", "contacts",
            "fluid_cells", "control", "output")


def _display(p: Path) -> str:
    """How a file is named in messages: relative to the current directory when inside it."""
    try:
        return str(p.relative_to(Path.cwd()))
    except ValueError:
        return str(p)


def _keypath_str(keypath) -> str:
    return DeckError("", keypath=tuple(keypath)).keypath_str


def _did_you_mean(word, choices) -> str:
    if not isinstance(word, str):
        return ""
    choices = [c for c in choices if isinstance(c, str)]
    lower = {c.lower(): c for c in choices}
    if word.lower() in lower and lower[word.lower()] != word:
        return f" (did you mean '{lower[word.lower()]}'?)"
    m = difflib.get_close_matches(word, choices, n=1, cutoff=0.6)
    return f" (did you mean '{m[0]}'?)" if m else ""


# ================================================================================ Deck

class Deck:
    """A loaded deck.

    path: the main deck file (resolved). data: the validated, converted, completed
    content (see docs/deck-format.md). units: names of the deck's units. text: the
    main deck file's text. marks: where every key and value came from.
    """

    def __init__(self, path: Path, data: dict, units: dict, text: str, marks: MarkMap,
                 sources: dict[str, str], included_from: dict | None = None):
        self.path = path
        self.data = data
        self.units = units
        self.text = text
        self.marks = marks
        self._sources = sources
        self._included_from = included_from or {}

    def __repr__(self) -> str:
        return f"Deck({str(self.path)!r})"

    def resolved_yaml(self) -> str:
        """The final data as YAML (loadable again with load_deck)."""
        head = f"# afpform deck resolved from {self.path}\n"
        return head + yaml.dump(self.data, Dumper=_FlowListDumper, sort_keys=False,
                                allow_unicode=True, width=100)

    def where(self, keypath: tuple) -> str:
        """'file:line:col' of the key at keypath (or of its nearest parent that has a mark);
        '--set path=value' for values given by an override."""
        mark, _ = self.marks.lookup(tuple(keypath), prefer="key")
        if mark is None:
            return _display(self.path)
        return str(mark)

    def error(self, keypath: tuple, message: str, at: str | None = None) -> DeckError:
        """A DeckError located at keypath, with an excerpt.

        at="value" locates it at the value, at="key" at the key; by default scalars are
        located at their value and mappings/lists at their key.
        """
        if at is None:
            at = "key" if isinstance(_get(self.data, keypath), (dict, list)) else "value"
        return _make_error(self.marks, self._sources, _display(self.path), keypath, message, at,
                           self._included_from)


def _get(data, keypath):
    cur = data
    for k in keypath:
        try:
            cur = cur[k]
        except (KeyError, IndexError, TypeError):
            return None
    return cur


def _make_error(marks: MarkMap, sources: dict, default_file: str, keypath, message: str,
                at: str = "value", included_from: dict | None = None) -> DeckError:
    keypath = tuple(keypath)
    mark, _ = marks.lookup(keypath, prefer=at)
    if mark is None:
        return DeckError(message, file=default_file, keypath=keypath)
    if mark.override is not None:
        return DeckError(f"{message} (given by --set {mark.override})", file="--set",
                         keypath=keypath)
    excerpt = make_excerpt(sources.get(mark.file), mark.line, mark.col)
    excerpt = _with_include_chain(excerpt, mark.file, included_from)
    return DeckError(message, file=mark.file, line=mark.line, col=mark.col, keypath=keypath,
                     excerpt=excerpt)


def _with_include_chain(excerpt: str | None, file: str, included_from: dict | None):
    """Add 'included from file:line:col' lines (compiler style) for errors in included files."""
    notes = []
    seen = set()
    while included_from and file in included_from and file not in seen:
        seen.add(file)
        m = included_from[file]
        notes.append(f" ({file} is included from {m})")
        file = m.file
    if not notes:
        return excerpt
    return "\n".join(([excerpt] if excerpt else []) + notes)


class _FlowListDumper(yaml.SafeDumper):
    pass


def _repr_list(dumper, data):
    flow = all(not isinstance(v, (dict, list)) for v in data) or all(
        isinstance(v, list) and all(not isinstance(w, (dict, list)) for w in v) for v in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


_FlowListDumper.add_representer(list, _repr_list)


# ================================================================================ loading

class _Loader:
    def __init__(self, path: Path):
        self.path = path
        self.display = _display(path)
        self.sources: dict[str, str] = {}   # display name -> text
        self.dirs: dict[str, Path] = {}     # display name -> directory of that file
        self.marks = MarkMap()
        self.units: UnitSystem | None = None
        self.included_from: dict[str, Mark] = {}  # display name -> mark of its include entry

    # -------------------------------------------------------------- errors
    def error(self, keypath, message: str, at: str = "value") -> DeckError:
        return _make_error(self.marks, self.sources, self.display, keypath, message, at,
                           self.included_from)

    def file_error(self, marks: MarkMap, keypath, message: str) -> DeckError:
        return _make_error(marks, self.sources, self.display, keypath, message, "value",
                           self.included_from)

    def base_dir(self, keypath) -> Path:
        """Directory that relative paths given at keypath are relative to."""
        mark, _ = self.marks.lookup(tuple(keypath), prefer="value")
        if mark is None or mark.override is not None:
            return self.path.parent
        return self.dirs.get(mark.file, self.path.parent)

    # -------------------------------------------------------------- files
    def read_file(self, path: Path, marks: MarkMap | None, at: tuple, what: str) -> str:
        try:
            raw = path.read_bytes()
        except OSError as exc:
            msg = f"cannot read {what} '{path}': {exc.strerror or exc}"
            if marks is None:
                raise DeckError(msg, file=str(path)) from None
            raise self.file_error(marks, at, msg) from None
        try:
            return raw.decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            msg = f"{what} '{path}' is not UTF-8 text ({exc.reason} at byte {exc.start})"
            if marks is None:
                raise DeckError(msg, file=str(path)) from None
            raise self.file_error(marks, at, msg) from None

    def load_file(self, path: Path, chain: tuple, parent_marks: MarkMap | None,
                  at: tuple) -> tuple[dict, MarkMap]:
        """Data of one file with its includes merged in, and its marks."""
        text = self.read_file(path, parent_marks, at, "deck file" if not chain else "include file")
        name = _display(path)
        self.sources[name] = text
        self.dirs[name] = path.parent
        if parent_marks is not None and name not in self.included_from:
            self.included_from[name] = parent_marks.value[at]
        try:
            data, marks = parse_yaml(text, name)
        except DeckError as exc:
            exc.excerpt = _with_include_chain(exc.excerpt, name, self.included_from)
            raise
        if data is None:
            if not chain:
                raise DeckError("the deck is empty: expected a mapping that starts with "
                                "'afpform: 1'", file=name, line=1, col=1)
            data = {}
        if not isinstance(data, dict):
            raise self.file_error(marks, (), "a deck file must be a mapping of keys (afpform, "
                                  f"parts, ...), found {describe_value(data)}")
        inc = data.pop("include", None)
        merged: dict = {}
        mmarks = MarkMap()
        if inc is not None:
            if not isinstance(inc, list):
                raise self.file_error(marks, ("include",),
                                      f"expected a list of file paths, found {describe_value(inc)}")
            for i, entry in enumerate(inc):
                where = ("include", i)
                if not isinstance(entry, str) or not entry.strip():
                    raise self.file_error(marks, where,
                                          f"expected a file path, found {describe_value(entry)}")
                target = (path.parent / os.path.expanduser(entry)).resolve()
                stack = chain + (path,)
                if target in stack:
                    cycle = " -> ".join(_display(p) for p in stack[stack.index(target):])
                    raise self.file_error(marks, where,
                                          f"include cycle: {cycle} -> {_display(target)}")
                if not target.is_file():
                    raise self.file_error(marks, where, f"include file not found: '{entry}' "
                                          f"(looked for {target})")
                sub, submarks = self.load_file(target, stack, marks, where)
                _merge(merged, mmarks, sub, submarks)
        marks.drop_under(("include",))
        _merge(merged, mmarks, data, marks)
        return merged, mmarks

    # -------------------------------------------------------------- overrides
    def apply_override(self, data: dict, text: str) -> None:
        if not isinstance(text, str) or "=" not in text:
            raise DeckError(f"malformed --set '{text}': expected path.to.key=value "
                            "(e.g. --set control.end_time=5)", file="--set")
        key, _, raw = text.partition("=")
        key = key.strip()
        segs = key.split(".")
        if not key or any(not s.strip() for s in segs):
            raise DeckError(f"malformed --set '{text}': the key path '{key}' has an empty "
                            "part (expected path.to.key=value)", file="--set")
        segs = [s.strip() for s in segs]
        if segs[0] == "include":
            raise DeckError(f"--set '{text}': include cannot be changed with --set",
                            file="--set", keypath=("include",))
        try:
            value, _ = parse_yaml(raw, "--set")
        except DeckError as exc:
            raise DeckError(f"--set '{text}': cannot read the value '{raw}': {exc.message}",
                            file="--set", keypath=tuple(segs)) from None
        cur = data
        path: tuple = ()
        omark = Mark("--set", None, None, override=text)
        for i, seg in enumerate(segs):
            last = i == len(segs) - 1
            if isinstance(cur, list):
                if not re.fullmatch(r"-?\d+", seg):
                    raise DeckError(f"--set '{text}': {_keypath_str(path)} is a list, so '{seg}' "
                                    "must be an item number (0-based)", file="--set",
                                    keypath=path + (seg,))
                idx = int(seg)
                if idx < 0:
                    idx += len(cur)
                if not 0 <= idx <= len(cur):
                    raise DeckError(f"--set '{text}': item {seg} is out of range "
                                    f"({_keypath_str(path)} has {len(cur)} items)",
                                    file="--set", keypath=path + (int(seg),))
                k = idx
                if idx == len(cur):
                    cur.append(None)
            elif isinstance(cur, dict):
                k = seg
            else:
                raise DeckError(f"--set '{text}': cannot set '{seg}' inside "
                                f"{_keypath_str(path)}, which is {describe_value(cur)} (not a "
                                "mapping or list)", file="--set", keypath=path)
            path = path + (k,)
            if last:
                self.marks.drop_under(path)
                cur[k] = value
                self._mark_override(path, value, omark)
            else:
                if (isinstance(cur, dict) and k not in cur) or cur[k] is None:
                    # a missing intermediate is created: a list if an item number follows
                    cur[k] = [] if re.fullmatch(r"\d+", segs[i + 1]) else {}
                    self.marks.drop_under(path)
                    self.marks.value[path] = omark
                    if isinstance(k, str):
                        self.marks.key[path] = omark
                cur = cur[k]

    def _mark_override(self, path, value, omark):
        if isinstance(path[-1], str):
            self.marks.key[path] = omark
        self.marks.value[path] = omark
        if isinstance(value, dict):
            for k, v in value.items():
                self._mark_override(path + (k,), v, omark)
        elif isinstance(value, list):
            for i, v in enumerate(value):
                self._mark_override(path + (i,), v, omark)


def _merge(base: dict, bmarks: MarkMap, over: dict, omarks: MarkMap) -> None:
    """Merge `over` into `base` (over wins; mappings recursively, anything else replaced),
    and the marks likewise. A null over a mapping removes it (as in Helm's values): a deck
    that includes another can drop one of its sets, parts or contacts' keys."""
    replaced: set = set()
    removed: list = []

    def rec(b: dict, o: dict, path: tuple):
        for k, v in o.items():
            p = path + (k,)
            if k in b and isinstance(b[k], dict) and isinstance(v, dict):
                rec(b[k], v, p)
            elif v is None and isinstance(b.get(k), dict):
                del b[k]
                replaced.add(p)
                removed.append(p)
            else:
                if k in b:
                    replaced.add(p)
                b[k] = v

    rec(base, over, ())
    if replaced:
        for d in (bmarks.key, bmarks.value):
            stale = [kp for kp in d if any(kp[:i] in replaced for i in range(1, len(kp) + 1))]
            for kp in stale:
                del d[kp]
    bmarks.update(omarks)
    for p in removed:
        for d in (bmarks.key, bmarks.value):
            d.pop(p, None)


# ================================================================================ numbers

def _check_finite(data, ld: _Loader, after: str = "") -> None:
    """Every number of the deck is finite: a NaN or an infinity (YAML .nan, .inf, 1e999, an
    --set value, a unit string that overflows) is a deck error at its key path, before the
    schema (whose bounds NaN passes: every comparison with NaN is false) and the model see
    it. after: a note for numbers made by the loader (unit conversion)."""
    stack = [((), data)]
    while stack:
        path, v = stack.pop()
        if isinstance(v, float):
            if not math.isfinite(v):
                raise ld.error(path, f"expected a finite number, found {v!r}{after}")
        elif isinstance(v, dict):
            stack.extend(reversed([(path + (k,), x) for k, x in v.items()]))
        elif isinstance(v, list):
            stack.extend(reversed([(path + (i,), x) for i, x in enumerate(v)]))


# ================================================================================ validation

_VALIDATOR = None


def _validator():
    global _VALIDATOR
    if _VALIDATOR is None:
        from jsonschema import Draft202012Validator

        _VALIDATOR = Draft202012Validator(_schema.deck_schema())
    return _VALIDATOR


_TYPE_NAMES = {"object": "a mapping", "array": "a list", "string": "a string",
               "integer": "an integer", "number": "a number", "boolean": "true or false",
               "null": "nothing"}


def _expected(schema: dict) -> str:
    if not isinstance(schema, dict):
        return "a valid value"
    if "x-expected" in schema:
        return schema["x-expected"]
    dim = schema.get("x-dim")
    if dim:
        if "|" in dim:
            return ("a number or a string with units (a velocity or length for ux/uy/uz, a rate "
                    "or rotation for rx/ry/rz)")
        if dim == "dimensionless":
            return "a number"
        if dim == "angle":
            return "an angle: a number (degrees) or a string with units such as '90 deg'"
        if dim == "rotation":
            return "a rotation: a number (radians) or a string with units such as '90 deg'"
        return f"a number or a string with units of {dim}"
    if "enum" in schema:
        return "one of " + ", ".join(str(v) for v in schema["enum"])
    if "const" in schema:
        return repr(schema["const"])
    t = schema.get("type")
    types = [x for x in (t if isinstance(t, list) else [t]) if x and x != "null"]
    if types:
        return " or ".join(_TYPE_NAMES.get(x, x) for x in types)
    return "a valid value"


def _item_name(path: tuple) -> str:
    """'thickness', 'size[1]', ... for messages."""
    out = ""
    for k in reversed(path):
        if isinstance(k, int):
            out = f"[{k}]" + out
        else:
            return str(k) + out
    return out or "the deck"


def _num(v) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


def _bound_msg(name: str, validator: str, bound, instance, unit: str = "") -> str:
    op = {"minimum": ">=", "exclusiveMinimum": ">", "maximum": "<=",
          "exclusiveMaximum": "<"}[validator]
    found = instance if isinstance(instance, str) else _num(instance)
    return f"{name} must be {op} {_num(bound)}, found {found}{unit}"


def _exclusive_keys(schema) -> list | None:
    """['plate', 'file'] when schema['oneOf'] is the 'exactly one of these keys' pattern."""
    alts = schema.get("oneOf") if isinstance(schema, dict) else None
    if not alts:
        return None
    keys = []
    for a in alts:
        if set(a) != {"required"} or len(a["required"]) != 1:
            return None
        keys.append(a["required"][0])
    return keys


def _exclusive_groups(schema) -> list | None:
    """[['E1', 'E2'], ['B1', 'B2']] for an `x-exactly-one` schema (null counts as absent)."""
    if isinstance(schema, dict) and "oneOf" in schema and schema.get("x-exactly-one"):
        return [list(g) for g in schema["x-exactly-one"]]
    return None


def _groups_phrase(groups: list) -> str:
    if all(len(g) == 1 for g in groups):
        return ", ".join(g[0] for g in groups)
    what = "pairs" if all(len(g) == 2 for g in groups) else "groups"
    return f"the {what} " + " or ".join("(" + ", ".join(g) + ")" for g in groups)


def _describe_exclusive_groups(path: tuple, groups: list, inst, note: str | None = None
                               ) -> _Problem:
    """The message of an 'exactly one of these keys (groups)' error; null counts as absent.
    note: added to the "found none" message, which then wins over other problems there."""
    name = _item_name(path)
    alts = _groups_phrase(groups)
    given = [k for k, v in inst.items() if v is not None] if isinstance(inst, dict) else []
    present = [k for k in given if any(k in g for g in groups)]
    hit = [g for g in groups if any(k in given for k in g)]
    if len(hit) > 1:
        first = next(k for k in present if k in hit[0])
        second = next(k for k in present if k in hit[1])
        a, b = sorted((first, second), key=present.index)
        return _Problem(path + (b,), f"give exactly one of {alts} in {name}, found both "
                        f"'{a}' and '{b}'", "key")
    if len(hit) == 1:
        g = hit[0]
        have = next(k for k in present if k in g)
        missing = [k for k in g if k not in given]
        if missing:
            return _Problem(path + (have,), f"'{have}' needs '{missing[0]}' too: missing key "
                            f"'{missing[0]}' in {name} (give exactly one of {alts})", "key",
                            weak=True)
    if note:
        return _Problem(path, f"{name} needs exactly one of {alts}, found none ({note})", "key",
                        weak=True, prio=-1)
    return _Problem(path, f"{name} needs exactly one of {alts}, found none", "key", weak=True)


class _Problem:
    """A formatted schema error: where, what, and how it ranks."""

    def __init__(self, path: tuple, message: str, at: str, weak: bool = False, prio: int = 0):
        self.path, self.message, self.at, self.weak = tuple(path), message, at, weak
        self.prio = prio  # lower wins among problems at the same place


def _refine(err) -> list:
    """Replace a oneOf/anyOf error by the errors of its only plausible branch, if any."""
    if (err.validator not in ("oneOf", "anyOf") or not err.context or _exclusive_keys(err.schema)
            or _exclusive_groups(err.schema)):
        return [err]
    branches = defaultdict(list)
    for c in err.context:
        branches[c.relative_schema_path[0]].append(c)
    viable = [errs for errs in branches.values()
              if not any(c.validator == "type" and not c.relative_path for c in errs)]
    if len(viable) == 1:
        errs = viable[0]
        # keep the oneOf's own message (naming every alternative) for a plain bad word
        if any(c.relative_path or c.validator not in ("enum", "const") for c in errs):
            out = []
            for c in errs:
                out.extend(_refine(c))
            return out
    return [err]


def _describe(err) -> _Problem:
    path = tuple(err.absolute_path)
    v = err.validator
    schema = err.schema if isinstance(err.schema, dict) else {}
    inst = err.instance
    if v == "additionalProperties":
        props = schema.get("properties", {})
        extras = [k for k in inst if k not in props]
        k = extras[0]
        allowed = list(props)
        msg = f"unknown key '{k}'{_did_you_mean(k, allowed)}; allowed keys: {', '.join(allowed)}"
        if schema.get("x-extra-message"):
            msg = schema["x-extra-message"].format(key=k)
        # a `then` branch (e.g. of a material type) knows the narrower list of keys
        return _Problem(path + (k,), msg, "key", prio=-1 if "then" in err.schema_path else 0)
    if v == "required":
        missing = [k for k in err.validator_value if k not in inst]
        k = missing[0]
        sub = schema.get("properties", {}).get(k, {})
        desc = sub.get("description", "") if isinstance(sub, dict) else ""
        where = f"in {_item_name(path)}" if path else "at the top level"
        msg = f"missing required key '{k}' {where}"
        if schema.get("x-required-note"):
            msg += f": {schema['x-required-note']}"
        elif desc:
            msg += f" ({desc.rstrip('.')})"
        return _Problem(path, msg, "key", weak=True)
    if v == "dependentRequired":
        for k, needs in err.validator_value.items():
            if k in inst:
                for n in needs:
                    if n not in inst:
                        return _Problem(path + (k,), f"'{k}' needs '{n}' too: missing key '{n}' "
                                        f"in {_item_name(path)}", "key", weak=True)
    if v == "oneOf" and _exclusive_groups(schema):
        return _describe_exclusive_groups(path, _exclusive_groups(schema), inst,
                                          schema.get("x-exactly-one-note"))
    if v == "oneOf" and _exclusive_keys(schema):
        keys = _exclusive_keys(schema)
        present = [k for k in inst if k in keys] if isinstance(inst, dict) else []
        alts = ", ".join(keys)
        if len(present) > 1:
            return _Problem(path + (present[1],),
                            f"give exactly one of {alts} in {_item_name(path)}, found both "
                            f"'{present[0]}' and '{present[1]}'", "key")
        return _Problem(path, f"{_item_name(path)} needs exactly one of {alts}, found none",
                        "key", weak=True)
    found = describe_value(inst)
    if v in ("type", "pattern"):
        return _Problem(path, f"expected {_expected(schema)}, found {found}", "value")
    if v == "enum":
        return _Problem(path, f"expected one of {', '.join(map(str, err.validator_value))}, "
                        f"found {found}{_did_you_mean(inst, err.validator_value)}", "value")
    if v == "const":
        return _Problem(path, f"expected {_expected(schema)}, found {found}", "value")
    if v in ("minimum", "exclusiveMinimum", "maximum", "exclusiveMaximum"):
        return _Problem(path, _bound_msg(_item_name(path), v, err.validator_value, inst), "value")
    if v in ("minItems", "maxItems"):
        n = len(inst)
        if "x-expected" in schema:
            what = f"list of {n} item{'s' if n != 1 else ''} {describe_value(inst)[5:]}" if n \
                else "an empty list"
            return _Problem(path, f"expected {schema['x-expected']}, found {what}", "value")
        if v == "minItems":
            return _Problem(path, f"{_item_name(path)} needs at least {err.validator_value} "
                            f"item{'s' if err.validator_value != 1 else ''}, found "
                            f"{'an empty list' if not n else found}", "value")
        return _Problem(path, f"{_item_name(path)} takes at most {err.validator_value} items, "
                        f"found {n}", "value")
    if v == "minProperties":
        what = {"parts": "part"}.get(_item_name(path), "entry")
        return _Problem(path, f"{_item_name(path)} needs at least one {what}, found none", "key")
    if v == "uniqueItems":
        return _Problem(path, f"{_item_name(path)} lists an item twice: {found}", "value")
    if v == "minLength":
        return _Problem(path, f"expected {_expected(schema)}, found an empty string", "value")
    if v == "propertyNames":
        return _Problem(path, f"names in {_item_name(path)} must not be empty", "key")
    if v in ("oneOf", "anyOf"):
        return _Problem(path, f"expected {_expected(schema)}, found {found}", "value")
    return _Problem(path, err.message, "value")


def _validate(data: dict, ld: _Loader) -> None:
    errors = list(_validator().iter_errors(data))
    if not errors:
        return
    problems = []
    for e in errors:
        for leaf in _refine(e):
            problems.append(_describe(leaf))

    def rank(p: _Problem):
        mark, _ = ld.marks.lookup(p.path, prefer=p.at)
        line = 0 if mark is None or mark.line is None else mark.line
        col = 0 if mark is None or mark.col is None else mark.col
        return (p.weak, line, col, p.prio, -len(p.path))

    best = min(problems, key=rank)
    raise ld.error(best.path, best.message, best.at)


# ================================================================================ schema walks

def _deref_branches(schema: dict, value) -> list[dict]:
    """The schema itself plus the `then` branches of its allOf/if that apply to value."""
    out = [schema]
    for sub in schema.get("allOf", ()):
        cond = sub.get("if")
        if cond is not None and _simple_match(cond, value) and "then" in sub:
            out.append(sub["then"])
    return out


def _simple_match(cond: dict, value) -> bool:
    if not isinstance(value, dict):
        return False
    if "not" in cond and _simple_match(cond["not"], value):
        return False
    for k in cond.get("required", ()):
        if k not in value:
            return False
    for k, s in cond.get("properties", {}).items():
        if k in value:
            if "const" in s and value[k] != s["const"]:
                return False
            if "enum" in s and value[k] not in s["enum"]:
                return False
    return True


def _child_schema(schemas: list[dict], key) -> dict | None:
    for s in reversed(schemas):  # `then` branches are the most specific
        if isinstance(key, int):
            items = s.get("items")
            if isinstance(items, dict):
                return items
        else:
            props = s.get("properties", {})
            if key in props:
                return props[key]
            addl = s.get("additionalProperties")
            if isinstance(addl, dict):
                return addl
    return None


def _oneof_branch(schema: dict, value) -> dict | None:
    """The typed oneOf branch (e.g. of `fix`) that fits value."""
    if isinstance(value, bool):
        return None
    want = {list: "array", str: "string", dict: "object", int: "number", float: "number"}.get(
        type(value))
    for b in schema.get("oneOf", ()):
        t = b.get("type")
        types = t if isinstance(t, list) else [t]
        if want in types or want == "number" and "integer" in types:
            return b
    return None


def _fill_defaults(value, schema: dict, path: tuple, skip: tuple = ("curves",)) -> None:
    """Fill schema defaults into present mappings; create absent option mappings that need
    nothing (hourglass, loads, output, ...) and set absent optional keys to None."""
    if isinstance(value, dict):
        if path and path[0] in skip:
            return
        schemas = _deref_branches(schema, value)
        for s in schemas:
            for k, sub in s.get("properties", {}).items():
                if k in value or not isinstance(sub, dict) or sub.get("x-no-fill"):
                    continue
                if "default" in sub:
                    value[k] = _copy(sub["default"])
                    continue
                t = sub.get("type")
                types = t if isinstance(t, list) else [t]
                if "null" in types:
                    value[k] = None
                elif types == ["object"] and not sub.get("required") and "oneOf" not in sub:
                    value[k] = {}
        order = {}
        for s in schemas:
            for k in s.get("properties", {}):
                order.setdefault(k, len(order))
        if order and any(k in order for k in value):
            items = sorted(value.items(), key=lambda kv: order.get(kv[0], len(order)))
            value.clear()
            value.update(items)
        for k, v in value.items():
            sub = _child_schema(schemas, k)
            if sub is not None and isinstance(v, (dict, list)):
                _fill_defaults(v, sub, path + (k,), skip)
    elif isinstance(value, list):
        sub = schema.get("items")
        if isinstance(sub, dict):
            for i, v in enumerate(value):
                _fill_defaults(v, sub, path + (i,), skip)


def _expand_laminates(data: dict, ld) -> None:
    """Turn each laminate into its plies (parts <name>_01 ... bottom to top, one plate each,
    raised along z by the spacing) and the contacts between neighbour plies (hourglass and
    damping take the part defaults). Runs after
    validation and unit conversion; the plies' marks are the laminate's, so errors on them
    point into the laminate."""
    lams = data.pop("laminates", None) or {}
    if not lams:
        return
    part_schema = _schema.deck_schema()["properties"]["parts"]["additionalProperties"]
    data.setdefault("parts", {})
    data.setdefault("contacts", [])
    for lname, lam in lams.items():
        at = ("laminates", lname)
        angles = list(lam["plies"]) * int(lam.get("repeat", 1))
        if lam.get("symmetric"):
            angles = angles + angles[::-1]
        n = len(angles)
        width = max(2, len(str(n)))
        t = float(lam["thickness"])
        dz = float(lam.get("spacing") or t)
        plate = dict(lam["plate"])
        o = list(plate.get("origin", [0.0, 0.0, 0.0]))
        names = [f"{lname}_{k + 1:0{width}d}" for k in range(n)]
        for k, (name, ang) in enumerate(zip(names, angles, strict=True)):
            if name in data["parts"]:
                raise ld.error(at, f"laminate '{lname}' makes a ply '{name}', but a part of "
                               "that name exists", at="key")
            p = dict(plate, origin=[o[0], o[1], o[2] + k * dz])
            along = lam.get("mesh_along_fibres", False)
            if along:
                p["mesh_angle"] = float(ang)
            part = {"mesh": {"plate": p},
                    "section": {"material": lam["material"], "thickness": t,
                                "fibre_angle": 0.0 if along else float(ang),
                                "fibre_reference": "mesh" if along else "axis",
                                "shear_factor": lam.get("shear_factor", 5 / 6)}}
            _fill_defaults(part, part_schema, ("parts", name))
            data["parts"][name] = part
            _alias_marks(ld, at, ("parts", name), {("mesh", "plate"): ("plate",),
                                                     ("section", "material"): ("material",),
                                                     ("section", "thickness"): ("thickness",),
                                                     ("section", "fibre_angle"): ("plies",)})
        c = lam.get("contact")
        if c is not None:
            for k in range(n - 1):
                data["contacts"].append({**c, "slave": names[k + 1], "master": names[k]})
        for j, c in enumerate(lam.get("ply_contacts") or []):
            if c["master"] in names:
                raise ld.error(at + ("ply_contacts", j, "master"),
                               f"the master '{c['master']}' is a ply of the laminate itself "
                               "(neighbour plies touch through 'contact')")
            for k in range(n):
                data["contacts"].append({**c, "slave": names[k]})
                _alias_marks(ld, at + ("ply_contacts", j),
                             ("contacts", len(data["contacts"]) - 1), {})


def _alias_marks(ld, src: tuple, dst: tuple, mapping: dict) -> None:
    """Give the generated key path dst (and the sub-paths in mapping: dst sub-path -> src
    sub-path) the marks of src, so that errors on them point into the source."""
    marks = ld.marks
    pairs = [((), ())] + list(mapping.items())
    for d_sub, s_sub in pairs:
        s_full, d_full = src + s_sub, dst + d_sub
        n = len(s_full)
        for table in (marks.key, marks.value):
            for k, m in [(k, m) for k, m in table.items() if k[:n] == s_full]:
                table.setdefault(d_full + k[n:], m)


def _copy(v):
    if isinstance(v, dict):
        return {k: _copy(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_copy(x) for x in v]
    return v


def _convert(value, schema: dict, path: tuple, ld: _Loader, parent=None):
    """Return value with unit strings converted (and dimensional numbers as floats)."""
    if not isinstance(schema, dict):
        return value
    dim = schema.get("x-dim")
    if dim is not None:
        if value is None or isinstance(value, bool):
            return value
        if "|" in dim:
            p = parent if isinstance(parent, dict) else {}
            dim = _schema.prescribe_dim(p.get("type"), p.get("dof"))
        if isinstance(value, str):
            try:
                if dim == "slowness":
                    out = _convert_slowness(value, ld.units)
                else:
                    out = ld.units.convert(value, dim)
            except UnitError as exc:
                raise ld.error(path, str(exc)) from None
            if dim == "slowness":
                unit = f" {ld.units.time}/{ld.units.length}"
            else:
                unit = "" if dim in ("dimensionless",) else f" {ld.units.name(dim)}"
            for bound in ("exclusiveMinimum", "minimum", "maximum", "exclusiveMaximum"):
                if bound in schema:
                    b = schema[bound]
                    bad = {"exclusiveMinimum": out <= b, "minimum": out < b,
                           "maximum": out > b, "exclusiveMaximum": out >= b}[bound]
                    if bad:
                        raise ld.error(path, _bound_msg(_item_name(path), bound, b,
                                                        f"{_num(out)}{unit} ('{value}')"))
            return out
        if isinstance(value, (int, float)):
            return float(value)
        return value
    if schema.get("type") == "integer" and isinstance(value, float) and value.is_integer():
        return int(value)
    if "oneOf" in schema and "properties" not in schema:
        b = _oneof_branch(schema, value)
        if b is None:
            return value
        if "x-dim" in b:
            return _convert(value, b, path, ld, parent)
        schema = b
    if isinstance(value, dict):
        schemas = _deref_branches(schema, value)
        for k in list(value):
            sub = _child_schema(schemas, k)
            if sub is not None:
                value[k] = _convert(value[k], sub, path + (k,), ld, value)
        return value
    if isinstance(value, list):
        sub = schema.get("items")
        if isinstance(sub, dict):
            for i in range(len(value)):
                value[i] = _convert(value[i], sub, path + (i,), ld, value)
        return value
    return value


def _convert_slowness(text: str, units: UnitSystem) -> float:
    """A time/length (1/velocity) unit string, e.g. "0.5 s/m", in the deck's time/length."""
    from .units import _BARE_NUMBER, _describe_dims, _exponents, get_registry

    example = "e.g. '0.5 s/m' or '2 ms/mm'"
    s = text.strip()
    if _BARE_NUMBER.match(s):
        raise UnitError(f"'{text}' has no units: write {s} without quotes for a value in the "
                        f"deck's units ({units.time}/{units.length}), or add units of "
                        f"time/length ({example})")
    try:
        q = get_registry().Quantity(s)
    except Exception:  # pint raises several kinds
        raise UnitError(f"cannot understand the units of '{text}'; expected units of "
                        f"time/length ({example})") from None
    if not hasattr(q, "dimensionality") or _exponents(q.dimensionality) != (-1, 1, 0):
        what = ("dimensionless" if not hasattr(q, "dimensionality")
                else _describe_dims(q.dimensionality))
        raise UnitError(f"expected units of time/length (1/velocity, {example}), found "
                        f"'{text}' which is {what}")
    si = float(q.to_base_units().magnitude)
    if not math.isfinite(si):
        raise UnitError(f"'{text}' is not a finite value")
    return si / (units.si_factor("time") / units.si_factor("length"))


# ================================================================================ curves

_NUM_RE = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^[-+]?(inf|nan)$", re.I)


def _read_csv(path: Path, ld: _Loader, at: tuple, curve: str):
    """x, y, line numbers of a two-column CSV (optional header line)."""
    text = ld.read_file(path, ld.marks, at, "csv file")
    name = _display(path)
    ld.sources[name] = text
    where = ld.marks.lookup(at, "value")[0]
    given = f" (curve '{curve}', csv given at {where})"
    xs, ys, rows = [], [], []
    header_ok = True
    for lineno, line in enumerate(text.splitlines(), start=1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        fields = [f for f in re.split(r"[,;\s]+", s) if f]
        numeric = [bool(_NUM_RE.match(f)) for f in fields]
        if header_ok and not all(numeric):
            header_ok = False
            continue
        header_ok = False
        if len(fields) != 2 or not all(numeric):
            bad = next((i for i, ok in enumerate(numeric) if not ok), min(len(fields) - 1, 2))
            col = line.find(fields[bad]) + 1 if fields else 1
            what = (f"found {len(fields)} columns" if len(fields) != 2
                    else f"found '{fields[bad]}'")
            raise DeckError(f"expected two numeric columns x, y, {what}{given}", file=name,
                            line=lineno, col=col, keypath=at,
                            excerpt=make_excerpt(text, lineno, col))
        xs.append(float(fields[0]))
        ys.append(float(fields[1]))
        rows.append(lineno)
    if not xs:
        raise ld.error(at, f"csv file '{path}' has no data rows (expected two numeric columns "
                       "x, y)")
    return xs, ys, rows, name, text


def _normalise_curve(c: dict, base: tuple, label: str, ld: _Loader) -> dict:
    """{x: [...], y: [...]} of a validated curve table at keypath base (label names it in
    messages): scales applied, x strictly increasing, values finite."""
    rows = None
    if "x" in c:
        x, y = c["x"], c["y"]
        if len(x) != len(y):
            raise ld.error(base + ("y",), f"x and y must have the same length: x has "
                           f"{len(x)} values, y has {len(y)}", at="key")

        def locate(i, _b=base):
            return _b + ("x", i)
    elif "points" in c:
        x = [p[0] for p in c["points"]]
        y = [p[1] for p in c["points"]]

        def locate(i, _b=base):
            return _b + ("points", i, 0)
    else:
        csv_at = base + ("csv",)
        p = Path(os.path.expanduser(c["csv"]))
        if not p.is_absolute():
            p = ld.base_dir(csv_at) / p
        p = p.resolve()
        if not p.is_file():
            raise ld.error(csv_at, f"csv file not found: '{c['csv']}' (looked for {p})")
        x, y, rows, csv_name, csv_text = _read_csv(p, ld, csv_at, label)

        def locate(i, _b=base):
            return _b + ("csv",)
    xs = float(c.get("x_scale", 1))
    x0 = float(c.get("x_shift", 0))
    ys = float(c.get("scale", 1))
    x = [float(v) * xs + x0 for v in x]
    y = [float(v) * ys for v in y]
    for i, (a, b) in enumerate(zip(x, y, strict=True)):
        if not (math.isfinite(a) and math.isfinite(b)):
            bad = a if not math.isfinite(a) else b
            msg = (f"expected a finite number, found {bad!r} (curve '{label}': point {i} is "
                   f"({_num(a)}, {_num(b)})" + (", after the scales)" if rows is None else ")"))
            if rows:
                raise DeckError(msg, file=csv_name, line=rows[i], col=1,
                                keypath=base + ("csv",),
                                excerpt=make_excerpt(csv_text, rows[i], 1))
            raise ld.error(locate(i), msg)
    for i in range(1, len(x)):
        if not x[i] > x[i - 1]:
            msg = (f"x must be strictly increasing: x[{i}] = {_num(x[i])} is not greater "
                   f"than x[{i - 1}] = {_num(x[i - 1])}")
            if xs != 1:
                msg += f" (after x_scale {_num(xs)})"
            if rows:
                raise DeckError(f"{msg} (curve '{label}')", file=csv_name, line=rows[i],
                                col=1, keypath=base + ("csv",),
                                excerpt=make_excerpt(csv_text, rows[i], 1))
            raise ld.error(locate(i), msg)
    return {"x": x, "y": y}


def _normalise_curves(data: dict, ld: _Loader) -> None:
    for name, c in list(data["curves"].items()):
        data["curves"][name] = _normalise_curve(c, ("curves", name), name, ld)


# Curve references of an afp_ud material (keypaths inside the material) and what they give.
AFP_CURVE_REFS = (("fibre", "curve"), ("transverse", "curve"), ("shear", "curve"))


def _normalise_afp_materials(data: dict, ld: _Loader) -> None:
    """afp_ud materials: inline curve references normalised like top-level curves, the
    shear reference table checked, plain numbers as floats."""
    for mname, m in data["materials"].items():
        if m.get("type") != "afp_ud":
            continue
        at = ("materials", mname)
        for sub, key in AFP_CURVE_REFS:
            ref = m[sub].get(key)
            if isinstance(ref, dict):
                kp = at + (sub, key)
                m[sub][key] = _normalise_curve(ref, kp, _keypath_str(kp), ld)
        sh = m["shear"]
        rt = sh.get("reference_table")
        if rt is not None:
            rat = at + ("shear", "reference_table")
            c, g = rt["cos_phi"], rt["G_cos_phi"]
            if len(c) != len(g):
                raise ld.error(rat + ("G_cos_phi",), f"cos_phi and G_cos_phi must have the "
                               f"same length: cos_phi has {len(c)} values, G_cos_phi has "
                               f"{len(g)}", at="key")
            c = [float(v) for v in c]
            for i in range(1, len(c)):
                if not c[i] > c[i - 1]:
                    raise ld.error(rat + ("cos_phi", i), f"cos_phi must be strictly "
                                   f"increasing: cos_phi[{i}] = {_num(c[i])} is not greater "
                                   f"than cos_phi[{i - 1}] = {_num(c[i - 1])}")
            rt["cos_phi"] = c
            rt["G_cos_phi"] = [float(v) for v in g]
        visc = sh["viscosity"]
        for k in ("K", "n"):
            if isinstance(visc.get(k), (int, float)) and not isinstance(visc[k], bool):
                visc[k] = float(visc[k])


# ================================================================================ checks

def _resolve_paths(data: dict, ld: _Loader) -> None:
    for pname, part in data["parts"].items():
        if "rigid" in part:
            f = part["rigid"]["surface"].get("file")
            at = ("parts", pname, "rigid", "surface", "file", "path")
        else:
            f = part["mesh"].get("file")
            at = ("parts", pname, "mesh", "file", "path")
        if f is None:
            continue
        p = Path(os.path.expanduser(f["path"]))
        if not p.is_absolute():
            p = ld.base_dir(at) / p
        p = p.resolve()
        if not p.is_file():
            raise ld.error(at, f"mesh file not found: '{f['path']}' (looked for {p})")
        f["path"] = str(p)
    exp_csv = ((data.get("test") or {}).get("experiment") or {}).get("csv")
    if exp_csv:
        at = ("test", "experiment", "csv", "path")
        p = Path(os.path.expanduser(exp_csv["path"]))
        p = (p if p.is_absolute() else ld.base_dir(at) / p).resolve()
        if not p.is_file():
            raise ld.error(at, f"experiment file not found: '{exp_csv['path']}' (looked for {p})")
        exp_csv["path"] = str(p)


def _require_name(ld: _Loader, table: dict, name, at: tuple, what: str, section: str) -> None:
    if name in table:
        return
    if table:
        have = f"defined {section}: {', '.join(map(str, table))}"
    else:
        have = f"no {section} are defined"
    raise ld.error(at, f"{what} '{name}' is not defined{_did_you_mean(name, list(table))}; "
                   f"{have}")


def _require_set(ld: _Loader, sets: dict, name, at: tuple, kind: str, use: str) -> None:
    _require_name(ld, sets, name, at, "set", "sets")
    have = sets[name]["kind"]
    if have != kind:
        need = "a node set (kind: nodes)" if kind == "nodes" else "an element set (kind: elements)"
        raise ld.error(at, f"set '{name}' is {'a node' if have == 'nodes' else 'an element'} "
                       f"set, but {use} needs {need}")


def _check(data: dict, ld: _Loader) -> None:
    curves, materials, parts, sets = (data["curves"], data["materials"], data["parts"],
                                      data["sets"])

    def curve_ref(obj: dict, at: tuple):
        if obj.get("curve") is not None:
            _require_name(ld, curves, obj["curve"], at + ("curve",), "curve", "curves")

    for mname, m in materials.items():
        if m.get("type") == "afp_ud":
            for sub, key in AFP_CURVE_REFS:
                if isinstance(m[sub].get(key), str):
                    _require_name(ld, curves, m[sub][key], ("materials", mname, sub, key),
                                  "curve", "curves")

    rigid = {n for n, p in parts.items() if "rigid" in p}
    deformable = [n for n in parts if n not in rigid]
    if not parts:
        raise ld.error(("parts",), "parts needs at least one part (a deformable part with mesh "
                       "and section, or a laminate under laminates)", at="key")
    if not deformable:
        raise ld.error(("parts",), "parts needs at least one deformable part (with mesh and "
                       f"section, or a laminate), found only rigid parts: {', '.join(parts)}",
                       at="key")

    def require_part(name, at: tuple, want: str, use: str):
        """want: 'deformable' or 'rigid'; use: what needs it (for the message)."""
        _require_name(ld, parts, name, at, "part", "parts")
        have = "rigid" if name in rigid else "deformable"
        if have != want:
            pool = sorted(rigid) if want == "rigid" else deformable
            hint = (f"{want} parts: {', '.join(pool)}" if pool else f"no {want} parts are "
                    "defined")
            raise ld.error(at, f"'{name}' is a {have} part; {use} must be a {want} part "
                           f"({hint})")

    for pname in sorted(rigid, key=list(parts).index):
        _check_rigid(ld, parts[pname]["rigid"], ("parts", pname, "rigid"), curves)

    for pname, part in parts.items():
        if pname in rigid:
            continue
        at = ("parts", pname)
        _require_name(ld, materials, part["section"]["material"],
                      at + ("section", "material"), "material", "materials")
        for k, box in enumerate(part["mesh"].get("remove") or []):
            for i in range(3):
                if box["min"][i] > box["max"][i]:
                    raise ld.error(at + ("mesh", "remove", k, "max", i),
                                   f"box max[{i}] = {_num(box['max'][i])} is below min[{i}] = "
                                   f"{_num(box['min'][i])}")
        if part.get("damping") is not None:
            curve_ref(part["damping"], at + ("damping",))

    for sname, s in sets.items():
        at = ("sets", sname)
        sel = s["select"]
        if s.get("part") is not None:
            require_part(s["part"], at + ("part",), "deformable", "the part of a set")
        for key in ("edge", "ids"):
            if key in sel and s.get("part") is None:
                raise ld.error(at + ("select", key), f"the '{key}' selector needs a 'part' in set "
                               f"'{sname}' ({'edges' if key == 'edge' else 'ids'} belong to one "
                               "part)", at="key")
        if "edge" in sel and "plate" not in parts[s["part"]]["mesh"]:
            raise ld.error(at + ("select", "edge"), f"the 'edge' selector needs a part with a "
                           f"generated plate mesh, but part '{s['part']}' has a "
                           f"{'sphere' if 'sphere' in parts[s['part']]['mesh'] else 'file'} mesh "
                           "(use box, plane or ids)", at="key")
        if "box" in sel:
            lo, hi = sel["box"]["min"], sel["box"]["max"]
            for i in range(3):
                if lo[i] > hi[i]:
                    raise ld.error(at + ("select", "box", "max", i),
                                   f"box max[{i}] = {_num(hi[i])} is below min[{i}] = "
                                   f"{_num(lo[i])}")
        if "plane" in sel:
            n = sel["plane"]["normal"]
            if not any(v != 0 for v in n):
                raise ld.error(at + ("select", "plane", "normal"),
                               "the plane normal must not be zero")

    for i, bc in enumerate(data["boundary"]):
        at = ("boundary", i)
        _require_set(ld, sets, bc["set"], at + ("set",), "nodes", "a boundary condition")
        if "prescribe" in bc:
            curve_ref(bc["prescribe"], at + ("prescribe",))
        if "tie" in bc:
            require_part(bc["tie"]["tool"], at + ("tie", "tool"), "rigid", "a tie")
            if parts[bc["tie"]["tool"]]["rigid"].get("free"):
                raise ld.error(at + ("tie", "tool"), f"'{bc['tie']['tool']}' has free axes; a "
                               "tie follows a tool with prescribed motion only")

    loads = data["loads"]
    if loads.get("gravity") is not None:
        curve_ref(loads["gravity"], ("loads", "gravity"))
    for i, p in enumerate(loads["pressure"]):
        at = ("loads", "pressure", i)
        _require_set(ld, sets, p["set"], at + ("set",), "elements", "a pressure load")
        curve_ref(p, at)
    for i, p in enumerate(loads["point"]):
        at = ("loads", "point", i)
        _require_set(ld, sets, p["set"], at + ("set",), "nodes", "a point load")
        curve_ref(p, at)
    for i, d in enumerate(loads["damping"]):
        at = ("loads", "damping", i)
        curve_ref(d, at)
        for j, pn in enumerate(d.get("parts") or ()):
            require_part(pn, at + ("parts", j), "deformable", "a damped part")

    for cname, cell in (data.get("fluid_cells") or {}).items():
        at = ("fluid_cells", cname)
        for j, face in enumerate(cell["boundary"]):
            if "part" in face:
                _require_name(ld, parts, face["part"], at + ("boundary", j, "part"), "part",
                              "parts")
            else:
                _require_set(ld, sets, face["set"], at + ("boundary", j, "set"), "elements",
                             "a fluid cell boundary")
        if cell.get("pressure") is not None:
            curve_ref(cell["pressure"], at + ("pressure",))
        gas = cell.get("gas") or {}
        if gas.get("inflow") is not None:
            curve_ref(gas["inflow"], at + ("gas", "inflow"))
        if not any("part" in f and f["part"] not in rigid or "set" in f
                   for f in cell["boundary"]):
            raise ld.error(at + ("boundary",), f"fluid cell '{cname}' has no deformable "
                           "boundary (give at least one deformable part or element set)")

    pairs: dict = {}
    for i, c in enumerate(data["contacts"]):
        at = ("contacts", i)
        require_part(c["slave"], at + ("slave",), "deformable", "slave")
        _require_name(ld, parts, c["master"], at + ("master",), "part", "parts")
        fr = c.get("friction")
        if isinstance(fr, dict):
            for key_ in ("velocity_curve", "pressure_curve", "hersey_curve"):
                if fr.get(key_) is not None:
                    _require_name(ld, curves, fr[key_], at + ("friction", key_), "curve",
                                  "curves")
            if fr.get("hersey_curve") is not None and fr.get("viscosity") is None:
                raise ld.error(at + ("friction", "hersey_curve"), "a Hersey-number curve needs "
                               "'viscosity' (H = viscosity x slip speed / pressure)")
        if c.get("tack") is not None and c["master"] in rigid:
            raise ld.error(at + ("tack",), "tack acts between two deformable parts; "
                           f"'{c['master']}' is rigid")
        if c.get("tack_shear") is not None and c.get("tack") is None:
            raise ld.error(at + ("tack_shear",), "tack_shear is the shear strength of a tack "
                           "bond: give 'tack' too (the bond's normal strength)")
        if c.get("normal") == "smooth_max" and c["master"] in rigid:
            raise ld.error(at + ("normal",), "normal: smooth_max is for ply contact (a "
                           f"deformable master); '{c['master']}' is rigid")
        # the passes (slave nodes, master surface) of the pair: a two-way deformable pair
        # makes both; a pass may be given only once
        passes = [(c["slave"], c["master"])]
        if c["master"] not in rigid and c.get("two_way", True):
            passes.append((c["master"], c["slave"]))
        for key in passes:
            if key in pairs:
                raise ld.error(at + ("master",), f"contact of slave '{c['slave']}' with "
                               f"master '{c['master']}' is given twice (contacts[{pairs[key]}] "
                               f"and contacts[{i}])")
        for key in passes:
            pairs[key] = i

    test = data.get("test")
    if test:
        for key in ("set", "clamp", "tip"):
            if test.get(key) is not None:
                _require_set(ld, sets, test[key], ("test", key), "nodes", f"test.{key}")
        need = {"friction": ["contact", "set"], "tensile": ["set", "length", "width", "thickness"],
                "bending": ["clamp", "tip", "length"],
                "picture_frame": ["tool", "length"]}[test["type"]]
        if test.get("tool") is not None:
            require_part(test["tool"], ("test", "tool"), "rigid", "test.tool")
        for key in need:
            if test.get(key) is None:
                raise ld.error(("test",), f"a {test['type']} test needs '{key}' (needed: "
                               f"{', '.join(need)})", at="key")
    for ply, ref in (data["output"]["frames"].get("tow_rotation") or {}).items():
        at = ("output", "frames", "tow_rotation", ply)
        require_part(ply, at, "deformable", "a tow_rotation ply")
        require_part(ref, at, "deformable", "a tow_rotation reference")
        if ref == ply:
            raise ld.error(at, f"ply '{ply}' cannot be its own tow_rotation reference")
    hist = data["output"]["histories"]
    for kind in ("nodes", "elements"):
        for i, h in enumerate(hist[kind]):
            _require_set(ld, sets, h["set"], ("output", "histories", kind, i, "set"), kind,
                         f"an output.histories.{kind} entry")
    _check_feature_pairs(data, ld)


def _check_feature_pairs(data: dict, ld: _Loader) -> None:
    """Options that the deck combines but the solver does not: tows on a material that is no
    AFP ply, selective mass scaling with ties or fluid cells (a tie sets its nodes' velocities
    after the solve, so their neighbours would feel its acceleration only through the lumped
    mass; a gas stiffens the shells against the step that the added mass buys; neither is
    derived for the coupled mass)."""
    for pname, part in data["parts"].items():
        sec = part.get("section") or {}
        if sec.get("tows") and data["materials"][sec["material"]]["type"] != "afp_ud":
            raise ld.error(("parts", pname, "section", "tows"), f"tows need an afp_ud "
                           f"material; {sec['material']!r} is not one")
    if data["control"].get("selective_mass_scaling"):
        kp = ("control", "selective_mass_scaling")
        if any("tie" in b for b in data.get("boundary") or []):
            raise ld.error(kp, "selective mass scaling does not work with ties (boundary "
                           "ties): remove one or the other", at="key")
        if data.get("fluid_cells"):
            raise ld.error(kp, "selective mass scaling does not work with fluid cells: "
                           "remove one or the other", at="key")


def _friction_mapping(f) -> dict:
    """{along, across, static_ratio, decay} of a validated (converted) friction value."""
    if not isinstance(f, dict):
        f = {"along": f}
    along = float(f["along"])
    across = f.get("across")
    out = {"along": along, "across": along if across is None else float(across),
           "static_ratio": float(f.get("static_ratio", 1)), "decay": float(f.get("decay", 0))}
    for k in ("velocity_curve", "pressure_curve", "hersey_curve", "viscosity"):
        if f.get(k) is not None:
            out[k] = f[k]
    return out


def _check_rigid(ld: _Loader, r: dict, at: tuple, curves: dict) -> None:
    """Motion curves, free axes and the geometry checks of a rigid part's surface."""
    for ax, m in r["motion"].items():
        if m is not None:
            _require_name(ld, curves, m["curve"], at + ("motion", ax, "curve"), "curve",
                          "curves")
    for i, ax in enumerate(r.get("free") or []):
        if r["motion"].get(ax) is not None:
            raise ld.error(at + ("free", i), f"{ax} is prescribed in motion and cannot be free too")
        if r.get("mass") is None:
            raise ld.error(at + ("free", i), "a tool with free axes needs a 'mass'")
    for i, fi in enumerate(r.get("force") or [0, 0, 0]):
        if fi != 0.0 and ("ux", "uy", "uz")[i] not in (r.get("free") or []):
            raise ld.error(at + ("force", i), f"a force acts on free axes, and "
                           f"{('ux', 'uy', 'uz')[i]} is not free (add it to 'free' or give 0)")
    for ax, c in (r.get("carrier") or {}).items():
        if c is None:
            continue
        if ax not in (r.get("free") or []):
            raise ld.error(at + ("carrier", ax), f"a carrier moves a free axis, and {ax} is not "
                           f"free (add it to 'free')", at="key")
        _require_name(ld, curves, c["curve"], at + ("carrier", ax, "curve"), "curve", "curves")
    damp = r.get("damping")
    if damp is not None:
        if not r.get("free"):
            raise ld.error(at + ("damping",), "tool damping acts on free axes, and this tool "
                           "has none (give 'free', e.g. [uz])", at="key")
        if damp.get("curve") is not None:
            _require_name(ld, curves, damp["curve"], at + ("damping", "curve"), "curve",
                          "curves")
    crop = r.get("crop")
    if crop is not None:
        for i in range(3):
            if not crop["min"][i] < crop["max"][i]:
                raise ld.error(at + ("crop", "max", i), f"crop max {'xyz'[i]} = "
                               f"{_num(crop['max'][i])} must exceed min {'xyz'[i]} = "
                               f"{_num(crop['min'][i])}")
    surf = r["surface"]
    sat = at + ("surface",)
    if "die" in surf:
        d = surf["die"]
        need = 2 * (d["cavity_radius"] + d["die_radius"])
        if not d["outer_size"] > need:
            raise ld.error(sat + ("die", "outer_size"), f"die outer_size = {_num(d['outer_size'])}"
                           f" must exceed 2 (cavity_radius + die_radius) = {_num(need)}")
    if "annular_blankholder" in surf:
        b = surf["annular_blankholder"]
        if not b["inner_radius"] < 0.5 * b["outer_size"]:
            raise ld.error(sat + ("annular_blankholder", "inner_radius"), f"inner_radius = "
                           f"{_num(b['inner_radius'])} must be below outer_size / 2 = "
                           f"{_num(0.5 * b['outer_size'])}")
    if "double_sine_blankholder" in surf:
        b = surf["double_sine_blankholder"]
        size = b["size"]
        if isinstance(size, list) and abs(size[0] - size[1]) > 1e-12 * max(size):
            raise ld.error(sat + ("double_sine_blankholder", "size"), "the double sine "
                           "blankholder needs a square size (one length or [l, l]), found "
                           f"[{_num(size[0])}, {_num(size[1])}]")
        half = 0.5 * (size[0] if isinstance(size, list) else size)
        ri = b["inner_radius"]
        if ri is not None and not ri < half:
            raise ld.error(sat + ("double_sine_blankholder", "inner_radius"), f"inner_radius "
                           f"= {_num(ri)} must be below size / 2 = {_num(half)}")


def _memory_gib(value, ld: _Loader, at: tuple) -> float:
    """A validated memory size (a number of GiB, or a string '16 GiB', '500 MB') in GiB."""
    if isinstance(value, str):
        m = re.match(_schema.MEMORY_PATTERN, value)
        gib = float(m.group(1) + (m.group(2) or "")) * _schema.MEMORY_UNITS[m.group(3)] / 2 ** 30
    else:
        gib = float(value)
    if not (math.isfinite(gib) and gib > 0):
        raise ld.error(at, f"expected a memory size > 0, found {value!r}")
    return gib


def _complete(data: dict, ld: _Loader) -> None:
    """Defaults that depend on other values (after unit conversion)."""
    stem = ld.path.stem
    if "title" not in data:
        data["title"] = ""
    for m in data["materials"].values():
        if m["type"] == "orthotropic":
            m.setdefault("G13", m["G12"])
            m.setdefault("G23", m["G12"])
    end = data["control"]["end_time"]
    mem = data["control"].get("max_memory")
    if mem is not None:
        data["control"]["max_memory"] = _memory_gib(mem, ld, ("control", "max_memory"))
    out = data["output"]
    out.setdefault("dir", f"results/{stem}")
    out.setdefault("name", stem)
    out["histories"].setdefault("every", end / 200)
    out["frames"].setdefault("every", end / 20)
    out["restart"].setdefault("every", out["frames"]["every"] or end / 20)
    for kind, fields in (("nodes", _schema.NODE_DEFAULT_FIELDS),
                         ("elements", _schema.ELEMENT_FIELDS)):
        for h in out["histories"][kind]:
            h.setdefault("fields", list(fields))
    for d in data["loads"]["damping"]:
        if d.get("parts") is None:
            d["parts"] = [n for n, p in data["parts"].items() if "rigid" not in p]
    for part in data["parts"].values():
        if "rigid" in part:
            for surf in part["rigid"]["surface"].values():
                if isinstance(surf, dict) and "size" in surf and not isinstance(surf["size"],
                                                                                  list):
                    surf["size"] = [surf["size"], surf["size"]]
    if data.get("contacts"):
        data["control"].setdefault("contact", {"margin": None, "depth": None})
        for c in data["contacts"]:
            c["friction"] = _friction_mapping(c["friction"])
    # keep the documented section order
    order = ["afpform", "title", "units", *SECTIONS, "test"]
    for k in order:
        if k in data:
            data[k] = data.pop(k)


# ================================================================================ entry point

def load_deck(path: str | Path, overrides: Sequence[str] = ()) -> Deck:
    """Load, include, override, validate, convert, complete and check a deck file."""
    given = Path(os.path.expanduser(str(path)))
    try:
        p = given.resolve(strict=True)
    except (FileNotFoundError, RuntimeError, OSError):
        raise DeckError(f"deck file not found: {path}", file=str(path)) from None
    if not p.is_file():
        raise DeckError(f"not a deck file: {path}", file=str(path))
    if isinstance(overrides, str):
        overrides = [overrides]
    ld = _Loader(p)
    data, ld.marks = ld.load_file(p, (), None, ())
    for o in overrides:
        ld.apply_override(data, o)
    for s in ("units", "curves", "materials", "sets", "boundary", "loads", "contacts", "output"):
        if s in data and data[s] is None:   # "sets:" with every entry commented out
            del data[s]
    _check_finite(data, ld)
    _validate(data, ld)
    sch = _schema.deck_schema()
    _fill_defaults(data, sch, ())
    units = data.get("units") or dict(DEFAULT_UNITS)
    ld.units = UnitSystem(units["length"], units["time"], units["mass"])
    _convert(data, sch, (), ld)
    _check_finite(data, ld, " (after unit conversion)")
    for s in SECTIONS:  # schema fills most; make sure every section is there
        data.setdefault(s, [] if s in ("boundary", "contacts") else {})
    _expand_laminates(data, ld)
    _complete(data, ld)
    _normalise_curves(data, ld)
    _normalise_afp_materials(data, ld)
    _resolve_paths(data, ld)
    _check(data, ld)
    return Deck(p, data, ld.units.names(), ld.sources[ld.display], ld.marks, ld.sources,
                ld.included_from)
