"""md5's links across files: an md5anim plays on an md5mesh only when their joints agree.

The codes it emits (MD5ANIM_MESH_*) are declared with md5anim's grammar (schemas/md5/md5anim.py).
"""

from __future__ import annotations

import numpy as np

from modelgram.runtime.catalogue import Finding, code
from modelgram.runtime.document import Document
from modelgram.runtime.errors import ModelgramError


def _document(source, fmt: str) -> Document:
    if isinstance(source, Document):
        doc = source
    else:
        from modelgram.runtime.api import read
        doc = read(source, fmt)
    if doc.format != fmt:
        raise ModelgramError(f"expected an {fmt} document, got {doc.format}")
    return doc


def check_anim_against_mesh(anim, mesh) -> list[Finding]:
    """Findings where an md5anim cannot play on an md5mesh, as Doom 3's
    idMD5Anim::CheckModelHierarchy refuses it: a different number of joints
    (MD5ANIM_MESH_JOINT_COUNT), and joint by joint a different name (MD5ANIM_MESH_JOINT_NAME)
    or parent (MD5ANIM_MESH_JOINT_PARENT). Each at the animation's line:column. `anim` and
    `mesh` are Documents or paths."""
    anim, mesh = _document(anim, "md5anim"), _document(mesh, "md5mesh")
    spec = anim.spec
    engine = spec.engine_module()
    anim = engine.complete(spec.grammar, anim)
    locate = engine.locator(spec.grammar, anim)
    h, j = anim["hierarchy"], mesh["joints"]
    out = []
    if len(h) != len(j):
        out.append(code("MD5ANIM_MESH_JOINT_COUNT")(value=len(h), expected=len(j), path="/num_joints",
                                                    offset=locate("", None, "num_joints", 0)))
    n = min(len(h), len(j))
    names_h, names_j = h["name"][:n].tolist(), j["name"][:n].tolist()
    for i in np.flatnonzero(np.array(names_h, object) != np.array(names_j, object)):
        i = int(i)
        out.append(code("MD5ANIM_MESH_JOINT_NAME")(
            field=f"hierarchy.{i}.name", value=names_h[i], expected=names_j[i], index=i,
            path=f"/hierarchy/{i}/name", offset=locate("", "hierarchy", i, 0)))
    ph = np.where(h["parent"][:n] < 0, -1, h["parent"][:n])
    pj = np.where(j["parent"][:n] < 0, -1, j["parent"][:n])
    for i in np.flatnonzero(ph != pj):
        i = int(i)
        out.append(code("MD5ANIM_MESH_JOINT_PARENT")(
            field=f"hierarchy.{i}.parent", value=int(ph[i]), expected=int(pj[i]), index=i,
            path=f"/hierarchy/{i}/parent", offset=locate("", "hierarchy", i, 0)))
    return out
