"""Hypothesis strategies for XML grammars (runtime/xml.py): valid Ogre mesh and skeleton
documents and COLLADA 1.4.1 / 1.5 documents (every primitive kind), as the data a parse
gives, and the values of any text array.

Derived from the grammar: every record array comes from its `Records` declaration (the
fields, in the grammar's order, their kinds, vector widths and repeats, a random subset of the
optional child fields), a text array's values from its `TextArray` declaration (its kind), and
`normalise` adds what a parse always has (an empty array for each binding of an element). The
element nesting and the semantic constraints (indices below the
vertex count, one weight per vertex summing to 1, bones named uniquely with earlier parents,
ascending keyframe times) follow the Ogre rules the formats declare.
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from modelgram.runtime import registry
from modelgram.runtime.document import Document
from modelgram.schemas.ogre.rules import declarations_of
from modelgram.runtime.xml import BOOL, FLOAT, INT, NAME, STRING, Records, TextArray, XmlGrammar

FLOATS = st.floats(allow_nan=False, allow_infinity=False, width=64)
SMALL = st.floats(-1e4, 1e4, allow_nan=False, width=32).map(float)
# attribute text: any XML character but controls (lxml escapes tab, newline and return)
NAMES = st.text(st.characters(blacklist_categories=("Cs", "Cc"),
                              blacklist_characters="\ufffe\uffff"), min_size=1, max_size=10)

# a text array's word: any XML character but controls and the whitespace that separates words
WORDS = st.text(st.characters(blacklist_categories=("Cs", "Cc"),
                              blacklist_characters="\ufffe\uffff "), min_size=1, max_size=10)
INT64 = st.integers(-2 ** 63 + 1, 2 ** 63 - 1)      # the least int64 is ABSENT_INT

XS = "{http://www.w3.org/2001/XMLSchema}"


def enumerations(grammar: XmlGrammar, xsd=None) -> dict[tuple[str, str], list[str]]:
    """(element, attribute) -> the values the XSD enumerates for it, and (element, "#text")
    -> those of an element whose text is of an enumerated type (named simple types
    resolved), so that strategies draw such values from the schema itself. `xsd`: the path
    of the XSD (an official one found at run time), else the grammar's own."""
    from importlib import resources
    from lxml import etree
    text = open(xsd, "rb").read() if xsd is not None else \
        resources.files("modelgram.schemas").joinpath(*grammar.schema.split("/")).read_bytes()
    root = etree.fromstring(text, etree.XMLParser(resolve_entities=False, no_network=True))
    named = {t.get("name"): [e.get("value") for e in t.iter(f"{XS}enumeration")]
             for t in root.iter(f"{XS}simpleType") if t.get("name")}
    typed: dict[str, list[str]] = {}           # a named complex type -> the elements of it
    for element in root.iter(f"{XS}element"):
        if element.get("name") and element.get("type"):
            typed.setdefault(element.get("type"), []).append(element.get("name"))
    out: dict[tuple[str, str], list[str]] = {}
    for attr in root.iter(f"{XS}attribute"):
        holder = next((a for a in attr.iterancestors(f"{XS}element", f"{XS}complexType")
                       if a.get("name")), None)
        values = [e.get("value") for e in attr.iter(f"{XS}enumeration")] or \
            named.get(attr.get("type"), [])
        if holder is None or not values:
            continue
        owners = [holder.get("name")]
        if holder.tag == f"{XS}complexType":    # 1.5's style: attributes on named types
            owners += typed.get(holder.get("name"), [])
        for owner in owners:
            out[(owner, attr.get("name"))] = values
    for element in root.iter(f"{XS}element"):
        values = named.get(element.get("type"))
        if element.get("name") and values:
            out[(element.get("name"), "#text")] = values
    return out


def _dtype_of(b: Records, widths: dict[str, int]) -> np.dtype:
    out = []
    for name, width in widths.items():
        f, _ = b.field(name)
        base = {FLOAT: np.float64, INT: np.int64, STRING: "U16"}[f.kind]
        out.append((name, base, (width,) if f.vector else ()))
    return np.dtype(out)


