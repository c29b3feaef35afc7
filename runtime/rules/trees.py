"""Rules over a statement tree (runtime/text.py `Statements`: `key values`, nested sections
in `body`): what each section may hold, unique names, statements of a fixed form and the
forms of attribute values. What a language allows is the grammar's data (its `Contents`
table, its value forms); these rules know only the tree's shape. A statement is located by
its pointer: the text engine's locator answers "statements/3/body/0" with its first token,
".../values" + k with its k-th value."""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass

from modelgram.runtime.catalogue import Code, Severity
from modelgram.runtime.rules.base import capped, code_table

E, W = Severity.ERROR, Severity.WARNING


def statement_tree(items, where: str):
    """(pointer, statement, key of the enclosing section or "" for the file) of every
    statement, in file order, without recursion."""
    stack = [(where, items, "")]
    pending: list = []
    while stack or pending:
        if pending:
            path, node, parent = pending.pop()
            yield path, node, parent
            body = node.get("body")
            if isinstance(body, list):
                pending.extend((f"{path}/body/{i}", c, node.get("key", ""))
                               for i, c in reversed(list(enumerate(body))))
            continue
        prefix, nodes, parent = stack.pop()
        pending.extend((f"{prefix}/{i}", c, parent) for i, c in reversed(list(enumerate(nodes))))


def located(locate, path: str, part: str | None = None, k: int = 0):
    """Where the statement at `path` is (its value `k` of `part`, when given)."""
    return locate("", None, path[1:] + (f"/{part}" if part else ""), k)


def section_name(spec, node) -> str | None:
    """A section's name: its first value, unquoted."""
    values = node.get("values") or ()
    return spec.grammar.lexer.unquote(values[0]) if values else None


def _at(location) -> str:
    if isinstance(location, tuple):
        return f"line {location[0]}, column {location[1]}"
    return "" if location is None else f"byte {location}"


def _hint(word: str, known) -> str:
    close = difflib.get_close_matches(word, sorted(known), n=1, cutoff=0.75)
    return f" (did you mean {close[0]!r}?)" if close else ""


@dataclass(frozen=True)
class Contents:
    """What a section of a statement tree may hold: attribute keys and the keys of nested
    sections. An `open` section (an extension point) is not checked inside."""

    attributes: frozenset = frozenset()
    sections: frozenset = frozenset()
    open: bool = False


@dataclass(frozen=True)
class Vocabulary:
    """Every attribute is one its section knows, and every section one its parent may hold
    (`sections`: section key -> Contents, "" for the file; `anywhere`: keys valid in every
    section)."""

    tree: str
    sections: dict               # section key -> Contents
    code: str
    section_code: str
    anywhere: frozenset = frozenset()
    doc: str = ""
    section_doc: str = ""

    def codes(self):
        return [Code(self.code, W, "{section} has no attribute {key!r}{hint}", "VOCABULARY",
                     self.doc or "An attribute its section does not know."),
                Code(self.section_code, W, "{key!r} is not a section {section} can hold{hint}",
                     "VOCABULARY", self.section_doc or "A nested section its parent cannot hold.")]

    def findings(self, context):
        codes = code_table(self)
        locate = context.locate
        found = []
        unchecked: set = set()        # pointers of sections nobody knows: not looked into
        for path, node, parent in statement_tree(context.doc.data.get(self.tree, []),
                                                 f"/{self.tree}"):
            owner = path.rsplit("/body/", 1)[0] if "/body/" in path else None
            if owner in unchecked:
                unchecked.add(path)
                continue
            known = self.sections.get(parent)
            if known is None or known.open:
                unchecked.add(path)
                continue
            key = node.get("key", "")
            where = f"{parent}" if parent else "the file"
            if "body" in node:
                if key not in known.sections:
                    hint = (" (it is an attribute: it takes no { } body)" if key in known.attributes
                            else _hint(key, known.sections))
                    found.append(codes[self.section_code](key=key, section=where, hint=hint,
                                                          path=path, offset=located(locate, path)))
                if key not in self.sections:
                    unchecked.add(path)
            elif key not in known.attributes and key not in self.anywhere:
                hint = (" (it is a section: it needs a { } body)" if key in known.sections
                        else _hint(key, known.attributes))
                found.append(codes[self.code](key=key, section=where, hint=hint, path=path,
                                              offset=located(locate, path)))
        return capped(found, context.budget)


