"""Differential check of the FBX node layer against ufbx's DOM (PyPI ufbx, `retain_dom`): for
every corpus file ufbx loads, our node tree (binary or ASCII) has ufbx's node names in
order, its children and its values; every file ufbx refuses, we refuse or report.

ufbx's DOM is ufbx's reading, not the file's bytes, so it is compared through what ufbx
does to it (each rule below names the case): its bindings show a string holding a NUL or no
UTF-8 as ''; it types arrays for its own use (a float32 KeyValueFloat as doubles, ASCII
arrays by name: `Normals: *3 {a: 0,0,1}` as doubles; an ASCII float32 value as the text's
double where we keep the float32 binary holds), keeps some as blobs (bool arrays as
one byte per element: Smoothing, Visibility, Hole; embedded content and BinaryData as blob
arrays) and joins a 6.x node's list of numbers into one array.

ufbx 0.0.5's bindings crash on free and on exit: the DOM is read in a child process that
frees nothing and leaves with os._exit (as tests/test_obj_scene.py does)."""

from __future__ import annotations

import importlib.util
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from modelgram.runtime import registry
from modelgram.runtime.errors import ModelgramError

from fbx_corpus import ALL, rel

UFBX_DOM = r"""
import json, os, sys
import ufbx
out, keep = {}, []
ARRAYS = {"ARRAY_I32": "as_int32_list", "ARRAY_I64": "as_int64_list",
          "ARRAY_F32": "as_float_list", "ARRAY_F64": "as_double_list"}
def node(n):
    keep.append(n)
    values = list(n.values); keep.append(values)
    d = {"name": n.name, "values": []}
    for v in values:
        keep.append(v)
        t = v.type.name
        if t == "NUMBER":
            d["values"].append(["n", v.value_int, v.value_float])
        elif t == "STRING":
            d["values"].append(["s", v.value_str])
        elif t == "BLOB":
            blob = v.value_blob; keep.append(blob)
            d["values"].append(["b", bytes(blob).hex()])
        elif t in ARRAYS:
            numbers = getattr(n, ARRAYS[t])(); keep.append(numbers)
            d["values"].append(["a", t, list(numbers)])
        else:
            d["values"].append(["a", t, None])
    children = list(n.children); keep.append(children)
    d["children"] = [node(c) for c in children]
    return d
for path in sys.argv[1:]:
    try:
        scene = ufbx.load_file(path, retain_dom=True)
    except Exception as e:
        out[path] = repr(e)
        continue
    keep.append(scene)
    root = scene.dom_root; keep.append(root)
    out[path] = node(root)
print(json.dumps(out), flush=True)
os._exit(0)
"""

BINARY_ARRAYS = {"i": {"ARRAY_I32"}, "l": {"ARRAY_I64"}, "d": {"ARRAY_F64"},
                 "f": {"ARRAY_F32", "ARRAY_F64"}}        # ufbx widens KeyValueFloat


@pytest.fixture(scope="module")
def dom() -> dict:
    if importlib.util.find_spec("ufbx") is None:
        pytest.skip("ufbx (PyPI) is not installed")
    run = subprocess.run([sys.executable, "-c", UFBX_DOM, *map(str, ALL)], capture_output=True,
                         text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    return json.loads(run.stdout)


def ours(path):
    raw = path.read_bytes()
    spec = registry.get("fbx" if raw.startswith(b"Kaydara FBX Binary  \0") else "fbx-ascii")
    return spec.parse(raw)


def shown(value: bytes) -> set[str]:
    """How ufbx's bindings may show a string: as it is; with a NUL, as '' (an object's
    `Name\x00\x01Class`) or with the NUL as U+FFFD (one inside a property's value); no UTF-8,
    as ''."""
    try:
        text = value.decode("utf-8")
    except UnicodeDecodeError:
        return {""}
    return {"", text.replace("\0", "\ufffd")} if "\0" in text else {text}


def numbers_equal(a, b) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.array_equal(a, b, equal_nan=True))


