"""FBX's own rules: at the node layer, the header's version in the range readers know; at
the object layer, ids, connections and the model hierarchy, geometry indices and layer
lengths, skin clusters and blend shapes, animation curves, bool arrays."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from modelgram.runtime.catalogue import Code, Severity


@dataclass(frozen=True)
class VersionRange:
    """The header field `field` is at least `low` (older files are no FBX any reader takes:
    ufbx's oldest are 3000) and at most `high` (the newest version written; a newer one may
    hold what no reader knows)."""

    field: str
    low: int
    high: int
    old_code: str
    new_code: str

    def codes(self):
        return [Code(self.old_code, Severity.ERROR, "version is {value}, older than {low}, the "
                     "oldest FBX version readers take", "STRUCTURE",
                     f"A version below {self.low}: ufbx refuses such files."),
                Code(self.new_code, Severity.WARNING, "version is {value}, newer than {high}, "
                     "the newest this reader knows", "STRUCTURE",
                     f"A version above {self.high}: it may hold what no reader knows.")]

    def findings(self, context):
        value = context.doc.data.get(self.field)
        if value is None or self.low <= value <= self.high:
            return [], 0
        old, new = self.codes()
        which = old if value < self.low else new
        return [which(value=value, low=self.low, high=self.high, path=f"/{self.field}",
                      offset=context.locate("", None, self.field, 0))], 1


# ---------------------------------------------------------------------------------------------
# the object layer: rules over the node tree's objects, the same for both encodings
# (the scene read, schemas/fbx/scene.py, reads these structures; spec_notes/fbx.md "Rules")

E, W = Severity.ERROR, Severity.WARNING
ROOTS = (0, "Model::Scene", "Scene\x00\x01Model")     # what connects to the scene's root


def _where(context, pointer: str):
    """A node's byte offset (binary) or line:column (ASCII)."""
    if context.spec.engine == "text":
        head, _, last = pointer.rpartition("/")
        return context.locate(head, None, last)
    return context.locate(pointer)


def _records(context) -> list:
    return context.doc.data.get("records") or []


def _objects(records: list) -> list[tuple]:
    from modelgram.schemas.fbx.scene import object_entries
    return object_entries(records)


def _connections(records: list) -> list[tuple]:
    """(kind, child, parent, property, pointer) of every C / Connect."""
    from modelgram.schemas.fbx.scene import _values
    out = []
    for i, record in enumerate(records):
        if record.get("name") != "Connections":
            continue
        for j, c in enumerate(record.get("children") or []):
            v = _values(c)
            if c["name"] in ("C", "Connect") and len(v) >= 3 and all(
                    isinstance(x, (int, float, str)) for x in v[1:3]):
                out.append((str(v[0]), v[1], v[2], v[3] if len(v) > 3 else None,
                            f"/records/{i}/children/{j}"))
    return out


def _label(tag: str, name: str, key) -> str:
    return f"{tag.lower()} {name!r}" + (f" (id {key})" if isinstance(key, int) else "")


def _child(obj: dict, name: str, pointer: str):
    """(node, pointer) of the first child of that name, or (None, None)."""
    for k, c in enumerate(obj.get("children") or []):
        if c.get("name") == name:
            return c, f"{pointer}/children/{k}"
    return None, None


class ObjectRule:
    """A rule of the object layer: its codes are the Codes its class declares, in order; its
    findings what `found_in(context, records, objects)` finds, listed up to the budget."""

    def codes(self):
        return [v for v in type(self).__dict__.values() if isinstance(v, Code)]

    def findings(self, context):
        records = _records(context)
        found = self.found_in(context, records, _objects(records))
        return found[:context.budget], len(found)