@st.composite
def records(draw, b: Records, n: int, *, required=(), optional=None, ints=None,
            widths=None, floats=SMALL):
    """A structured array of `n` records of binding `b`: the record's own attributes always,
    `required` child fields always, a drawn subset of `optional` ones (all other child
    fields by default); `ints[name]` the strategy of an int field; `widths[name]` the
    choice of widths of a vector field (default: all its attributes)."""
    ints, widths = ints or {}, widths or {}
    chosen = {}
    for f in b.fields:
        names = [f.name]
        if f.repeat:
            names = [f"{f.name}_{i}" for i in range(draw(st.integers(0, 2)))]
        for name in names:
            own = not f.child or f.repeat          # a repeat's count is drawn already
            wanted = own or f.name in required or (
                (optional is None or f.name in optional) and draw(st.booleans()))
            if not wanted:
                continue
            width = draw(st.sampled_from(widths.get(f.name, (f.split or len(f.attrs),))))
            chosen[name] = width
    arr = np.zeros(n, _dtype_of(b, chosen))
    for name, width in chosen.items():
        f, _ = b.field(name)
        shape = (n, width) if f.vector else (n,)
        if f.kind == FLOAT:
            values = draw(st.lists(floats, min_size=int(np.prod(shape)),
                                   max_size=int(np.prod(shape))))
            arr[name] = np.array(values, np.float64).reshape(shape)
        elif f.kind == INT:
            s = ints.get(name, st.integers(0, 1000))
            arr[name] = np.array(draw(st.lists(s, min_size=int(np.prod(shape)),
                                               max_size=int(np.prod(shape)))),
                                 np.int64).reshape(shape)
        else:
            arr[name] = draw(st.lists(NAMES, min_size=n, max_size=n))
    strings = [k for k in chosen if b.field(k)[0].kind == STRING]
    if strings:                   # each string column as wide as its longest, as parsed
        columns = {k: arr[k] for k in arr.dtype.names}
        columns.update({k: _strings(arr[k].tolist()) for k in strings})
        arr = _table(columns)
    return arr


def text_array(a: TextArray, max_size: int = 40):
    """The values of text array `a` as a parse gives them: float64 (finite or infinite; a
    NaN is spelt "nan" and loses its sign and payload), int64, bool or words."""
    values = {FLOAT: st.floats(allow_nan=False, width=64), INT: INT64, BOOL: st.booleans(),
              NAME: WORDS}[a.kind]
    lists = st.lists(values, max_size=max_size)
    return lists.map(_strings) if a.kind == NAME else lists.map(lambda v: np.array(v, a.dtype))


def _strings(values) -> np.ndarray:
    """Strings as a parse gives them: as wide as the longest (at least 1)."""
    return np.array(list(values), f"U{max((len(v) for v in values), default=1) or 1}")


def _table(columns: dict) -> np.ndarray:
    n = len(next(iter(columns.values())))
    out = np.zeros(n, [(k, v.dtype, v.shape[1:]) for k, v in columns.items()])
    for k, v in columns.items():
        out[k] = v
    return out


def normalise(grammar: XmlGrammar, tag: str, d: dict) -> dict:
    """The element dict as a parse gives it: an (empty) array for every binding of the
    element that it lacks, nested elements likewise."""
    out = dict(d)
    for key, value in d.items():
        if isinstance(value, list):
            out[key] = [normalise(grammar, key, item) for item in value]
    for b in grammar.records:
        if b.parent == tag and b.record not in out:
            own = {f.name: len(f.attrs) for f in b.fields if not f.child}
            out[b.record] = np.zeros(0, _dtype_of(b, own))
    return out


def _b(grammar, parent, record) -> Records:
    return grammar.binding(parent, record)


@st.composite
def geometry(draw, g: XmlGrammar, tag: str, n: int) -> dict:
    vb = _b(g, "vertexbuffer", "vertex")
    buffers = []
    for k in range(draw(st.integers(1, 2))):
        required = ("position",) if k == 0 else ()
        arr = draw(records(vb, n, required=required,
                           widths={"texcoord": (1, 2, 3, 4), "tangent": (3, 4),
                                   "colour_diffuse": (3, 4), "colour_specular": (3, 4)},
                           floats=SMALL if k else FLOATS))
        buffers.append({**declarations_of(arr), "vertex": arr})
    return {"vertexbuffer": buffers}


