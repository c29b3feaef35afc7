"""The forms of OBJ and MTL statements, as the lines engine reads them: how an element's
corners are written (`v`, `v/vt`, `v//vn`, `v/vt/vn`), and the argument readers a Statement
names as its `args`: OBJ's smoothing group, MTL's colours and texture maps.
Sources: the OBJ spec, "B1. Object Files (.obj)"; "Material Library File (.mtl)"; ufbx
`ufbxi_obj_parse_mtl_map` (file names with spaces). Facts and decisions: spec_notes/obj.md.
"""

from __future__ import annotations

from typing import Any

from modelgram.runtime.lines import CornerSyntax, Problem, read_integer
from modelgram.runtime.textual import number

# a corner's slots: v (position), vt (texture), vn (normal); the form names the slots present
CORNERS = CornerSyntax("/", {"v": (0,), "v/vt": (0, 1), "v//vn": (0, 2), "v/vt/vn": (0, 1, 2)})
FORM_SLOTS = CORNERS.forms
FORMS = CORNERS.names
present_slots = CORNERS.present


def smoothing_group(grammar, stmt, args: str, tokens) -> tuple[Any, list]:
    """`s n` or `s off` (0: no smoothing group)."""
    return read_integer(stmt, tokens, "group number or off", {"off": 0})


def color(grammar, stmt, args: str, tokens) -> tuple[Any, list]:
    """`r [g b]` (g, b default to r), `spectral file [factor]` or `xyz x [y z]`."""
    problems: list = []
    if not tokens:
        problems.append(Problem(0, f"{stmt.keyword} needs r g b, spectral or xyz values"))
        return None, problems
    head, at = tokens[0]
    if head == "spectral":
        if not 2 <= len(tokens) <= 3 or (len(tokens) == 3 and number(tokens[2][0]) is None):
            problems.append(Problem(at, f"{stmt.keyword} spectral takes a file name and an "
                                        "optional factor"))
        return {"spectral": tokens[1][0] if len(tokens) > 1 else None,
                "factor": number(tokens[2][0]) if len(tokens) > 2 else 1.0}, problems
    space = "rgb"
    if head == "xyz":
        space, tokens = "xyz", tokens[1:]
    values = [number(t) for t, _ in tokens]
    for (t, a), v in zip(tokens, values):
        if v is None:
            problems.append(Problem(a, f"{stmt.keyword}: {t!r} is not a number"))
    if len(values) not in (1, 3):
        problems.append(Problem(0, f"{stmt.keyword} takes 1 or 3 numbers, not {len(values)}"))
    if len(values) == 1:
        values = values * 3
    return {space: tuple(values[:3])}, problems


def texture_map(grammar, stmt, args: str, tokens) -> tuple[Any, list]:
    """Options (`-o u v w`, `-clamp on` ...) then the file name: the rest of the line, so that
    paths may hold spaces (ufbx's reading); options after the name are taken too."""
    problems: list = []
    options: dict[str, list[str]] = {}
    known = grammar.options
    k = 0

    def take_option(k):
        name, at = tokens[k]
        low, high = known.get(name, (0, 0))
        values = []
        j = k + 1
        while j < len(tokens) and len(values) < high and (
                len(values) < low or number(tokens[j][0]) is not None):
            values.append(tokens[j][0])
            j += 1
        if name not in known:
            # an unknown option: its values are the tokens up to the next option, but never
            # the last token, the file name
            while j < len(tokens) - 1 and not tokens[j][0].startswith("-"):
                values.append(tokens[j][0])
                j += 1
            problems.append(Problem(at, f"{stmt.keyword}: unknown option {name}",
                                    unknown_option=True))
        elif len(values) < low:
            problems.append(Problem(at, f"{stmt.keyword}: option {name} needs {low} value(s)"))
        options[name] = values
        return j

    while k < len(tokens) - 1 and tokens[k][0].startswith("-") and number(tokens[k][0]) is None:
        k = take_option(k)
    if k == len(tokens) - 1 and tokens[k][0] in known:     # "-s" alone: an option, no file
        k = take_option(k)
    if k >= len(tokens):
        problems.append(Problem(tokens[-1][1] if tokens else 0, f"{stmt.keyword} names no file"))
        return {"options": options, "file": None}, problems
    rest = tokens[k:]
    end = len(rest)
    for j in range(1, len(rest)):          # "file.jpg -bm 1.5": an option after the name
        if rest[j][0] in known:
            end = j
            break
    file_start = rest[0][1]
    file_end = rest[end - 1][1] + len(rest[end - 1][0])
    j = k + end
    while j < len(tokens):
        j = take_option(j)
    return {"options": options, "file": args[file_start:file_end]}, problems
