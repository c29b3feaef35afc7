"""Test your own exporter with modelgram's scenes, in your own pytest suite.

    pytest examples/test_my_exporter.py

`MY_EXPORTER` is the command under test, with {in} and {out}; here a faithful copy, so the
test passes. Put yours there (`"mytool convert {in} {out}"`), and set FROM and TO to the
formats it reads and writes. A failing scene is shrunk by hypothesis to a minimal one, and the
failure names the folder holding its input, the tool's output and a report.json.
"""

from hypothesis import HealthCheck, given, settings

from modelgram.fuzz import check_exporter, scenes

MY_EXPORTER = "cp {in} {out}"
FROM, TO = "obj", "obj"


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenes(polygons=6, materials=3, uv_sets=1, extreme=False))
def test_my_exporter_keeps_the_scene(scene):
    outcome = check_exporter(MY_EXPORTER, FROM, TO, scene, timeout=30, equivalence="full")
    assert outcome.ok, f"{outcome.kind}: {outcome.detail} (files in {outcome.folder})"