@st.composite
def meshes(draw) -> Document:
    g = registry.get("ogre_mesh").grammar
    enums = enumerations(g)
    # of the XSD's operation types, those whose faces are triangles (a face's three indices
    # are then all meaningful: lists, and strips and fans, whose later faces add one corner)
    operations = [o for o in enums[("submesh", "operationtype")] if o.startswith("triangle")
                  and not o.endswith("_adj")]
    data: dict = {}
    shared_n = draw(st.integers(0, 6))
    if shared_n:
        data["sharedgeometry"] = [draw(geometry(g, "sharedgeometry", shared_n))]
    subs, bounds = [], []
    for _ in range(draw(st.integers(1, 3))):
        use_shared = bool(shared_n) and draw(st.booleans())
        sub = {"@material": draw(NAMES), "@usesharedvertices": "true" if use_shared else "false",
               "@operationtype": draw(st.sampled_from(operations))}
        n = shared_n if use_shared else draw(st.integers(1, 6))
        faces = draw(records(_b(g, "faces", "face"), draw(st.integers(1, 5)),
                             ints={"v": st.integers(0, n - 1)}))
        sub["faces"] = [{"face": faces}]
        if not use_shared:
            sub["geometry"] = [draw(geometry(g, "geometry", n))]
            if draw(st.booleans()):
                sub["boneassignments"] = [{"vertexboneassignment": draw(_assignments(g, n))}]
        subs.append(sub)
        bounds.append(n)
    data["submeshes"] = [{"submesh": subs}]
    if draw(st.booleans()):
        data["skeletonlink"] = [{"@name": draw(NAMES)}]
    if shared_n and draw(st.booleans()):
        data["boneassignments"] = [{"vertexboneassignment": draw(_assignments(g, shared_n))}]
    if draw(st.booleans()):
        poses = []
        for p in range(draw(st.integers(1, 3))):
            index = draw(st.integers(0, len(subs) - 1))
            offsets = draw(records(_b(g, "pose", "poseoffset"), draw(st.integers(1, 3)),
                                   ints={"index": st.integers(0, bounds[index] - 1)}))
            poses.append({"@target": "submesh", "@index": str(index), "@name": f"pose{p}",
                          "poseoffset": offsets})
        data["poses"] = [{"pose": poses}]
        # one pose track per target the poses have, keyframes in time order
        tracks = []
        for index in sorted({int(p["@index"]) for p in poses}):
            mine = [i for i, p in enumerate(poses) if int(p["@index"]) == index]
            times = sorted(draw(st.lists(SMALL.filter(lambda t: t >= 0), min_size=1,
                                         max_size=3)))
            keyframes = []
            for t in times:
                refs = draw(records(_b(g, "keyframe", "poseref"), draw(st.integers(1, 2)),
                                    ints={"poseindex": st.sampled_from(mine)}))
                keyframes.append({"@time": repr(t), "poseref": refs})
            tracks.append({"@target": "submesh", "@index": str(index), "@type": "pose",
                           "keyframes": [{"keyframe": keyframes}]})
        data["animations"] = [{"animation": [{"@name": "a", "@length": "1",
                                              "tracks": [{"track": tracks}]}]}]
    return Document("ogre_mesh", normalise(g, "mesh", data))


@st.composite
def _assignments(draw, g, n: int) -> np.ndarray:
    """One or two bones per vertex, weights of exact binary fractions summing to 1."""
    b = _b(g, "boneassignments", "vertexboneassignment")
    rows = []
    for v in range(n):
        w = draw(st.sampled_from((1.0, 0.5, 0.25, 0.75)))
        rows.append((v, draw(st.integers(0, 20)), w))
        if w != 1.0:
            rows.append((v, draw(st.integers(0, 20)), 1.0 - w))
    arr = np.zeros(len(rows), _dtype_of(b, {"vertexindex": 1, "boneindex": 1, "weight": 1}))
    for i, row in enumerate(rows):
        arr[i] = row
    return arr