@dataclass(frozen=True)
class UniqueName:
    """Top-level sections of one namespace (a tuple of keys) have distinct names (their
    first value). Flagged sections (`abstract`) form namespaces of their own."""

    tree: str
    namespaces: tuple
    code: str
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{key} {name!r} is defined again (first at {first})",
                     "UNIQUE_ID", self.doc or "Two sections of one namespace share a name.")]

    def findings(self, context):
        code = self.codes()[0]
        locate = context.locate
        space = {k: i for i, keys in enumerate(self.namespaces) for k in keys}
        first: dict = {}
        found = []
        for i, node in enumerate(context.doc.data.get(self.tree, [])):
            key = node.get("key")
            if "body" not in node or key not in space or not node.get("values"):
                continue
            name = section_name(context.spec, node)
            ident = (space[key], tuple(node.get("modifiers", ())), name)
            path = f"/{self.tree}/{i}"
            if ident in first:
                found.append(code(key=key, name=name,
                                  first=_at(located(locate, first[ident], "values")),
                                  path=f"{path}/values/0", offset=located(locate, path, "values")))
            else:
                first[ident] = path
        return capped(found, context.budget)


NUMBER, UINT = "a number", "a whole number"      # slots of ValueForms besides word sets
_NUMBER_TOKEN = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def _slot_takes(slot, value: str) -> bool:
    if slot == NUMBER:
        return _NUMBER_TOKEN.fullmatch(value) is not None
    if slot == UINT:
        return value.isdigit()
    return value.lower() in slot


def is_variable(value: str, marker: str) -> bool:
    """A value that names a variable (it starts with the language's `marker`, e.g. "$")."""
    return bool(marker) and value.startswith(marker)


@dataclass(frozen=True)
class ValueForms:
    """The values of an attribute read one of its forms (`forms`: (section key, attribute key)
    -> (usage, alternatives), an alternative a tuple of slots: a set of words, NUMBER or
    UINT). A statement with a variable among its values (one starting with `variable`) is not
    checked: its value is known only once substituted."""

    tree: str
    forms: dict
    code: str
    variable: str = ""
    doc: str = ""

    def codes(self):
        return [Code(self.code, W, "{key} {problem}: it reads {usage!r}", "VALUES",
                     self.doc or "An attribute whose values are none of its forms.")]

    def findings(self, context):
        code = self.codes()[0]
        locate = context.locate
        found = []
        for path, node, parent in statement_tree(context.doc.data.get(self.tree, []),
                                                 f"/{self.tree}"):
            form = self.forms.get((parent, node.get("key")))
            values = list(node.get("values") or ())
            if form is None or "body" in node or any(is_variable(v, self.variable)
                                                     for v in values):
                continue
            usage, alternatives = form
            fitting = [a for a in alternatives if len(a) == len(values)]
            if any(all(_slot_takes(s, v) for s, v in zip(a, values)) for a in fitting):
                continue
            k = 0
            if not fitting:
                counts = sorted({len(a) for a in alternatives})
                problem = f"has {len(values)} value(s), not {' or '.join(map(str, counts))}"
            else:              # the first value no alternative of this length takes
                k = next((j for j in range(len(values))
                          if not any(_slot_takes(a[j], values[j]) for a in fitting)), 0)
                wanted = sorted({w for a in fitting for w in
                                 ([a[k]] if isinstance(a[k], str) else sorted(a[k]))})
                problem = f"value {k + 1} is {values[k]!r}, not {', '.join(wanted)}"
            found.append(code(key=node.get("key"), problem=problem, usage=usage, path=path,
                              offset=located(locate, path, "values", k) if fitting
                              else located(locate, path)))     # a count: at the statement
        return capped(found, context.budget)


@dataclass(frozen=True)
class Form:
    """Each `key` statement reads exactly `form`: per value a literal word, the `variable`
    marker for a variable, or None for any value (`import <name> from <file>`,
    `set $var <value>`)."""

    tree: str
    key: str
    form: tuple
    usage: str
    code: str
    variable: str = ""
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{key} must read {usage!r}: {problem}", "STRUCTURE",
                     self.doc or "A statement of a fixed form that does not have it.")]

    def findings(self, context):
        code = self.codes()[0]
        found = []
        for path, node, _ in statement_tree(context.doc.data.get(self.tree, []), f"/{self.tree}"):
            if node.get("key") != self.key:
                continue
            values = node.get("values") or ()
            problem = None
            if "body" in node:
                problem = "it takes no { } body"
            elif len(values) != len(self.form):
                problem = f"it has {len(values)} value(s), not {len(self.form)}"
            else:
                for v, want in zip(values, self.form):
                    wants_variable = bool(self.variable) and want == self.variable
                    if wants_variable and not (len(v) > len(want) and v.startswith(want)):
                        problem = f"{v!r} is not a {self.variable}variable"
                    elif not wants_variable and want is not None and v != want:
                        problem = f"{v!r} where {want!r} belongs"
                    if problem:
                        break
            if problem:
                found.append(code(key=self.key, usage=self.usage, problem=problem, path=path,
                                  offset=located(context.locate, path)))
        return capped(found, context.budget)