class ObjectGraph(ObjectRule):
    """Ids unique, connections naming objects that exist, no cycle among the Models'
    parents (passes UNIQUE_ID, LINKS)."""

    duplicate = Code("FBX_OBJECT_ID_DUPLICATE", E, "{what} has the id of {first} (at "
                     "{first_path})", "UNIQUE_ID",
                     "Two objects share an id (7.x) or a full name (6.x): which one a "
                     "connection names cannot be told. modelgram's scene keeps the first; ufbx "
                     "keeps both (synthetic_duplicate_id_7700_ascii).")
    unknown = Code("FBX_CONNECTION_UNKNOWN", W, "connection {kind} {child!r} -> {parent!r}: "
                   "{side} names no object", "LINKS",
                   "A connection whose child or parent is no object of the file (0 and "
                   "Model::Scene are the scene's root). Readers skip it.")
    cycle = Code("FBX_MODEL_CYCLE", E, "{what}: its parents lead back to it ({length} models "
                 "in the cycle)", "LINKS",
                 "The Models' OO connections to their parents form a cycle: no model of it "
                 "reaches the root. modelgram's scene makes the model where it closes a root.")

    def found_in(self, context, records, objects) -> list:
        out = []
        first: dict = {}
        for key, tag, _, name, _, pointer in objects:
            if key in first:
                out.append(self.duplicate(what=_label(tag, name, key), first=first[key][0],
                                          first_path=first[key][1], path=pointer,
                                          offset=_where(context, pointer)))
            else:
                first[key] = (f"{tag.lower()} {name!r}", pointer)
        links = _connections(records)
        known = set(first) | set(ROOTS)
        for kind, child, parent, _, pointer in links:
            for side, value in (("child", child), ("parent", parent)):
                if value not in known:
                    out.append(self.unknown(kind=kind, child=child, parent=parent, side=side,
                                            path=pointer, offset=_where(context, pointer)))
                    break
        return out + self._cycles(context, objects, links)

    def _cycles(self, context, objects, links):
        models = {}
        for key, tag, _, name, _, pointer in objects:
            if tag == "Model":
                models.setdefault(key, (name, pointer))
        parent: dict = {}
        for kind, child, up, _, _ in links:
            if kind == "OO" and child in models and up in models and child != up:
                parent.setdefault(child, up)
        out, done = [], set()
        for start in models:
            path, at = [], start
            while at in parent and at not in done and at not in path:
                path.append(at)
                at = parent[at]
            if at in path:                      # closed at `at`
                ring = path[path.index(at):]
                name, pointer = models[at]
                out.append(self.cycle(what=_label("Model", name, at), length=len(ring),
                                      path=pointer, offset=_where(context, pointer)))
            done.update(path)
        return out


def _layer_elements() -> dict:
    """element -> (its data array, values a row, its index array): the scene's layers
    (schemas/fbx/scene.py LAYERS) and those it does not map."""
    from modelgram.schemas.fbx.scene import INDEX, LAYERS
    out = {element: (data, width, INDEX[data]) for element, data, width, _ in LAYERS}
    for element, data in (("Smoothing", "Smoothing"), ("Hole", "Hole"),
                          ("Visibility", "Visibility"), ("EdgeCrease", "EdgeCrease"),
                          ("PolygonGroup", "PolygonGroup"), ("Material", "Materials")):
        out["LayerElement" + element] = (data, 1, None)
    return out


