"""Validation: collect every finding of a file, then apply the user's settings.

Order: read the bytes, detect the format, parse (an unreadable stream is one fatal
STRUCT_UNREADABLE finding with its location), the engine's structural findings, then the
format's rules under the selected profile. Settings: `ignore` / `only` codes, severity
overrides per code, and a cap on how many findings are kept (`truncated` says so).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Mapping

from modelgram.runtime.catalogue import Finding, Severity, code
from modelgram.runtime.document import FROZEN
from modelgram.runtime.companions import DEFAULT_MAX_BYTES, META, granted
from modelgram.runtime.errors import FormatNotFound, LimitError, ModelgramError
from modelgram.runtime.wording import counted


@dataclass
class Report:
    file: str | None
    format: str | None
    profile: str | None
    findings: list[Finding] = field(default_factory=list)
    truncated: bool = False
    total: int = 0          # findings before the cap
    # errors and warnings before the cap: the verdict is the file's, not the listing's
    counted: tuple[int, int] | None = None

    @property
    def errors(self) -> int:
        if self.counted is not None:
            return self.counted[0]
        return sum(f.severity == Severity.ERROR for f in self.findings)

    @property
    def warnings(self) -> int:
        if self.counted is not None:
            return self.counted[1]
        return sum(f.severity == Severity.WARNING for f in self.findings)

    @property
    def ok(self) -> bool:
        return self.errors == 0

    def codes(self) -> list[str]:
        return [f.code for f in self.findings]

    def to_json(self) -> dict:
        return {"file": self.file, "format": self.format, "profile": self.profile,
                "ok": self.ok, "errors": self.errors, "warnings": self.warnings,
                "total": self.total, "truncated": self.truncated,
                "findings": [f.to_json() for f in self.findings]}

    def to_text(self) -> str:
        lines = []
        name = self.file or "<bytes>"
        for f in self.findings:
            loc = f.location()
            where = f"{name}:{loc}" if loc else name
            count = f" (x{f.count})" if f.count > 1 else ""
            lines.append(f"{where}: {f.severity}: {f.code}: {f.message}{count}"
                         + (f" [{f.path}]" if f.path else ""))
        verdict = "ok" if self.ok else "FAILED"
        more = f", {self.total - len(self.findings)} more not shown" if self.truncated else ""
        lines.append(f"{name}: {verdict} ({self.format or '?'}, profile {self.profile or '-'}): "
                     f"{counted(self.errors, 'error')}, {counted(self.warnings, 'warning')}{more}")
        return "\n".join(lines)


@dataclass(frozen=True)
class Settings:
    profile: str | None = None
    ignore: frozenset[str] = frozenset()
    only: frozenset[str] = frozenset()
    severity: Mapping[str, Severity] = field(default_factory=dict)
    max_findings: int = 1000
    allow_outside: bool = False                     # companion files outside the model's tree
    max_companion_bytes: int = DEFAULT_MAX_BYTES
    max_depth: int | None = None                    # XML nesting; None: the format's own
    schemas: tuple[str, ...] = ()                   # XSD files or folders to validate XML by

    def keeps(self, f: Finding) -> bool:
        return self.keeps_code(f.code)

    def keeps_code(self, name: str) -> bool:
        if self.only and name not in self.only:
            return False
        return name not in self.ignore


def validate(source, *, format: str | None = None, profile: str | None = None,
             ignore: Iterable[str] = (), only: Iterable[str] = (),
             severity: Mapping[str, str | Severity] | None = None,
             max_findings: int = 1000, allow_outside: bool = False,
             max_companion_bytes: int = DEFAULT_MAX_BYTES,
             max_depth: int | None = None, schema=None) -> Report:
    """Validate a file path, bytes, or a Document. Never raises for bad content. Companion
    files and nesting are read as api.read reads them (`allow_outside`, `max_companion_bytes`,
    `max_depth`). `schema`: a path (or several) to an XSD or a folder holding one, tried
    first by a format that validates against an official XSD found at run time."""
    from modelgram.runtime import registry
    from modelgram.runtime.document import Document
    from modelgram.runtime.registry import HEAD

    sev = {k: v if isinstance(v, Severity) else Severity.parse(v) for k, v in (severity or {}).items()}
    schemas = (str(schema),) if isinstance(schema, (str, Path)) else tuple(map(str, schema or ()))
    settings = Settings(profile, frozenset(ignore), frozenset(only), sev, max(1, max_findings),
                        allow_outside, max_companion_bytes, max_depth, schemas)
    origin = None           # the file a document came from: rules may look beside it
    if isinstance(source, Document):
        origin = source.meta.get("source")
        # judged as the file it would write: derived fields and offsets are then real
        format = format or source.format
        try:
            source = source.spec.build(source)
        except ModelgramError as e:
            return _finish(Report(None, source.format, profile),
                           [code("DOCUMENT_UNBUILDABLE")(reason=e.message, path=e.path)], settings)
    name = None
    if isinstance(source, (bytes, bytearray, memoryview)):
        data = bytes(source)
    else:
        name = str(source)
        try:
            data = Path(source).read_bytes()
        except (OSError, ValueError) as e:
            return _finish(Report(name, None, profile),
                           [code("IO_UNREADABLE")(reason=getattr(e, "strerror", None) or str(e))],
                           settings)
    try:
        spec = registry.get(format) if format else registry.detect(data[:HEAD], name)
    except FormatNotFound as e:
        return _finish(Report(name, None, profile), [code("FORMAT_UNKNOWN")(reason=e.message)],
                       settings)
    try:
        doc = spec.parse(data, max_depth=settings.max_depth, name=name)
    except ModelgramError as e:
        return _finish(Report(name, spec.id, profile or spec.default_profile),
                       [code(getattr(e, "code", "STRUCT_UNREADABLE"))(
                           reason=e.message, path=e.path, offset=e.offset,
                                                  line=e.line, column=e.column)], settings)
    if name is not None or origin:      # rules that check files beside it resolve from here
        doc.meta["source"] = name if name is not None else origin
        doc.meta[META] = granted(doc.meta["source"], settings.allow_outside,
                                 settings.max_companion_bytes, settings.max_depth)
    raw = list(doc.meta.get("findings", []))
    profile = profile or spec.default_profile
    if profile not in spec.profiles:
        raise ModelgramError(f"{spec.id} has no profile {profile!r} "
                             f"(it has {', '.join(spec.profiles)})")
    found, unlisted = run_rules(spec, doc, spec.profiles[profile], settings)
    return _finish(Report(name, spec.id, profile), raw + found, settings, unlisted)


def as_written(spec, doc, profile: str, subject: str = "the scene"):
    """The document as its file will hold it (built and read again: counts and offsets
    included), which is what rules check; LimitError with the findings, naming the first
    errors, when the profile's rules find any. Writers call it before anything is written."""
    doc = spec.parse(spec.build(doc))
    findings, _ = run_rules(spec, doc, spec.profiles[profile])
    errors = [f for f in findings if f.severity == Severity.ERROR]
    if errors:
        more = f"; and {len(errors) - 3} more" if len(errors) > 3 else ""
        raise LimitError(f"{subject} does not fit {spec.id} (profile {profile}): "
                         + "; ".join(f.message for f in errors[:3]) + more, findings=findings,
                         path=errors[0].path)
    return doc