@st.composite
def skeletons(draw) -> Document:
    g = registry.get("ogre_skeleton").grammar
    n = draw(st.integers(1, 6))
    names = draw(st.lists(NAMES, min_size=n, max_size=n, unique=True))
    bones = draw(records(_b(g, "bones", "bone"), n, required=("position", "rotation_angle",
                                                              "rotation_axis"),
                         optional=("scale_factor",)))
    columns = {k: bones[k] for k in bones.dtype.names}
    columns.update(id=np.arange(n, dtype=np.int64), name=_strings(names))
    bones = _table(columns)
    parents = [(names[i], names[draw(st.integers(0, i - 1))]) for i in range(1, n)
               if draw(st.booleans())]
    links = _table({"bone": _strings([c for c, _ in parents]),
                    "parent": _strings([p for _, p in parents])})
    data = {"@blendmode": "average", "bones": [{"bone": bones}],
            "bonehierarchy": [{"boneparent": links}]}
    if draw(st.booleans()):
        tracks = []
        for bone in draw(st.lists(st.sampled_from(names), min_size=1, max_size=3, unique=True)):
            k = draw(st.integers(1, 3))
            kf = draw(records(_b(g, "keyframes", "keyframe"), k,
                              required=("translate", "rotate_angle", "rotate_axis"),
                              optional=("scale",)))
            kf["time"] = np.sort(np.abs(kf["time"]))
            tracks.append({"@bone": bone, "keyframes": [{"keyframe": kf}]})
        data["animations"] = [{"animation": [{"@name": "walk", "@length": "2",
                                              "tracks": [{"track": tracks}]}]}]
    return Document("ogre_skeleton", normalise(g, "skeleton", data))


# -- COLLADA -------------------------------------------------------------------------------------
# The official XSD of each version gives the enumerations (up_axis, node@type); the grammar's
# TextArray declarations the arrays' kinds (float_array float64, <p> / <vcount> / <h> int64).
# Each primitive kind's index lists are as the XSD and the specification shape them: one <p>
# a polygon (polygons, with holes in <ph>: its <p> and <h>s), a strip or a fan; one <p> of all
# (triangles, lines, polylist with its <vcount>); an input per offset, every index within its
# source, @count what it counts.

PRIMITIVES = ("triangles", "polylist", "polygons", "tristrips", "trifans", "lines", "linestrips")
COLLADA_VERSIONS = {"1.4.1": "http://www.collada.org/2005/11/COLLADASchema",
                    "1.5.0": "http://www.collada.org/2008/03/COLLADASchema"}


def _collada_enums(version: str) -> dict:
    from modelgram.runtime.rules.schema import SchemaUnavailable, find_schema
    from modelgram.schemas.collada.collada import SCHEMAS
    g = registry.get("collada").grammar
    try:
        _, path = find_schema(SCHEMAS, COLLADA_VERSIONS[version])
    except SchemaUnavailable:               # no official XSD here: the values they enumerate
        return {("up_axis", "#text"): ["X_UP", "Y_UP", "Z_UP"], ("node", "type"): ["JOINT", "NODE"]}
    return enumerations(g, str(path))


def _array(g: XmlGrammar, tag: str, values) -> dict:
    a = g.text_array(tag)
    return {"#text": np.array(values, a.dtype)}


@st.composite
def _corners(draw, bounds: tuple[int, ...], k: int) -> list[int]:
    """k corners, each an index a source (one per offset), flat."""
    return [draw(st.integers(0, n - 1)) for _ in range(k) for n in bounds]


@st.composite
def _primitive(draw, g: XmlGrammar, kind: str, gid: str, bounds: tuple[int, ...]) -> dict:
    inputs = [{"@semantic": "VERTEX", "@source": f"#{gid}-vertices", "@offset": "0"}]
    if len(bounds) > 1:
        inputs.append({"@semantic": "NORMAL", "@source": f"#{gid}-normals", "@offset": "1"})
    out: dict = {"@count": None, "input": inputs}
    p = lambda k: _array(g, "p", draw(_corners(bounds, k)))        # noqa: E731
    if kind in ("triangles", "lines"):
        n = draw(st.integers(1, 4))
        out["p"] = [p(n * (3 if kind == "triangles" else 2))]
    elif kind == "polylist":
        sizes = draw(st.lists(st.integers(3, 6), min_size=1, max_size=4))
        n = len(sizes)
        out["vcount"] = [_array(g, "vcount", sizes)]
        out["p"] = [p(sum(sizes))]
    elif kind == "polygons":
        out["p"] = [p(draw(st.integers(3, 5))) for _ in range(draw(st.integers(0, 3)))]
        holed = [{"p": [p(draw(st.integers(3, 5)))],
                  "h": [p(draw(st.integers(3, 4))) for _ in range(draw(st.integers(1, 2)))]}
                 for _ in range(draw(st.integers(0 if out["p"] else 1, 2)))]
        if holed:
            out["ph"] = holed
        if not out["p"]:
            del out["p"]
        n = len(out.get("p", [])) + len(holed)
    else:                                       # a <p> a strip, fan or line strip
        least = 2 if kind == "linestrips" else 3
        out["p"] = [p(draw(st.integers(least, 6))) for _ in range(draw(st.integers(1, 3)))]
        n = len(out["p"])
    out["@count"] = str(n)
    return out