class GeometryIndices(ObjectRule):
    """A geometry's arrays agree: PolygonVertexIndex names vertices Vertices holds, each layer
    element holds what its mapping needs (Direct: data rows; IndexToDirect: indices, each
    naming a data row or -1), Vertices a multiple of 3 (passes INDEX_RANGE, COUNTS)."""

    polygon = Code("FBX_POLYGON_INDEX_RANGE", E, "{what}: PolygonVertexIndex[{at}] names "
                   "vertex {value}, Vertices holds {count} ({bad} such indices)", "INDEX_RANGE",
                   "A polygon corner names a control point past the geometry's Vertices "
                   "(the last corner of a polygon is written -1 - index). modelgram's scene "
                   "refuses the geometry.")
    unclosed = Code("FBX_POLYGON_UNCLOSED", W, "{what}: PolygonVertexIndex ends without "
                    "closing its last polygon (no negative index)", "STRUCTURE",
                    "The last polygon has no negative end index; ufbx and modelgram close it.")
    width = Code("FBX_ARRAY_WIDTH", W, "{what}: {array} holds {count} numbers, not a multiple "
                 "of {width}", "COUNTS",
                 "An array of rows (Vertices xyz, Normals xyz, UV uv, Colors rgba) whose "
                 "length is no whole number of rows; the incomplete row is dropped.")
    short = Code("FBX_LAYER_LENGTH", E, "{what}: {element} maps {need} {unit} by {mapping}, "
                 "its {array} holds {count}", "COUNTS",
                 "A layer element holds fewer entries than its mapping needs (a corner, "
                 "control point, polygon or edge each; one for AllSame): Direct data rows, or "
                 "IndexToDirect indices. modelgram's scene drops the layer.")
    index = Code("FBX_LAYER_INDEX_RANGE", E, "{what}: {element} {array}[{at}] is {value}, its "
                 "data holds {count} rows ({bad} such indices)", "INDEX_RANGE",
                 "An IndexToDirect index outside the element's data (-1 is allowed: no "
                 "value). modelgram's scene drops the layer.")

    def found_in(self, context, records, objects) -> list:
        return [f for key, tag, sub, name, obj, pointer in objects
                if _child(obj, "Vertices", pointer)[0] is not None and (
                    (tag == "Geometry" and sub == "Mesh") or tag == "Model")
                for f in self._geometry(context, _label(tag, name, key), obj, pointer)]

    def _geometry(self, context, what, obj, pointer) -> list:
        from modelgram.schemas.fbx.scene import _array
        out = []

        def at(p):
            return dict(path=p, offset=_where(context, p))
        vertices, vp = _child(obj, "Vertices", pointer)
        positions = _array(vertices, np.float64)
        count = len(positions) // 3
        if len(positions) % 3:
            out.append(self.width(what=what, array="Vertices", count=len(positions), width=3,
                                  **at(vp)))
        pvi_node, pp = _child(obj, "PolygonVertexIndex", pointer)
        pvi = _array(pvi_node, np.int64)
        corners, polygons = len(pvi), int(np.count_nonzero(pvi < 0))
        if len(pvi) and pvi[-1] >= 0:
            polygons += 1
            out.append(self.unclosed(what=what, **at(pp)))
        vertex = np.where(pvi < 0, -1 - pvi, pvi)
        bad = np.flatnonzero(vertex >= count)
        if len(bad):
            out.append(self.polygon(what=what, at=int(bad[0]), value=int(vertex[bad[0]]),
                                    count=count, bad=len(bad), **at(pp)))
        edges = len(_array(_child(obj, "Edges", pointer)[0], np.int64))
        needs = {"ByPolygonVertex": (corners, "corners"), "ByVertice": (count, "vertices"),
                 "ByVertex": (count, "vertices"), "ByPolygon": (polygons, "polygons"),
                 "ByEdge": (edges, "edges"), "AllSame": (1, "entry")}
        from modelgram.schemas.fbx.scene import _kid, _text
        elements = _layer_elements()
        for k, element in enumerate(obj.get("children") or []):
            spec = elements.get(element.get("name"))
            if spec is None:
                continue
            data_name, width, index_name = spec
            ep = f"{pointer}/children/{k}"
            mapping = _text(_kid(element, "MappingInformationType"))
            reference = _text(_kid(element, "ReferenceInformationType"))
            if mapping not in needs:
                continue
            need, unit = needs[mapping]
            data_node, dp = _child(element, data_name, ep)
            dp = dp or ep                          # no data array: none of what it needs
            data = _array(data_node, np.float64)
            rows = len(data) // width
            if len(data) % width:
                out.append(self.width(what=what, array=data_name, count=len(data), width=width,
                                      **at(dp)))
            index_node, ip = _child(element, index_name, ep) if index_name else (None, None)
            indexed = reference in ("IndexToDirect", "Index") and index_node is not None
            if indexed:
                index = _array(index_node, np.int64)
                if len(index) < need:
                    out.append(self.short(what=what, element=element["name"], need=need,
                                          unit=unit, mapping=mapping, array=index_name,
                                          count=len(index), **at(ip)))
                bad = np.flatnonzero((index < -1) | (index >= rows))
                if len(bad):
                    out.append(self.index(what=what, element=element["name"], array=index_name,
                                          at=int(bad[0]), value=int(index[bad[0]]), count=rows,
                                          bad=len(bad), **at(ip)))
            elif rows < need:
                out.append(self.short(what=what, element=element["name"], need=need, unit=unit,
                                      mapping=mapping, array=data_name, count=rows, **at(dp)))
        return out


