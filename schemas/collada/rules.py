"""COLLADA's semantic checks, beyond the official XSD: ids a URI can name without escaping,
sids unique among siblings, the files a document names, accessors within their arrays,
primitives' index lists consistent with their count, inputs and vcount, indices within their
sources, finite numbers. Ids, `#id` URIs and sid paths are the engine's References rule.

Sources: COLLADA 1.4.1 specification (chapter 5 "Core elements": accessor, the primitives'
`p` / `vcount` / `ph`, `input` offsets; "Address Syntax"); Khronos' DAEValidator
(opencollada-tools 0.1.0~20180719: `--check-links --check-unique-ids --check-unique-sids`),
whose messages the link, id and sid checks reproduce (tests/test_collada_rules.py pins each
of its corpus reports to one of ours at the same line). Facts and decisions:
spec_notes/collada.md.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from urllib.parse import unquote, urlsplit

import numpy as np

from modelgram.runtime import companions
from modelgram.runtime.catalogue import Code, Severity
from modelgram.runtime.companions import Refused
from modelgram.runtime.rules.base import capped
from modelgram.runtime.rules.links import refusal
from modelgram.runtime.xml import child as first, children as items

E, W = Severity.ERROR, Severity.WARNING

# characters DAEValidator says an id must not hold unescaped ("contains non-escaped
# characters"): found by probing it, every printable ASCII character one by one
UNESCAPED = frozenset(' #$%&/:;<=>?@[\\]^`{|}~\t\n\r')
PRIMITIVES = ("triangles", "lines", "polylist", "polygons", "tristrips", "trifans", "linestrips")
ARRAYS = ("float_array", "int_array", "bool_array", "Name_array", "IDREF_array",
          "token_array", "SIDREF_array")


# ---------------------------------------------------------------------------------------------
# walking the data

# index lists: no id, sid or URI of their own (the XSD gives them none), and a polygons'
# <p>s can number a million; the rules read them through their primitive
LISTS = frozenset({"p", "ph", "h", "vcount", "v"})


def elements(data: dict):
    """(pointer, tag, element) of every element but the index lists (LISTS), in document
    order; an explicit stack."""
    pending = [("", "COLLADA", data)]
    while pending:
        ptr, tag, d = pending.pop()
        yield ptr, tag, d
        kids = [(f"{ptr}/{k}/{i}", k, item) for k, v in d.items()
                if isinstance(v, list) and k not in LISTS and not k.startswith(("@", "#"))
                for i, item in enumerate(v) if isinstance(item, dict)]
        pending.extend(reversed(kids))


def integer(d: dict | None, attr: str, default=None):
    try:
        return int(str(d.get(f"@{attr}")).strip()) if d and f"@{attr}" in d else default
    except ValueError:
        return None


def fragment(uri) -> str | None:
    """The id a same-document URI names (#id, unescaped), else None."""
    if not isinstance(uri, str) or not uri.startswith("#"):
        return None
    return unquote(uri[1:])


def ids_of(data: dict) -> dict:
    """id -> (pointer, element) of the first element declaring it."""
    out = {}
    for ptr, _, d in elements(data):
        if isinstance(d.get("@id"), str):
            out.setdefault(d["@id"], (ptr, d))
    return out


def _at(context, ptr: str):
    try:
        return context.locate.element(ptr)
    except Exception:       # noqa: BLE001 - a location is a courtesy, never a crash
        return None, None


# ---------------------------------------------------------------------------------------------
# ids, sids and files (DAEValidator's checks)

@dataclass(frozen=True)
class IdsEscaped:
    """An id that a URI fragment cannot spell as it is: it holds characters DAEValidator
    says must be escaped (a blank, #, %, /, :, &, <, ...)."""

    code: str

    def codes(self):
        return [Code(self.code, W, "id {value!r} holds {chars}: a URI naming it must "
                     "escape them", "LINKS",
                     "An id holding characters a URI fragment must percent-escape (a blank, "
                     "#, %, /, :, ?, &, <, >, ...): `url=\"#My Node\"` is no URI, "
                     "`#My%20Node` is. DAEValidator reports such ids (\"contains non-escaped "
                     "characters\"); xs:ID forbids the blank too (COLLADA_SCHEMA).")]

    def findings(self, context):
        c = self.codes()[0]
        out = []
        for ptr, _, d in elements(context.doc.data):
            value = d.get("@id")
            if isinstance(value, str) and not UNESCAPED.isdisjoint(value):
                chars = "".join(sorted(set(value) & UNESCAPED))
                line, column = _at(context, ptr)
                out.append(c(value=value, chars=repr(chars), path=f"{ptr}/@id", line=line,
                             column=column))
        return capped(out, context.budget)


@dataclass(frozen=True)
class SidsUnique:
    """Children of one element have different sids (DAEValidator's scope: the parent)."""

    code: str

    def codes(self):
        return [Code(self.code, E, "sid {value!r} is declared again among the children of "
                     "{parent} (first at line {first})", "LINKS",
                     "Two children of one element share a sid: a sid path (a channel's "
                     "target, say) naming it is ambiguous. DAEValidator --check-unique-sids "
                     "reports them.")]

    def findings(self, context):
        c = self.codes()[0]
        out = []
        for ptr, tag, d in elements(context.doc.data):
            seen = {}
            for k, v in d.items():
                if not isinstance(v, list) or k.startswith(("@", "#")):
                    continue
                for i, kid in enumerate(v):
                    sid = kid.get("@sid") if isinstance(kid, dict) else None
                    if not isinstance(sid, str):
                        continue
                    here = f"{ptr}/{k}/{i}"
                    if sid in seen:
                        line, column = _at(context, here)
                        out.append(c(value=sid, parent=tag, first=_at(context, seen[sid])[0],
                                     path=f"{here}/@sid", line=line, column=column))
                    else:
                        seen[sid] = here
        return capped(out, context.budget)


@dataclass(frozen=True)
class FilesBeside:
    """Every file a URI names (an image's init_from, a URI with a path before its #) is
    there, relative to the document (checked for a document read from disk; the model's
    folder tree only, as every companion: LINK_OUTSIDE otherwise)."""

    code: str
    attributes: tuple[str, ...]          # "element@attribute" / "*@attribute" holding URIs
    texts: tuple[str, ...]               # elements whose text is a URI ("image/init_from")

    def codes(self):
        return [Code(self.code, W, "{holder} names {file!r}: no such file beside {document}",
                     "LINKS",
                     "A file the document names (a texture, another document) is not there, "
                     "relative to the document's folder. Readers skip such textures; "
                     "DAEValidator --check-links reports them (\"Can't resolve\").")]

    def findings(self, context):
        source = context.doc.meta.get("source")
        if not source:
            return [], 0
        c = self.codes()[0]
        out = []
        for ptr, holder, uri in self._uris(context.doc.data):
            name = _file_of(uri)
            if name is None:
                continue
            try:
                companions.check(context.doc, name)
            except Refused as refused:
                line, column = _at(context, ptr.rpartition("/@")[0] if "/@" in ptr else
                                   ptr.rpartition("/#text")[0])
                out.append(refusal(refused, holder, path=ptr, line=line, column=column)
                           or c(holder=holder, file=name, document=Path(source).name,
                                path=ptr, line=line, column=column))
        return capped(out, context.budget)

    def _uris(self, data: dict):
        attrs = [h.partition("@") for h in self.attributes]
        texts = [tuple(h.split("/")) for h in self.texts]
        parents = {}
        for ptr, tag, d in elements(data):
            parents[ptr] = tag
            for element, _, attr in attrs:
                value = d.get(f"@{attr}")
                if (element in ("*", tag)) and isinstance(value, str):
                    yield f"{ptr}/@{attr}", f"{tag}/@{attr}", value
            parent = parents.get(ptr.rsplit("/", 2)[0], "")
            for path in texts:
                if path[-1] == tag and (len(path) == 1 or path[-2] == parent):
                    text = d.get("#text")
                    if isinstance(text, str) and text.strip():
                        yield f"{ptr}/#text", tag, text.strip()


def _file_of(uri: str) -> str | None:
    """The path a URI names (relative, or a file: URL's), None for a same-document
    fragment, another scheme (http:) or no path at all."""
    if uri.startswith("#"):
        return None
    parts = urlsplit(uri)
    if len(parts.scheme) > 1 and parts.scheme != "file":
        return None                                  # http:, and so on (c: is a drive)
    path = unquote(parts.path if parts.scheme == "file" else uri.partition("#")[0])
    return path or None


# ---------------------------------------------------------------------------------------------
# geometry: accessors, primitives, indices, numbers

@dataclass(frozen=True)
class Accessors:
    """An accessor reads `count` elements of `stride` values from `offset` in the array its
    source names: the last value it reads lies in the array, and its params fit the stride
    (an accessor of count 0 reads nothing and is not judged: pycollada's empty_triangles
    writes stride 0 there)."""

    range_code: str
    stride_code: str

    def codes(self):
        return [Code(self.range_code, E, "accessor reads {needed} values of {array!r} "
                     "(offset {start} + {count} x stride {stride}), which holds {size}",
                     "COUNTS", "An accessor that reads past the end of its array: offset + "
                     "(count - 1) x stride + the params it reads must not exceed the array's "
                     "values (COLLADA 1.4.1, accessor)."),
                Code(self.stride_code, E, "accessor has {params} params but stride {stride}",
                     "COUNTS", "An accessor's stride is at least the number of its params "
                     "(COLLADA 1.4.1, accessor).")]

    def findings(self, context):
        data = context.doc.data
        ids = ids_of(data)
        rc, sc = self.codes()
        out = []
        for ptr, tag, d in elements(data):
            if tag != "accessor":
                continue
            count, stride = integer(d, "count"), integer(d, "stride", 1)
            offset = integer(d, "offset", 0)
            params = len(items(d, "param"))
            if count is None or stride is None or offset is None:
                continue                          # not integers: the XSD says so
            line, column = None, None
            if stride < params and count > 0:             # reading nothing: not judged
                line, column = _at(context, ptr)
                out.append(sc(params=params, stride=stride, path=f"{ptr}/@stride", line=line,
                              column=column))
            target = ids.get(fragment(d.get("@source")) or "", (None, None))[1]
            values = target.get("#text") if isinstance(target, dict) else None
            if not isinstance(values, np.ndarray) or count <= 0:
                continue
            needed = offset + (count - 1) * stride + max(params, 1)
            if needed > len(values):
                if line is None:
                    line, column = _at(context, ptr)
                out.append(rc(needed=needed, array=target.get("@id", ""), start=offset,
                              count=count, stride=stride, size=len(values),
                              path=f"{ptr}/@count", line=line, column=column))
        return capped(out, context.budget)


def accessor_count(ids: dict, uri, depth: int = 0) -> int | None:
    """How many elements the source a URI names holds (its accessor's count); a
    <vertices>'s: its POSITION input's source's."""
    found = ids.get(fragment(uri) or "")
    if found is None or depth > 4:
        return None
    _, d = found
    accessor = first(first(d, "technique_common"), "accessor")
    if accessor is not None:
        return integer(accessor, "count")
    inputs = items(d, "input")                     # <vertices>
    position = next((i for i in inputs if i.get("@semantic") == "POSITION"), None)
    return accessor_count(ids, position.get("@source"), depth + 1) if position else None


@dataclass(frozen=True)
class Primitives:
    """A primitive's index lists agree with its count, inputs and vcount (triangles: count x
    3 vertices, lines: x 2, polylist: count vcounts and their sum of vertices, polygons /
    strips / fans: count <p>s (and <ph>s)), each vertex one index per offset; and every index
    lies within the source its input names (a VERTEX input: the vertices' POSITION source)."""

    count_code: str
    index_code: str

    def codes(self):
        return [Code(self.count_code, E, "{primitive}: {reason}", "COUNTS",
                     "A primitive's index lists disagree with its count, its inputs' offsets "
                     "or its vcount (COLLADA 1.4.1: triangles hold count x 3 vertices, lines "
                     "count x 2, a polylist count vcounts and their sum of vertices; "
                     "polygons, tristrips, trifans and linestrips one <p> a polygon or "
                     "strip; each vertex max(offset) + 1 indices)."),
                Code(self.index_code, E, "{primitive}: {semantic} index {value} (vertex "
                     "{vertex} of its list; {n} such) is not below {bound}, the elements of "
                     "{source!r}",
                     "INDEX_RANGE", "An index of a primitive's <p> (or a skin's <v>) past "
                     "the elements of the source its input names (its accessor's count; a "
                     "VERTEX input: the POSITION source of <vertices>), or negative.")]

    def findings(self, context):
        data = context.doc.data
        ids = ids_of(data)
        cc, ic = self.codes()
        out = []
        for ptr, tag, d in elements(data):
            if tag not in PRIMITIVES or len(out) >= context.budget:
                continue
            inputs = items(d, "input")
            offsets = [integer(i, "offset", 0) for i in inputs]
            if not inputs or None in offsets:
                continue
            k = max(offsets) + 1
            count = integer(d, "count")
            lists = [(f"{ptr}/p/{i}", p.get("#text")) for i, p in enumerate(items(d, "p"))]
            lists += [(f"{ptr}/ph/{i}/{key}/{j}", x.get("#text"))
                      for i, ph in enumerate(items(d, "ph")) for key in ("p", "h")
                      for j, x in enumerate(items(ph, key))]
            lists = [(q, a) for q, a in lists if isinstance(a, np.ndarray)]
            reason = self._reason(tag, d, k, count, lists)
            if reason:
                line, column = _at(context, ptr)
                out.append(cc(primitive=tag, reason=reason, path=ptr, line=line,
                              column=column))
                continue
            if not lists:
                continue
            sizes = np.array([len(a) for _, a in lists])
            if (sizes % k).any():
                continue
            flat = np.concatenate([a for _, a in lists]).reshape(-1, k)
            ends = np.cumsum(sizes // k)               # vertices up to the end of each list
            for inp, off in zip(inputs, offsets):
                bound = accessor_count(ids, inp.get("@source"))
                if bound is None:
                    continue
                column_ = flat[:, off]
                bad = np.flatnonzero((column_ < 0) | (column_ >= bound))
                if len(bad):
                    vertex = int(bad[0])
                    j = int(np.searchsorted(ends, vertex, side="right"))
                    within = vertex - (int(ends[j - 1]) if j else 0)
                    q = lists[j][0]
                    line, column = _at(context, q)
                    out.append(ic(primitive=tag, semantic=inp.get("@semantic", "?"),
                                  value=int(column_[vertex]), vertex=within, n=len(bad),
                                  bound=bound, source=inp.get("@source", ""),
                                  path=f"{q}/#text/{within * k + off}", line=line,
                                  column=column))
        return capped(out, context.budget)

    @staticmethod
    def _reason(tag: str, d: dict, k: int, count, lists) -> str | None:
        if count is None:
            return None
        sizes = [len(a) for _, a in lists]
        odd = next((n for n in sizes if n % k), None)
        if odd is not None:
            return f"a <p> holds {odd} indices, no multiple of the {k} a vertex has"
        if tag in ("triangles", "lines"):
            per = 3 if tag == "triangles" else 2
            total = sum(sizes)
            if total != count * per * k:
                return (f"count {count} needs {count * per * k} indices ({count} x {per} "
                        f"vertices x {k}), <p> holds {total}")
        elif tag == "polylist":
            vcount = first(d, "vcount")
            vc = vcount.get("#text") if vcount else None
            vc = vc if isinstance(vc, np.ndarray) else np.zeros(0, np.int64)
            if len(vc) != count:
                return f"count {count}, but vcount holds {len(vc)} polygons' sizes"
            if sum(sizes) != int(vc.sum()) * k:
                return (f"vcount sums to {int(vc.sum())} vertices ({int(vc.sum()) * k} "
                        f"indices), <p> holds {sum(sizes)}")
        else:
            polygons = len(items(d, "p")) + len(items(d, "ph"))
            if polygons != count:
                return f"count {count}, but there are {polygons} <p>" + (
                    " and <ph>" if tag == "polygons" else "")
        return None


@dataclass(frozen=True)
class FloatsFinite:
    """Every float_array value is finite (the conformance suite's NaN.dae and INF.dae hold
    NaN and INF, which xs:double allows)."""

    code: str

    def codes(self):
        return [Code(self.code, W, "{element} {name!r} holds {n} values that are not finite "
                     "(the first: {value} at {index})", "FLOAT_FINITE",
                     "A float_array holds NaN or INF: valid xs:double, but no position, "
                     "normal or time a reader can use (Khronos' conformance files NaN.dae, "
                     "INF.dae test that readers survive them).")]

    def findings(self, context):
        c = self.codes()[0]
        out = []
        for ptr, tag, d in elements(context.doc.data):
            values = d.get("#text") if tag == "float_array" else None
            if not isinstance(values, np.ndarray) or values.dtype.kind != "f":
                continue
            bad = np.flatnonzero(~np.isfinite(values))
            if len(bad):
                line, column = _at(context, ptr)
                out.append(c(element=tag, name=d.get("@id", ""), n=len(bad),
                             value=repr(float(values[bad[0]])), index=int(bad[0]),
                             path=f"{ptr}/#text/{int(bad[0])}", line=line, column=column))
        return capped(out, context.budget)


def source_values(ids: dict, uri) -> np.ndarray | None:
    """The first param's values of the source a URI names (its accessor's offset, stride
    and count over its array), or None."""
    found = ids.get(fragment(uri) or "")
    if found is None:
        return None
    d = found[1]
    accessor = first(first(d, "technique_common"), "accessor")
    array = next((first(d, a) for a in ARRAYS if first(d, a) is not None), None)
    values = array.get("#text") if array else None
    if accessor is None or not isinstance(values, np.ndarray):
        return None
    count, stride = integer(accessor, "count"), integer(accessor, "stride", 1)
    offset = integer(accessor, "offset", 0)
    if None in (count, stride, offset) or count < 0 or stride < 1 or offset < 0:
        return None
    return values[offset:offset + count * stride:stride][:count]


@dataclass(frozen=True)
class Skins:
    """A skin's vertex_weights: one vcount a vertex of the base mesh (`count`), their sum of
    (joint, weight) index tuples in <v>, each joint index below the joints' source (-1: the
    bind shape) and each weight index below the weights' source, and each vertex's weights
    summing to about 1."""

    count_code: str
    index_code: str
    weights_code: str
    tolerance: float = 0.01

    def codes(self):
        return [Code(self.count_code, E, "vertex_weights: {reason}", "COUNTS",
                     "A skin's vertex_weights disagree with themselves or the base mesh: "
                     "vcount holds one entry a vertex (count, the base mesh's vertices), <v> "
                     "their sum of index tuples of max(offset) + 1 (COLLADA 1.4.1, "
                     "vertex_weights)."),
                Code(self.index_code, E, "vertex_weights: {semantic} index {value} (tuple "
                     "{tuple}) is not below {bound}, the elements of {source!r}",
                     "INDEX_RANGE", "A skin's <v> index past the joints or weights its input "
                     "names (a joint index of -1 is the bind shape, allowed)."),
                Code(self.weights_code, W, "vertex_weights: {n} vertices' weights do not "
                     "sum to 1 (vertex {vertex}: {total})", "SKIN_WEIGHTS",
                     "A vertex's influences should sum to 1 (COLLADA: weights are "
                     "normalised); readers normalise or skin wrongly. Within "
                     "0.01 passes.")]

    def findings(self, context):
        data = context.doc.data
        ids = ids_of(data)
        cc, ic, wc = self.codes()
        out = []
        for ptr, tag, d in elements(data):
            if tag != "skin" or len(out) >= context.budget:
                continue
            weights = first(d, "vertex_weights")
            if weights is None:
                continue
            at = f"{ptr}/vertex_weights/0"
            inputs = items(weights, "input")
            offsets = [integer(i, "offset", 0) for i in inputs]
            count = integer(weights, "count")
            if not inputs or None in offsets or count is None:
                continue
            k = max(offsets) + 1
            vc = (first(weights, "vcount") or {}).get("#text")
            v = (first(weights, "v") or {}).get("#text")
            vc = vc if isinstance(vc, np.ndarray) else np.zeros(0, np.int64)
            v = v if isinstance(v, np.ndarray) else np.zeros(0, np.int64)
            base = accessor_count(ids, d.get("@source"))
            reason = None
            if len(vc) != count:
                reason = f"count {count}, but vcount holds {len(vc)} entries"
            elif base is not None and count != base:
                reason = f"count {count}, but the base mesh {d.get('@source')!r} has {base} vertices"
            elif (vc < 0).any() or len(v) != int(vc.sum()) * k:
                reason = f"vcount sums to {int(vc.sum())} influences ({int(vc.sum()) * k} " \
                         f"indices), <v> holds {len(v)}"
            if reason:
                line, column = _at(context, at)
                out.append(cc(reason=reason, path=at, line=line, column=column))
            if len(v) % k:
                continue
            per = v.reshape(-1, k)
            joint_total = None
            for inp, off in zip(inputs, offsets):
                semantic = inp.get("@semantic", "?")
                bound = accessor_count(ids, inp.get("@source"))
                if bound is None:
                    continue
                col = per[:, off]
                low = -1 if semantic == "JOINT" else 0
                bad = np.flatnonzero((col < low) | (col >= bound))
                if len(bad):
                    line, column = _at(context, f"{at}/v/0")
                    out.append(ic(semantic=semantic, value=int(col[bad[0]]), tuple=int(bad[0]),
                                  bound=bound, source=inp.get("@source", ""),
                                  path=f"{at}/v/0/#text/{int(bad[0]) * k + off}", line=line,
                                  column=column))
                    continue
                if semantic == "WEIGHT" and len(vc) == count and len(per) == int(vc.sum()):
                    values = source_values(ids, inp.get("@source"))
                    if values is None or values.dtype.kind != "f" or len(values) < bound:
                        continue
                    w = values[col]
                    has = vc > 0
                    starts = np.concatenate([[0], np.cumsum(vc)[:-1]])[has]
                    joint_total = np.add.reduceat(w, starts) if len(w) else np.zeros(0)
                    off_one = np.flatnonzero(np.abs(joint_total - 1) > self.tolerance)
                    if len(off_one):
                        vertex = int(np.flatnonzero(has)[off_one[0]])
                        line, column = _at(context, f"{at}/v/0")
                        out.append(wc(n=len(off_one), vertex=vertex,
                                      total=repr(round(float(joint_total[off_one[0]]), 6)),
                                      path=f"{at}/v/0", line=line, column=column))
        return capped(out, context.budget)


@dataclass(frozen=True)
class Samplers:
    """An animation sampler's inputs (INPUT times, OUTPUT values, INTERPOLATION, tangents)
    hold one element a key each, the same number; its times do not decrease. A morph's
    targets and weights are as many."""

    keys_code: str
    times_code: str
    morph_code: str

    def codes(self):
        return [Code(self.keys_code, E, "sampler {name!r}: {counts}: one element a key each",
                     "COUNTS", "A sampler's inputs hold different numbers of keys: its INPUT "
                     "(times), OUTPUT, INTERPOLATION and tangent sources have one element a "
                     "key (COLLADA 1.4.1, sampler)."),
                Code(self.times_code, W, "sampler {name!r}: time {time} (key {key}) is before "
                     "the time of the key before it", "COUNTS",
                     "A sampler's INPUT times should not decrease: readers search them in "
                     "order."),
                Code(self.morph_code, E, "morph: {targets} targets but {weights} weights",
                     "COUNTS", "A morph's MORPH_TARGET and MORPH_WEIGHT sources name one "
                     "target and its weight each (COLLADA 1.4.1, targets).")]

    def findings(self, context):
        data = context.doc.data
        ids = ids_of(data)
        kc, tc, mc = self.codes()
        out = []
        for ptr, tag, d in elements(data):
            if tag == "sampler":
                inputs = [(i.get("@semantic", "?"), i.get("@source")) for i in items(d, "input")]
                counts = {s: accessor_count(ids, src) for s, src in inputs}
                known = {s: n for s, n in counts.items() if n is not None}
                if len(set(known.values())) > 1:
                    line, column = _at(context, ptr)
                    out.append(kc(name=d.get("@id", ""), counts=", ".join(
                        f"{s} {n}" for s, n in known.items()), path=ptr, line=line,
                        column=column))
                times = source_values(ids, dict(inputs).get("INPUT"))
                if times is not None and times.dtype.kind == "f" and len(times) > 1:
                    back = np.flatnonzero(np.diff(times) < 0)
                    if len(back):
                        line, column = _at(context, ptr)
                        out.append(tc(name=d.get("@id", ""), time=repr(float(times[back[0] + 1])),
                                      key=int(back[0]) + 1, path=ptr, line=line, column=column))
            elif tag == "targets":
                sources = {i.get("@semantic"): i.get("@source") for i in items(d, "input")}
                if "MORPH_TARGET" in sources and "MORPH_WEIGHT" in sources:
                    targets = accessor_count(ids, sources["MORPH_TARGET"])
                    weights = accessor_count(ids, sources["MORPH_WEIGHT"])
                    if None not in (targets, weights) and targets != weights:
                        line, column = _at(context, ptr)
                        out.append(mc(targets=targets, weights=weights, path=ptr, line=line,
                                      column=column))
        return capped(out, context.budget)