def _source(g: XmlGrammar, sid: str, values: list[float], width: int) -> dict:
    return {"@id": sid,
            "float_array": [{"@id": f"{sid}-array", "@count": str(len(values)),
                             **_array(g, "float_array", values)}],
            "technique_common": [{"accessor": [{
                "@source": f"#{sid}-array", "@count": str(len(values) // width),
                "@stride": str(width),
                "param": [{"@name": p, "@type": "float"} for p in "XYZ"[:width]]}]}]}


@st.composite
def _geometry(draw, g: XmlGrammar, k: int, kinds: list[str]) -> dict:
    gid = f"geometry{k}"
    nv = draw(st.integers(1, 6))
    mesh = {"source": [_source(g, f"{gid}-positions", draw(st.lists(FLOATS, min_size=3 * nv,
                                                                    max_size=3 * nv)), 3)]}
    bounds = (nv,)
    if draw(st.booleans()):
        nn = draw(st.integers(1, 4))
        mesh["source"].append(_source(g, f"{gid}-normals", draw(st.lists(
            SMALL, min_size=3 * nn, max_size=3 * nn)), 3))
        bounds = (nv, nn)
    mesh["vertices"] = [{"@id": f"{gid}-vertices",
                         "input": [{"@semantic": "POSITION", "@source": f"#{gid}-positions"}]}]
    for kind in kinds:
        mesh[kind] = [draw(_primitive(g, kind, gid, bounds))
                      for _ in range(draw(st.integers(1, 2)))]
    return {"@id": gid, "@name": gid, "mesh": [mesh]}


@st.composite
def collada_documents(draw, versions=tuple(COLLADA_VERSIONS), kinds=PRIMITIVES) -> Document:
    """A valid COLLADA document of the version(s) given: asset (its up_axis from the XSD's
    enumeration), geometries whose meshes hold primitives of the kinds drawn (every kind in
    `kinds` in some geometry), and a visual scene of nodes (their @type from the XSD)
    instancing each geometry; as the data a parse gives."""
    version = draw(st.sampled_from(versions))
    enums = _collada_enums(version)
    g = registry.get("collada").grammar
    stamp = "2026-01-02T03:04:05Z"
    asset = {"created": [{"#text": stamp}], "modified": [{"#text": stamp}],
             "up_axis": [{"#text": draw(st.sampled_from(enums[("up_axis", "#text")]))}]}
    order = draw(st.permutations(list(kinds)))
    split = sorted(draw(st.sets(st.integers(1, len(order) - 1), max_size=2))) if \
        len(order) > 1 else []
    groups = [order[a:b] for a, b in zip([0, *split], [*split, len(order)])]
    geometries = [draw(_geometry(g, k, group)) for k, group in enumerate(groups)]
    nodes = [{"@id": f"node{k}", "@name": f"node{k}",
              "@type": draw(st.sampled_from(enums[("node", "type")])),
              "instance_geometry": [{"@url": f"#geometry{k}"}]} for k in range(len(geometries))]
    data = {"@version": version, "asset": [asset],
            "library_geometries": [{"geometry": geometries}],
            "library_visual_scenes": [{"visual_scene": [{"@id": "scene", "node": nodes}]}],
            "scene": [{"instance_visual_scene": [{"@url": "#scene"}]}]}
    return Document("collada", data)


def documents(fmt: str):
    return {"ogre_mesh": meshes, "ogre_skeleton": skeletons, "collada": collada_documents}[fmt]()