class Deformers(ObjectRule):
    """Skin clusters and blend shapes agree with their geometry: Indexes and Weights (or
    shape offsets) of one length, control points in range, weights in [0, 1] (passes
    SKIN_WEIGHTS, INDEX_RANGE, COUNTS)."""

    length = Code("FBX_CLUSTER_LENGTH", E, "{what}: {indexes} Indexes, {weights} {array}",
                  "COUNTS",
                  "A skin cluster's Indexes and Weights (a blend shape's Indexes and its "
                  "Vertices' rows) differ in length. modelgram's scene skips it.")
    index = Code("FBX_CLUSTER_INDEX_RANGE", E, "{what}: Indexes[{at}] is {value}, geometry "
                 "{geometry!r} has {count} control points ({bad} such indices)", "INDEX_RANGE",
                 "A skin cluster or blend shape names a control point its geometry does not "
                 "have. modelgram's scene skips it.")
    weight = Code("FBX_CLUSTER_WEIGHT", W, "{what}: Weights[{at}] is {value} ({bad} weights "
                  "outside 0..1 or not finite)", "SKIN_WEIGHTS",
                  "A skin weight below 0, above 1 or not finite.")

    def found_in(self, context, records, objects) -> list:
        from modelgram.schemas.fbx.scene import _array
        by_key = {}
        for o in objects:
            by_key.setdefault(o[0], o)
        up: dict = {}
        for kind, child, parent, _, _ in _connections(records):
            if kind == "OO":
                up.setdefault(child, []).append(parent)

        def geometries(key, depth=0):
            """The mesh geometries a cluster (-> skin ->) or shape (-> channel -> blend
            shape ->) deforms."""
            found = []
            for p in up.get(key, []):
                o = by_key.get(p)
                if o is None:
                    continue
                if o[1] == "Geometry" and o[2] == "Mesh":
                    found.append(o)
                elif o[1] == "Deformer" and depth < 3:
                    found += geometries(p, depth + 1)
            return found
        out = []
        for key, tag, sub, name, obj, pointer in objects:
            shape = tag == "Geometry" and sub == "Shape"
            if not ((tag == "Deformer" and sub == "Cluster") or shape):
                continue
            what = _label("shape" if shape else "cluster", name, key)
            index_node, ip = _child(obj, "Indexes", pointer)
            other, op = _child(obj, "Vertices" if shape else "Weights", pointer)
            if index_node is None and other is None:
                continue
            index = _array(index_node, np.int64)
            values = _array(other, np.float64)
            rows = len(values) // 3 if shape else len(values)
            found = []
            if len(index) != rows:
                found.append(self.length(what=what, indexes=len(index), weights=rows,
                                         array="offsets" if shape else "Weights",
                                         path=ip or op, offset=_where(context, ip or op)))
            for g in geometries(key):
                count = len(_array(_child(g[4], "Vertices", g[5])[0], np.float64)) // 3
                bad = np.flatnonzero((index < 0) | (index >= count))
                if len(bad):
                    found.append(self.index(what=what, at=int(bad[0]), value=int(index[bad[0]]),
                                            geometry=g[3], count=count, bad=len(bad), path=ip,
                                            offset=_where(context, ip)))
                    break
            if not shape:
                with np.errstate(invalid="ignore"):
                    bad = np.flatnonzero(~((values >= 0) & (values <= 1)))
                if len(bad):
                    found.append(self.weight(what=what, at=int(bad[0]),
                                             value=float(values[bad[0]]), bad=len(bad),
                                             path=op, offset=_where(context, op)))
            out += found
        return out


