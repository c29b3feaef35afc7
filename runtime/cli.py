"""The `modelgram` command line.

Exit codes: 0 success (for validate: no error finding remains), 1 validation errors, a
refused conversion, fuzz failures or `codes CODE` naming no code, 2 a file that cannot be read, an unknown format or code,
or wrong usage, 3 a bug in modelgram (a Python exception it did not turn into its own error:
"please report", the traceback with --debug). Heavy modules are imported by the command that
needs them, so `modelgram --help` stays fast.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

EXIT_OK, EXIT_FINDINGS, EXIT_USAGE, EXIT_BUG = 0, 1, 2, 3


class _Parser(argparse.ArgumentParser):
    def error(self, message):          # argparse exits 2 too; keep its usage line, drop noise
        self.print_usage(sys.stderr)
        print(f"modelgram: error: {message}", file=sys.stderr)
        sys.exit(EXIT_USAGE)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="modelgram", description="Read, write and validate classic 3D model "
                "formats losslessly (`modelgram formats` lists them).")
    p.add_argument("--version", action="version", version="modelgram 0.1.0")
    p.add_argument("--debug", action="store_true", help="print the traceback of a bug")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    s = sub.add_parser("formats", help="list the registered formats")
    s.add_argument("--json", action="store_true", help="one JSON object per format, in a list")

    s = sub.add_parser("info", help="format, version and scene counts of a file")
    s.add_argument("file", help="the model file")
    s.add_argument("--format", help="format id or extension, instead of detection")
    s.add_argument("--json", action="store_true", help="the counts as one JSON object")
    _input_options(s)

    s = sub.add_parser("validate", help="check files; exit 1 when an error remains")
    s.add_argument("files", nargs="+", metavar="FILE", help="the model files to check")
    s.add_argument("--format", help="format id or extension, instead of detection")
    s.add_argument("--json", action="store_true", help="one JSON report per file, in a list")
    s.add_argument("-q", "--quiet", action="store_true",
                   help="no progress bar (drawn only on a terminal, after 2 s)")
    s.add_argument("--profile", help="limit tiers to apply (see `modelgram formats`)")
    s.add_argument("--ignore", action="append", default=[], metavar="CODE",
                   help="leave out this code's findings; repeatable")
    s.add_argument("--only", action="append", default=[], metavar="CODE",
                   help="keep only this code's findings; repeatable")
    s.add_argument("--severity", action="append", default=[], metavar="CODE=LEVEL",
                   help="re-rate a code: error, warning or info")
    s.add_argument("--max", type=int, default=1000, metavar="N", help="keep at most N findings")
    s.add_argument("--schema", action="append", default=[], metavar="PATH",
                   help="an official XSD (or a folder holding it) to check XML formats "
                        "against, tried before the installed ones; repeatable")
    _input_options(s)

    s = sub.add_parser("codes", help="the catalogue of finding codes, or one code's entry")
    s.add_argument("code", nargs="?", metavar="CODE",
                   help="print this code's entry: severity, formats, meaning, spec note")
    s.add_argument("--format", help="only this format's codes (and the generic ones)")
    s.add_argument("--json", action="store_true", help="the codes (or the entry) as JSON")

    s = sub.add_parser("dump", help="the document as JSON")
    s.add_argument("file", help="the model file")
    s.add_argument("--format", help="format id or extension, instead of detection")
    s.add_argument("-o", "--output", help="write to this file instead of standard output")
    s.add_argument("--indent", type=int, default=None, metavar="N",
                   help="indent the JSON by N spaces (default: one line)")

    s = sub.add_parser("build", help="write a file from a `dump` (dump then build gives the same bytes)")
    s.add_argument("dump", metavar="DUMP.json", help="a file `modelgram dump` wrote")
    s.add_argument("-o", "--output", required=True,
                   help="the model file to write (its format is the dump's)")

    s = sub.add_parser("rewrite", help="parse and write back (byte-identical when untouched)")
    s.add_argument("input", help="the model file to read")
    s.add_argument("output", help="the file to write, in the same format")
    s.add_argument("--format", help="format id or extension, instead of detection")

    s = sub.add_parser("convert", help="convert through the scene model")
    s.add_argument("input", help="the model file to read")
    s.add_argument("output", help="the file to write; with {animation} in it, one file a "
                   "skeletal animation, {animation} replaced by its name")
    s.add_argument("--to", metavar="FORMAT", help="format id or extension (default: by OUTPUT's "
                   "extension), or a pair of them written together (`formats` names them)")
    s.add_argument("--from", dest="from_", metavar="FORMAT",
                   help="the input's format id or extension, instead of detection")
    s.add_argument("--profile", help="the limits the target is checked against before "
                   "writing ('format': the format's own, not an engine's; see `formats`)")
    s.add_argument("--mesh", default=None, metavar="merge|N|NAME",
                   help="the mesh (number or name) a target of one mesh writes alone "
                        "(default: merge, every mesh merged into one)")
    s.add_argument("--animation", default=None, metavar="NAME|N|all",
                   help="keep this animation alone (default: all; a target of one skeletal "
                        "animation a file then needs {animation} in OUTPUT, or a folder)")
    s.add_argument("--anim", action="append", default=[], metavar="FILE",
                   help="a file of skeletal animation to play on the input's skeleton "
                        "(bones matched by name); repeatable")
    s.add_argument("--fps", type=float, metavar="RATE", help="frames a second to bake "
                   "skeletal animations at, for targets of frames (default: each animation's)")
    s.add_argument("--apply", metavar="STEP,...", default="",
                   help="steps run on the scene first, in order: triangulate, weld, normals, "
                        "tangents, flip-v")
    s.add_argument("--up", metavar="[FROM:]AXIS", help="turn the scene so AXIS (x, y or z) is "
                   "up; FROM defaults to the file's own up axis where it says, else y")
    s.add_argument("--scale", type=float, metavar="K",
                   help="multiply every length (positions, bones, nodes, keyframes) by K")
    s.add_argument("--format-version", type=_format_version, metavar="N", dest="format_version",
                   help="the version of the target format to write, where its writer writes "
                        "several (its spec note names them; default: the writer's first): "
                        "a number (7500) or a dotted one (1.5)")
    s.add_argument("--report", metavar="FILE.json", help="write the plan as JSON")
    s.add_argument("-q", "--quiet", action="store_true",
                   help="no line for each feature converted or dropped")
    _input_options(s)

    s = sub.add_parser("fuzz", help="robustness campaign: truncations and random mutations")
    s.add_argument("files", nargs="+", metavar="FILE", help="the model files to mutate")
    s.add_argument("--mutations", type=int, default=10000, metavar="N",
                   help="random mutations of each file (default: 10000)")
    s.add_argument("--truncations", default="all", help="'all' or how many offsets to sample")
    s.add_argument("--seed", type=int, default=0, help="the random seed (the same seed, "
                   "the same inputs)")
    s.add_argument("--json", action="store_true", help="one JSON summary per file, in a list")
    s.add_argument("--save-failures", metavar="DIR", help="save inputs that fail here")
    s.add_argument("-q", "--quiet", action="store_true",
                   help="no progress bar (drawn only on a terminal, after 2 s)")

    s = sub.add_parser("fuzz-exporter", help="fuzz another tool's converter with generated "
                       "scenes; failures shrunk to minimal reproducers")
    s.add_argument("--from", dest="from_", required=True, metavar="FMT",
                   help="the format the tool reads (our writer makes its input)")
    s.add_argument("--to", required=True, metavar="FMT", help="the format the tool writes")
    s.add_argument("--cmd", required=True, help="the command, with {in} and {out}: "
                   "'assimp export {in} {out}'")
    s.add_argument("--equivalence", default="full",
                   choices=("surface", "faces", "attributes", "full"),
                   help="what must survive, within what the convert plan keeps (default: full)")
    s.add_argument("--ignore", action="append", default=[], metavar="CODE",
                   help="a validation code of the output that is not a failure (one found "
                        "already: to look past it), repeatable")
    _tool_fuzz_options(s)

    s = sub.add_parser("fuzz-importer", help="fuzz another tool's reader with generated and "
                       "mutated files")
    s.add_argument("--format", required=True, metavar="FMT", help="the format the tool reads")
    s.add_argument("--cmd", required=True, help="the command, with {in}: 'assimp info {in}'")
    s.add_argument("--mutate", nargs="*", default=None, metavar="CORPUS",
                   help="mutate generated files (always, with this option) and these files too")
    s.add_argument("--counts", metavar="REGEX", help="named groups (?P<faces>\\d+) the tool "
                   "prints, compared with our counts of a valid file (meshes, faces, vertices, "
                   "materials, ...)")
    _tool_fuzz_options(s)
    return p


def _tool_fuzz_options(s) -> None:
    s.add_argument("--examples", type=int, default=100, metavar="N",
                   help="scenes or files to try (default: 100), shrinking not counted")
    s.add_argument("--seed", type=int, default=0, help="the seed (the same seed, the same runs)")
    s.add_argument("--timeout", type=float, default=30, metavar="T",
                   help="seconds a run may take before it is a hang (default: 30)")
    s.add_argument("--out", default="fuzz-findings", metavar="DIR",
                   help="where reproducers go, a folder a kind of failure (default: fuzz-findings)")
    s.add_argument("--scene", action="append", default=[], metavar="KNOB=VALUE",
                   help="a knob of the scenes drawn (modelgram.fuzz.scenes: polygons=0, "
                        "uv_sets=4, long_names=200, ...), repeatable")
    s.add_argument("--tool-version", metavar="CMD",
                   help="a command printing the tool's version (default: its Debian package, "
                        "else PROGRAM --version)")
    s.add_argument("--json", action="store_true", help="the summary as JSON; no progress line")


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not args.command:
        parser.print_help()
        return EXIT_USAGE
    from modelgram.runtime.errors import ModelgramError
    try:
        return COMMANDS[args.command](args)
    except ModelgramError as e:
        print(f"modelgram: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        return EXIT_OK
    except Exception as e:                      # a bug: said as one, never a bare traceback
        if args.debug:
            import traceback
            traceback.print_exc()
        print(f"modelgram: internal error, please report it with the file: "
              f"{type(e).__name__}: {e}" + ("" if args.debug else " (--debug shows where)"),
              file=sys.stderr)
        return EXIT_BUG


# ---------------------------------------------------------------------------------------------

# the flags column of `modelgram formats`: letter, row key, what the legend says it means
FORMAT_FLAGS = (("r", "read", "reads it: info, validate, dump, rewrite"),
                ("w", "write", "writes it: build, rewrite"),
                ("v", "validate", "validates it with its own codes (`modelgram codes --format "
                                  "FORMAT`)"),
                ("s", "scene", "maps it to the scene model: info's scene counts, convert from "
                               "and to it (to it only where the mapping writes: --json "
                               "scene_write; without s: a companion other files name)"))


def cmd_formats(args) -> int:
    from modelgram.runtime import registry
    specs = registry.formats()
    rows = [{"id": s.id, "title": s.title, "extensions": list(s.extensions),
             "read": s.can_read, "write": s.can_write, "validate": s.can_validate,
             "scene": s.scene is not None, "scene_write": s.writes_scenes,
             "profiles": list(s.profiles), "default_profile": s.default_profile,
             "other_forms": [{"extension": f.extension, "title": f.title, "tool": f.tool}
                             for f in s.other_forms]}
            for s in specs]
    if args.json:
        print(json.dumps(rows, indent=2))
        return EXIT_OK
    table = [(r["id"], "".join(c if r[k] else "-" for c, k, _ in FORMAT_FLAGS),
              " ".join(r["extensions"]), r["title"],
              ", ".join(p + ("*" if p == r["default_profile"] else "") for p in r["profiles"]))
             for r in rows]
    heads = ("FORMAT", "FLAGS", "EXTENSIONS", "TITLE", "PROFILES")
    widths = [max(len(x) for x in column) for column in zip(heads, *table)]
    for line in (heads, *table):
        print("  ".join(x.ljust(w) for x, w in zip(line, widths)).rstrip())
    legend = [("FORMAT", "what --format, --to and --from take (an extension does too)")]
    legend += [("FLAGS" if i == 0 else "", f"{c}  {meaning}")
               for i, (c, _, meaning) in enumerate(FORMAT_FLAGS)]
    legend += [("", "-  the format lacks it"),
               ("PROFILES", "sets of limit tiers that `validate --profile` and `convert "
                            "--profile` apply (docs/CODES.md lists each); * the default")]
    legend += [("OTHER" if i == 0 else "", f"{form.extension}: {form.title}, not read; "
                + form.tool.format(source=f"x{form.extension}", target=f"x{s.extensions[0]}")
                + f" makes the {s.id} modelgram reads")
               for i, (s, form) in enumerate((s, f) for s in specs for f in s.other_forms)]
    print()
    for label, text in legend:
        print(f"{label:<10}{text}")
    return EXIT_OK


def _format_version(text: str):
    """A version as a writer takes it: an int where it is digits only (FBX's 7500), else the
    text (COLLADA's "1.5")."""
    return int(text) if text.isdigit() else text


def _input_options(parser) -> None:
    from modelgram.runtime.companions import DEFAULT_MAX_BYTES
    parser.add_argument("--allow-outside", action="store_true",
                        help="read files the model names outside its folder tree")
    parser.add_argument("--max-companion-bytes", type=int, default=DEFAULT_MAX_BYTES,
                        metavar="N", help="read no file the model names that is larger")
    parser.add_argument("--max-depth", type=int, default=None, metavar="N",
                        help="how deep XML elements may nest (default: the format's limit; "
                             "deeper is XML_TOO_DEEP)")


def _input_limits(args) -> dict:
    return {"allow_outside": args.allow_outside,
            "max_companion_bytes": args.max_companion_bytes, "max_depth": args.max_depth}


def cmd_info(args) -> int:
    from modelgram.runtime import api
    from modelgram.runtime.catalogue import Severity
    from modelgram.runtime.errors import ModelgramError
    from modelgram.runtime.wording import counted

    doc = api.read(args.file, args.format, **_input_limits(args))
    spec = doc.spec
    info = {"file": args.file, "format": spec.id, "title": spec.title}
    if "version" in doc:
        info["version"] = doc["version"]
    if spec.scene is None:          # a format read at its own level only: nothing broken
        info["scene"] = "none: the format has no scene mapping yet"
    else:
        try:
            scene = spec.scene_module().to_scene(doc)
            info.update(scene.counts())
            _say_unread(scene)
        except ModelgramError as e:
            info["scene_error"] = str(e)
    # the format's own counts: every num_* header field, without the prefix
    info.update({k[4:]: int(v) for k, v in doc.data.items() if k.startswith("num_")})
    info["bytes"] = doc.meta.get("size")
    errors = [f for f in doc.meta.get("findings", ()) if f.severity == Severity.ERROR]
    if errors:                      # what the read itself found; `validate` checks the rest
        info["errors"] = len(errors)
    if args.json:
        print(json.dumps(info, indent=2))
    else:
        width = max(len(k) for k in info)
        for k, v in info.items():
            print(f"{k + ':':<{width + 1}} {v}")
    if errors or "scene_error" in info:
        first = errors[0].message if errors else info["scene_error"]
        print(f"modelgram: {args.file} is broken: {first}"
              + (f" (and {counted(len(errors) - 1, 'more error')}; `modelgram validate` lists them)"
                 if len(errors) > 1 else ""), file=sys.stderr)
        return EXIT_FINDINGS
    return EXIT_OK


def _say_unread(scene) -> None:
    from modelgram.runtime.companions import UNREAD
    for line in scene.metadata.get(UNREAD, ()):
        print(f"modelgram: warning: {line}", file=sys.stderr)


def cmd_validate(args) -> int:
    from modelgram.runtime.catalogue import Severity
    from modelgram.runtime.validate import validate

    overrides = {}
    for item in args.severity:
        code, sep, level = item.partition("=")
        if not sep:
            raise _usage(f"--severity takes CODE=LEVEL, not {item!r}")
        try:
            overrides[code] = Severity.parse(level)
        except ValueError as e:
            raise _usage(str(e)) from None
    if args.max < 1:
        raise _usage("--max must be at least 1")
    from modelgram.runtime.catalogue import all_codes
    known = all_codes()
    unknown = [c for c in (*args.only, *args.ignore, *overrides) if c not in known]
    if unknown:
        raise _usage(f"no such code: {', '.join(unknown)} (`modelgram codes` lists them)")
    _codes_of_each_file(args.files, args.format, [*args.only, *args.ignore, *overrides])
    from modelgram.runtime.progress import Progress
    reports = []
    with Progress("validate", len(args.files), enabled=not args.quiet) as bar:
        for f in args.files:                    # a bar for big files or many
            bar.advance(0, Path(f).name)
            reports.append(validate(f, format=args.format, profile=args.profile,
                                    ignore=args.ignore, only=args.only, severity=overrides,
                                    max_findings=args.max, schema=args.schema,
                                    **_input_limits(args)))
            bar.advance()
    if args.json:
        print(json.dumps([r.to_json() for r in reports], indent=2))
    else:
        for r in reports:
            print(r.to_text())
    unreadable = {"IO_UNREADABLE", "FORMAT_UNKNOWN"}
    if any(unreadable & set(r.codes()) for r in reports):
        return EXIT_USAGE
    return EXIT_OK if all(r.ok for r in reports) else EXIT_FINDINGS


def _codes_of_each_file(files, format, asked) -> None:
    """A code asked for (--only, --ignore, --severity) that a file's format never reports is
    a usage error, naming whose code it is: it would filter nothing, silently."""
    from modelgram.runtime import catalogue, registry
    from modelgram.runtime.errors import ModelgramError
    from modelgram.runtime.registry import HEAD

    generic = {c.code for c in catalogue.GENERIC}
    for f in files if asked else ():
        try:
            with open(f, "rb") as stream:
                spec = registry.get(format) if format else registry.detect(stream.read(HEAD), str(f))
        except (OSError, ModelgramError):
            continue                            # validate reports the file itself
        theirs = generic | {c.code for c in spec.codes}
        foreign = [c for c in asked if c not in theirs]
        if foreign:
            whose = "; ".join(f"{c} is {', '.join(s.id for s in catalogue.formats_of(c))}'s"
                              for c in foreign)
            raise _usage(f"{f} is {spec.id}, which never reports {', '.join(foreign)} ({whose})")


def cmd_codes(args) -> int:
    from modelgram.runtime import catalogue, registry

    codes = list(catalogue.GENERIC)
    specs = [registry.get(args.format)] if args.format else registry.formats()
    for spec in specs:
        codes += [c for c in spec.codes if c not in codes]
    if args.code is not None:
        return _code_entry(args, codes)
    if args.json:
        print(json.dumps([{"code": c.code, "severity": str(c.severity), "pass": c.pass_name,
                           "message": c.message, "doc": c.doc} for c in codes], indent=2))
    else:
        for c in codes:
            print(f"{c.code:<32} {str(c.severity):<8} {c.pass_name:<12} {c.doc}")
    return EXIT_OK


def _code_entry(args, codes) -> int:
    """One code's entry; exit 1, with the codes spelt like it, for a code not in `codes`."""
    from modelgram.runtime import catalogue

    key = args.code.strip().upper()
    found = next((c for c in codes if c.code == key), None)
    if found is None:
        scope = f" of {args.format} (or generic)" if args.format else ""
        if key in catalogue.all_codes():
            hint = f": it is a code of {', '.join(s.id for s in catalogue.formats_of(key))}"
        else:
            near = catalogue.close_codes(key)
            hint = f"; did you mean {', '.join(near)}?" if near else ""
        print(f"modelgram: error: no code {args.code!r}{scope}{hint} "
              f"(`modelgram codes` lists them)", file=sys.stderr)
        return EXIT_FINDINGS
    owners = catalogue.formats_of(found.code)
    notes = _note_mentions(found.code, [s.spec_note for s in owners])
    entry = {"code": found.code, "severity": str(found.severity), "pass": found.pass_name,
             "formats": [s.id for s in owners] or ["every format (generic)"],
             "message": found.message, "doc": found.doc,
             "spec_notes": sorted({s.spec_note for s in owners if s.spec_note}
                                  or {m["file"] for m in notes}),
             "mentions": notes}
    if args.json:
        print(json.dumps(entry, indent=2))
        return EXIT_OK
    print(found.code)
    for label, value in (("severity", entry["severity"]), ("pass", entry["pass"]),
                         ("formats", ", ".join(entry["formats"])),
                         ("message", found.message), ("meaning", found.doc),
                         ("spec note", ", ".join(entry["spec_notes"]) or "-")):
        print(f"  {label + ':':<10} {value}")
    for m in notes:
        print(f"    {m['file']}:{m['line']}: {m['text']}")
    return EXIT_OK


def _note_mentions(code: str, notes: list[str], limit: int = 5) -> list[dict]:
    """Lines of the spec notes naming `code` (every note for a generic code), first `limit`."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    paths = dict.fromkeys(n for n in notes if n) or \
        dict.fromkeys(str(p.relative_to(root)) for p in sorted(root.glob("spec_notes/*.md")))
    out = []
    for note in paths:
        try:
            text = (root / note).read_text(encoding="utf-8")
        except OSError:                         # an install without the notes: the path alone
            continue
        for number, line in enumerate(text.splitlines(), 1):
            if f"`{code}`" in line or code in line.split():
                out.append({"file": note, "line": number, "text": _shorten(line.strip())})
                if len(out) == limit:
                    return out
    return out


def _shorten(text: str, width: int = 160) -> str:
    return text if len(text) <= width else text[:width - 3] + "..."


def cmd_dump(args) -> int:
    from modelgram.runtime import api, jsonio

    text = jsonio.dumps(api.read(args.file, args.format), indent=args.indent)
    if args.output:
        api.write_atomic(args.output, text.encode())
    else:
        sys.stdout.write(text + "\n")
    return EXIT_OK


def cmd_build(args) -> int:
    from modelgram.runtime import api, jsonio

    doc = jsonio.loads(api.read_bytes(args.dump).decode("utf-8", "replace"))
    api.write(doc, args.output)
    return EXIT_OK


def cmd_rewrite(args) -> int:
    from modelgram.runtime import api

    api.write(api.read(args.input, args.format), args.output)
    return EXIT_OK


def cmd_convert(args) -> int:
    """Plan, say what changes (stderr), then write; an error in the plan or a limit the
    writer checks writes nothing and exits 1."""
    from modelgram.runtime import api, registry
    from modelgram.runtime.convert import ConversionError
    from modelgram.runtime.errors import LimitError

    target = (args.to if args.to in registry.pairs() else registry.get(args.to).id) \
        if args.to else None
    warn = None if args.quiet else (lambda line: print(f"modelgram: {line}", file=sys.stderr))
    try:
        api.convert(args.input, args.output, target, from_format=args.from_, anims=args.anim,
                    profile=args.profile, mesh=args.mesh, animation=args.animation,
                    rate=args.fps, report=args.report,
                    apply=[p.strip() for p in args.apply.split(",") if p.strip()],
                    up=args.up, scale=args.scale, version=args.format_version,
                    warn=warn, progress=not args.quiet,
                    **_input_limits(args))
    except ConversionError as e:
        for item in e.plan.errors:
            print(f"modelgram: error: {item.message}", file=sys.stderr)
        return EXIT_FINDINGS
    except LimitError as e:
        print(f"modelgram: error: {e}", file=sys.stderr)
        for f in e.findings:
            print(f"  {f.severity}: {f.code}: {f.message}", file=sys.stderr)
        return EXIT_FINDINGS
    return EXIT_OK


def cmd_fuzz(args) -> int:
    from modelgram.fuzz import campaign

    argv = [*args.files, "--mutations", str(args.mutations), "--truncations", args.truncations,
            "--seed", str(args.seed)]
    if args.json:
        argv.append("--json")
    if args.save_failures:
        argv += ["--save-failures", args.save_failures]
    if args.quiet:
        argv.append("--quiet")
    return campaign.main(argv)


def _knobs(pairs: list[str]) -> dict:
    out = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep:
            raise _usage(f"--scene {pair}: KNOB=VALUE")
        low = value.lower()
        out[key.strip()] = (low == "true") if low in ("true", "false") else \
            (value if not value.lstrip("-").isdigit() else int(value))
    return out


def cmd_fuzz_exporter(args) -> int:
    from modelgram.fuzz import tools
    from modelgram.runtime import registry
    source, target = registry.get(args.from_).id, registry.get(args.to).id
    strategy = tools.default_scenes(source, target, **_knobs(args.scene))
    summary = tools.fuzz_exporter(args.cmd, source, target, examples=args.examples,
                                  seed=args.seed, timeout=args.timeout, out=args.out,
                                  equivalence=args.equivalence, strategy=strategy,
                                  progress=not args.json, version=args.tool_version,
                                  ignore=tuple(args.ignore))
    return tools.print_summary(summary, args.json)


def cmd_fuzz_importer(args) -> int:
    from modelgram.fuzz import tools
    from modelgram.runtime import registry
    summary = tools.fuzz_importer(args.cmd, registry.get(args.format).id,
                                  examples=args.examples, seed=args.seed, timeout=args.timeout,
                                  out=args.out, corpus=args.mutate or (),
                                  counts_pattern=args.counts, mutate=args.mutate is not None,
                                  progress=not args.json, version=args.tool_version,
                                  **_knobs(args.scene))
    return tools.print_summary(summary, args.json)


def _usage(message: str):
    from modelgram.runtime.errors import ModelgramError
    return ModelgramError(message)


COMMANDS = {"formats": cmd_formats, "info": cmd_info, "validate": cmd_validate,
            "codes": cmd_codes, "dump": cmd_dump, "build": cmd_build, "rewrite": cmd_rewrite,
            "convert": cmd_convert, "fuzz": cmd_fuzz, "fuzz-exporter": cmd_fuzz_exporter,
            "fuzz-importer": cmd_fuzz_importer}


if __name__ == "__main__":
    sys.exit(main())
