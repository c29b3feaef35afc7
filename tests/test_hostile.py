"""The hostile-input campaign (fuzz/hostile.py): its mutations, its worker's verdicts, every
input it ever saved under fuzz/regressions/, and a seeded sample of the corpus (the full run
is `make fuzz-hostile`)."""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from modelgram.fuzz import hostile
from modelgram.runtime import registry

from conftest import CORPUS, REPO

REGRESSIONS = REPO / "fuzz" / "regressions"
SAVED = sorted(p for p in REGRESSIONS.glob("*") if p.suffix != ".json") if REGRESSIONS.exists() else []


def one_file_per_format() -> list[Path]:
    chosen = {}
    for path in sorted(CORPUS.rglob("*")):
        if not path.is_file() or "broken" in path.parts or path.stat().st_size > 1 << 20:
            continue
        try:
            fmt = registry.detect(path.read_bytes()[:4096], path.name).id
        except Exception:
            continue
        chosen.setdefault(fmt, path)
    return sorted(chosen.values())


@pytest.fixture(scope="module")
def worker():
    w = hostile.Worker()
    yield w
    w.close()


def test_mutations_are_seeded_and_each_kind_changes_the_input():
    data = (CORPUS / "md5" / "katsbits_bob" / "Bob.md5anim").read_bytes()[:4000]
    first = [hostile.mutate(random.Random(7), data) for _ in range(3)]
    again = [hostile.mutate(random.Random(7), data) for _ in range(3)]
    assert first == again
    rng = random.Random(1)
    for kind in hostile._MUTATORS:
        how, mutated = kind(rng, data)
        assert mutated != data, how
    xml = b"<mesh><submeshes><submesh/></submeshes></mesh>"
    how, deep = hostile._deepen(random.Random(3), xml)
    assert deep.count(b"<x>") >= 100 and deep.count(b"<x>") == deep.count(b"</x>")


def test_the_worker_tells_good_input_from_a_timeout(worker, tmp_path):
    path = CORPUS / "md2" / "assimp" / "faerie.md2"
    assert worker.check(path, "md2") == {"outcome": hostile.GOOD}
    assert worker.check(path, "md2", timeout=0.0)["outcome"] == "timeout"
    assert worker.check(path, "md2") == {"outcome": hostile.GOOD}       # a new worker


@pytest.mark.parametrize("path", SAVED, ids=lambda p: p.name)
def test_saved_hostile_inputs_get_findings_or_a_located_error(worker, path):
    assert worker.check(path, None)["outcome"] == hostile.GOOD


def test_a_seeded_sample_of_the_corpus_gets_findings_or_located_errors(tmp_path):
    files = one_file_per_format()
    assert len({registry.detect(p.read_bytes()[:4096], p.name).id for p in files}) >= 8
    tallies, failures = hostile.run(files, inputs=6, seed=11, save=tmp_path)
    assert sum(t.inputs for t in tallies.values()) == 6 * len(files)
    assert not failures, "\n".join(f"{f.outcome}: {f.source}: {f.how}: {f.detail}"
                                   for f in failures)


def test_a_formats_inputs_are_spread_over_its_files_and_the_same_for_any_number_of_workers():
    files = sorted((CORPUS / "md2").rglob("*.md2"))[:2] + [CORPUS / "md5" / "katsbits_bob" / "Bob.md5anim"]
    assert [(p.name, f, n) for p, f, n in hostile.shares(files, 5)] == [
        (files[0].name, "md2", 3), (files[1].name, "md2", 2), ("Bob.md5anim", "md5anim", 5)]
    runs = [hostile.run(files[:1], inputs=4, seed=3, jobs=j) for j in (1, 2)]
    assert [{f: (t.inputs, t.good) for f, t in tallies.items()} for tallies, _ in runs] == [
        {"md2": (4, 4)}] * 2


def test_a_write_keeps_the_mode_and_a_failed_one_leaves_the_file_and_no_temporary(tmp_path):
    import os
    from modelgram.runtime import api
    from modelgram.runtime.errors import ModelgramError
    new = tmp_path / "new.md2"
    old_umask = os.umask(0o022)
    try:
        api.write_atomic(new, b"abc")
    finally:
        os.umask(old_umask)
    assert new.stat().st_mode & 0o777 == 0o644
    new.chmod(0o640)
    api.write_atomic(new, b"abcd")
    assert new.stat().st_mode & 0o777 == 0o640 and new.read_bytes() == b"abcd"
    scene = api.load(CORPUS / "md2" / "assimp" / "faerie.md2")
    scene.meshes[0].faces[0, 0] = 10 ** 6                   # out of range: the writer refuses
    with pytest.raises(ModelgramError):
        api.save(scene, new)
    assert new.read_bytes() == b"abcd" and sorted(p.name for p in tmp_path.iterdir()) == ["new.md2"]


def test_the_summary_table_has_a_row_a_format_and_a_column_a_failure_kind():
    tallies = {"obj": hostile.Tally(10, 9, hostile.Counter(timeout=1), 2.0, 1.5),
               "md2": hostile.Tally(4, 4)}
    lines = hostile.table(tallies).splitlines()
    assert lines[0].split() == ["format", "inputs", "good", "timeout", "mean", "ms", "slowest", "s"]
    assert lines[1].split() == ["md2", "4", "4", "0", "0", "0.00"]
    assert lines[2].split() == ["obj", "10", "9", "1", "200", "1.50"]