class Curves(ObjectRule):
    """Animation curves: KeyTime and KeyValueFloat of one length, key times ascending, the
    key attributes covering the keys; 6.x takes' Key lists likewise (pass COUNTS)."""

    length = Code("FBX_CURVE_LENGTH", E, "{what}: {detail}", "COUNTS",
                  "An animation curve's KeyTime and KeyValueFloat differ in length (6.x: "
                  "KeyCount is not the number of keys in Key). modelgram's scene skips the "
                  "curve (6.x: reads the keys there are).")
    order = Code("FBX_CURVE_TIME_ORDER", E, "{what}: key time {at} ({value} ticks) comes "
                 "before the one ahead of it ({bad} such keys)", "COUNTS",
                 "Key times go backwards (46186158000 ticks a second); readers search them "
                 "as sorted. modelgram's scene skips the curve.")
    attributes = Code("FBX_CURVE_ATTRIBUTES", W, "{what}: {reason}", "COUNTS",
                      "KeyAttrFlags, KeyAttrDataFloat (4 a flag) and KeyAttrRefCount (keys a "
                      "flag, summing to the key count) disagree; keys past them take the "
                      "last attribute.")

    def found_in(self, context, records, objects) -> list:
        from modelgram.schemas.fbx.scene import _array
        out = []
        for key, tag, _, name, obj, pointer in objects:
            if tag != "AnimationCurve":
                continue
            what = _label("curve", name, key)
            times_node, tp = _child(obj, "KeyTime", pointer)
            times = _array(times_node, np.int64)
            values_node, vp = _child(obj, "KeyValueFloat", pointer)
            if values_node is None:
                values_node, vp = _child(obj, "KeyValueDouble", pointer)
            values = _array(values_node, np.float64)
            if len(times) != len(values):
                out.append(self.length(what=what, detail=f"{len(times)} key times, "
                                       f"{len(values)} values", path=vp or tp,
                                       offset=_where(context, vp or tp)))
            back = np.flatnonzero(np.diff(times) < 0) + 1
            if len(back):
                out.append(self.order(what=what, at=int(back[0]), value=int(times[back[0]]),
                                      bad=len(back), path=tp, offset=_where(context, tp)))
            flags = _array(_child(obj, "KeyAttrFlags", pointer)[0], np.int64)
            data = _array(_child(obj, "KeyAttrDataFloat", pointer)[0], np.float64)
            refs_node, rp = _child(obj, "KeyAttrRefCount", pointer)
            refs = _array(refs_node, np.int64)
            reason = None
            if len(flags) and len(refs) != len(flags):
                reason = f"{len(flags)} KeyAttrFlags, {len(refs)} KeyAttrRefCount"
            elif len(flags) and len(data) < 4 * len(flags):
                reason = f"{len(flags)} KeyAttrFlags, {len(data)} KeyAttrDataFloat (4 each)"
            elif len(flags) and int(refs.sum()) != len(times):
                reason = f"KeyAttrRefCount sums to {int(refs.sum())}, {len(times)} keys"
            if reason:
                p = rp or pointer
                out.append(self.attributes(what=what, reason=reason, path=p,
                                           offset=_where(context, p)))
        return out + self._takes(context, records)

    def _takes(self, context, records) -> list:
        from modelgram.schemas.fbx.anim import _legacy_keys, _value
        out = []
        stack = [(r, f"/records/{i}", "") for i, r in enumerate(records)
                 if r.get("name") == "Takes"]
        while stack:                           # every Channel holding a Key list
            node, pointer, label = stack.pop()
            for k, c in enumerate(node.get("children") or []):
                values = c.get("values") or []
                here = f"{label}/{_value(values[0])}" if values and c["name"] in (
                    "Take", "Model", "Channel") else label
                cp = f"{pointer}/children/{k}"
                if c.get("children"):
                    stack.append((c, cp, here))
                if c["name"] != "Key":
                    continue
                keys = _legacy_keys([_value(v) for v in values])
                count_node, _ = _child(node, "KeyCount", pointer)
                count = (count_node or {}).get("values") or []
                count = count[0][1] if count else None
                what = f"take channel {label.lstrip('/')!r}"
                if isinstance(keys, str):
                    if "ascending" in keys:
                        out.append(self.order(what=what, at=0, value=0, bad=1, path=cp,
                                              offset=_where(context, cp)))
                    continue
                if isinstance(count, int) and count != len(keys.times):
                    out.append(self.length(what=what, detail=f"KeyCount is {count}, Key holds "
                                           f"{len(keys.times)} keys", path=cp,
                                           offset=_where(context, cp)))
        return out


class BoolArrays(ObjectRule):
    """Bool arrays (`b`) hold only the values the grammar declares for them (fbx.py's
    `Packed(Int8ul, values=(0, 1))`; pass STRUCTURE)."""

    code = Code("FBX_BOOL_VALUE", W, "{name}[{at}] is {value}: a bool array holds 0 or 1 "
                "({bad} other values)", "STRUCTURE",
                "A bool array (type b: Hole, Smoothing, Visibility) holding other numbers "
                "(synthetic_integer_holes_7700_binary: holes 0 to 3). ufbx and modelgram read "
                "any non-zero as true.")

    def found_in(self, context, records, objects) -> list:
        from modelgram.schemas.fbx.fbx import property_types    # the grammar imports the rules
        low, high = property_types["b"].values
        out = []
        stack = [(r, f"/records/{i}") for i, r in enumerate(records)]
        while stack:
            node, pointer = stack.pop()
            for value in node.get("values") or []:
                if value[0] == "b" and isinstance(value[1], np.ndarray) and len(value[1]):
                    a = np.asarray(value[1]).astype(np.int64)
                    bad = np.flatnonzero((a < low) | (a > high))
                    if len(bad):
                        out.append(self.code(name=node["name"], at=int(bad[0]),
                                             value=int(a[bad[0]]), bad=len(bad), path=pointer,
                                             offset=_where(context, pointer)))
            stack += [(c, f"{pointer}/children/{k}")
                      for k, c in reversed(list(enumerate(node.get("children") or [])))]
        return out


OBJECT_RULES = (ObjectGraph(), GeometryIndices(), Deformers(), Curves(), BoolArrays())
