"""FBX's own rules at the node layer: the header's version in the range readers know."""

from __future__ import annotations

from dataclasses import dataclass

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