def run_rules(spec, doc, tiers, settings: Settings | None = None) -> tuple[list[Finding], int]:
    """The rules' findings, each rule listing at most the cap; and how many it left unlisted
    (counted, never materialised: a file with a million bad indices stays cheap)."""
    from modelgram.runtime.rules import Context, code_table

    settings = settings or Settings()
    engine = spec.engine_module()
    doc = engine.complete(spec.grammar, doc)
    locate = engine.locator(spec.grammar, doc)
    context = Context(doc, spec, tiers, locate, settings.max_findings, settings.schemas)
    out: list[Finding] = []
    unlisted = 0
    # the document is complete and no rule edits it: an engine need not check that again
    # for each rule (a deep comparison of its data); the mark goes when the rules are done
    marked = FROZEN not in doc.meta
    doc.meta[FROZEN] = True
    try:
        for rule in (*spec.limits, *spec.rules):
            if not any(settings.keeps_code(c) for c in code_table(rule)):
                continue
            found, total = rule.findings(context)
            out += found
            if found and settings.keeps(found[-1]):
                unlisted += total - len(found)
    finally:
        if marked:
            doc.meta.pop(FROZEN, None)
    return out, unlisted


def _finish(report: Report, raw: list[Finding], settings: Settings, unlisted: int = 0) -> Report:
    kept = []
    for f in raw:
        if not settings.keeps(f):
            continue
        if f.code in settings.severity:
            f.severity = settings.severity[f.code]
        kept.append(f)
    report.total = sum(f.count for f in kept) + unlisted
    report.truncated = unlisted > 0
    report.counted = (sum(f.severity == Severity.ERROR for f in kept),
                      sum(f.severity == Severity.WARNING for f in kept))
    if len(kept) > settings.max_findings:
        report.truncated = True
        kept = kept[:settings.max_findings]
    report.findings = kept
    return report