def value_problems(mine, theirs, binary: bool) -> list[str]:
    if len(theirs) == 1 and theirs[0][0] in "ab" and all(v[0] in "YCBZILFD" for v in mine):
        # 6.x: ufbx joins a node's numbers into one array (a Key's interpolation chars as
        # their codes: L 76), also a single one it knows for an array (Materials: 0); an
        # empty Content is an empty blob array
        numbers = [v[1][0] if v[0] == "C" else v[1] for v in mine]
        if theirs[0][0] == "b":                      # a 6.x list of bools: a byte a value
            return [] if bytes.fromhex(theirs[0][1]) == bytes(int(x != 0) for x in numbers) \
                else ["bools"]
        if theirs[0][2] is None:
            return [] if not numbers else [f"{len(numbers)} numbers, ufbx {theirs[0][1]}"]
        return [] if numbers_equal(numbers, theirs[0][2]) else \
            [f"numbers {str(numbers)[:60]} vs ufbx {str(theirs[0][2])[:60]}"]
    if len(mine) != len(theirs):
        return [f"{len(mine)} values, ufbx {len(theirs)}"]
    out = []
    for k, (a, b) in enumerate(zip(mine, theirs)):
        code, value = a[0], a[1]
        if isinstance(value, np.ndarray):
            if b[0] == "b":              # bools a byte an element; bytes (c) as they are
                ok = bytes.fromhex(b[1]) in ((value != 0).astype("u1").tobytes(),
                                             value.tobytes() if value.dtype.itemsize == 1 else b"")
            elif b[0] == "a" and b[2] is not None and not binary and code == "f":
                # ASCII's float32 arrays: ufbx keeps the text's doubles, or (KeyAttrDataFloat,
                # printed as the integers of the floats' bits) those integers
                ok = numbers_equal(value.view("<i4"), b[2]) if b[1] == "ARRAY_I32" else \
                    numbers_equal(value, np.float32(b[2]))
            elif b[0] == "a" and b[2] is not None:
                kinds = BINARY_ARRAYS.get(code, set()) if binary else \
                    {"ARRAY_I32", "ARRAY_I64", "ARRAY_F64", "ARRAY_F32"}
                ok = b[1] in kinds and numbers_equal(value, b[2])
            else:
                ok = False
        elif code in "SR":
            ok = (b[0] == "s" and b[1] in shown(value)) or \
                (b[0] == "b" and bytes.fromhex(b[1]) == value) or \
                (b[0] == "a" and b[1] == "ARRAY_BLOB")        # content, BinaryData
        elif code == "C":
            ok = (b[0] == "n" and b[1] == value[0]) or (b[0] == "s" and b[1] == value.decode("latin-1"))
        elif code in "FD":
            theirs_value = float(np.float32(b[2])) if code == "F" and not binary else b[2]
            ok = b[0] == "n" and (value == theirs_value or (math.isnan(value) and math.isnan(b[2])))
        else:
            ok = b[0] == "n" and value == b[1]
        if not ok:
            out.append(f"value {k}: {code} {str(value)[:40]} vs ufbx {str(b)[:60]}")
    return out


def tree_problems(records, root, binary: bool) -> list[str]:
    problems = []
    stack = [("", records, root["children"])]
    while stack:
        where, mine, theirs = stack.pop()
        if [r["name"] for r in mine] != [t["name"] for t in theirs]:
            problems.append(f"{where or '/'}: children {[r['name'] for r in mine][:6]} vs ufbx "
                            f"{[t['name'] for t in theirs][:6]}")
            continue
        for i, (a, b) in enumerate(zip(mine, theirs)):
            path = f"{where}/{a['name']}[{i}]"
            problems += [f"{path}: {p}" for p in value_problems(a["values"], b["values"], binary)]
            stack.append((path, a["children"] or [], b["children"]))
    return problems


@pytest.mark.parametrize("path", ALL, ids=rel)
def test_our_node_tree_is_ufbxs_dom(path, dom):
    theirs = dom[str(path)]
    if isinstance(theirs, str):                # ufbx refuses it: so do we, or we report why
        try:
            doc = ours(path)
        except ModelgramError:
            return
        import modelgram
        assert not modelgram.validate(path).ok, f"ufbx: {theirs}"
        return
    doc = ours(path)
    binary = doc.format == "fbx"
    problems = tree_problems(doc["records"], theirs, binary)
    assert not problems, "\n".join(problems[:20])


def test_ufbx_reads_most_of_the_corpus(dom):
    loaded = [p for p in ALL if not isinstance(dom[str(p)], str)]
    assert len(loaded) >= len(ALL) - 5
