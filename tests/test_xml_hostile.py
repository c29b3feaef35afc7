"""Hostile XML: documents nested without end, DOCTYPEs declaring entities, names of files and
servers the document must never reach. Each gives findings or a located ModelgramError, never
a traceback, an expansion or a fetch; the CLI cases run the installed command."""

from __future__ import annotations

import http.server
import json
import subprocess
import sys
import threading
import time
import uuid
from pathlib import Path

import pytest

import modelgram
from modelgram.runtime import xml
from modelgram.runtime.document import Document, same_value
from modelgram.runtime.errors import ModelgramError, ParseError

from conftest import watchdog
from ogre_samples import MESH, SKELETON

CLI = Path(sys.executable).with_name("modelgram")
DECLARATION = '<?xml version="1.0"?>\n'


def run(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(CLI), *args], cwd=cwd, capture_output=True, text=True,
                          timeout=60)


def with_doctype(sample: str, root: str, declarations: str, reference: str = "") -> str:
    """The sample with a DOCTYPE after its declaration and `reference` as the first content of
    the first <submesh> (mesh) or <bones> (skeleton)."""
    body = sample.removeprefix(DECLARATION)
    holder = "<submesh " if root == "mesh" else "<bones>"
    at = body.index(">", body.index(holder)) + 1
    return f"{DECLARATION}<!DOCTYPE {root} [\n{declarations}\n]>\n{body[:at]}{reference}{body[at:]}"


SAMPLES = [("mesh", MESH, "hostile.mesh.xml"), ("skeleton", SKELETON, "hostile.skeleton.xml")]


def codes(report: dict) -> list[str]:
    return [f["code"] for f in report["findings"]]


# -- entities ----------------------------------------------------------------------------------

@pytest.mark.parametrize("declaration, reference", [
    ('<!ENTITY e "x">', "&e;"),
    ('<!ENTITY xxe SYSTEM "file:///etc/passwd">', "&xxe;"),
    ('<!ENTITY e "x">', ""),
], ids=["internal", "system", "declared-only"])
@pytest.mark.parametrize("root, sample, name", SAMPLES, ids=["mesh", "skeleton"])
def test_an_entity_document_gives_findings_not_an_exception(tmp_path, root, sample, name,
                                                            declaration, reference):
    path = tmp_path / name
    path.write_text(with_doctype(sample, root, declaration, reference))
    report = modelgram.validate(path)
    found = [f for f in report.findings if f.code == "XML_DOCTYPE_ENTITY"]
    assert len(found) == 1 and found[0].line == 2 and found[0].severity.name == "ERROR"
    assert not report.ok
    try:
        modelgram.load(path)
    except ModelgramError:
        pass
    result = run("validate", "--json", name, cwd=tmp_path)
    assert result.returncode == 1 and "Traceback" not in result.stderr
    assert "XML_DOCTYPE_ENTITY" in codes(json.loads(result.stdout)[0])


def test_an_external_dtd_is_a_finding(tmp_path):
    path = tmp_path / "dtd.mesh.xml"
    path.write_text(MESH.replace(DECLARATION, DECLARATION + '<!DOCTYPE mesh SYSTEM "m.dtd">\n'))
    found = [f for f in modelgram.validate(path).findings if f.code == "XML_DOCTYPE_ENTITY"]
    assert [f.message for f in found] == ["the DOCTYPE declares an external DTD 'm.dtd': kept "
                                          "as written, never expanded or fetched"]


def test_the_schema_check_survives_entity_references(tmp_path):
    """libxml2's XSD validator stops at an entity reference ("Internal error"); the rule
    validates without them and still reports the schema's findings."""
    path = tmp_path / "e.mesh.xml"
    text = with_doctype(MESH, "mesh", '<!ENTITY e "x">', "&e;")
    path.write_text(text.replace("<faces count=\"2\">", "<faces count=\"2\" bogus=\"1\">"))
    found = [f.code for f in modelgram.validate(path).findings]
    assert "XML_DOCTYPE_ENTITY" in found and "XML_SCHEMA" in found


def test_a_file_entity_is_never_read(tmp_path):
    secret = f"secret-{uuid.uuid4().hex}"
    (tmp_path / "secret.txt").write_text(secret)
    uri = (tmp_path / "secret.txt").as_uri()
    for root, sample, name in SAMPLES:
        path = tmp_path / name
        path.write_text(with_doctype(sample, root, f'<!ENTITY s SYSTEM "{uri}">', "&s;"))
        seen = [str(modelgram.validate(path).findings)]
        for call in (modelgram.load, modelgram.read,
                     lambda p: modelgram.dumps(modelgram.read(p))):
            try:
                seen.append(repr(call(path)))
            except ModelgramError as e:
                seen.append(str(e))
        for args in (["validate", "--json", name], ["validate", name], ["dump", name],
                     ["info", name], ["rewrite", name, f"out-{name}"],
                     ["convert", name, f"out-{root}.obj"]):
            result = run(*args, cwd=tmp_path)
            assert "Traceback" not in result.stderr, (args, result.stderr)
            seen += [result.stdout, result.stderr]
        written = [p.read_bytes() for p in tmp_path.iterdir() if p.name.startswith("out-")]
        assert written, "rewrite wrote nothing"
        assert not [s for s in seen if secret in s]
        assert not [w for w in written if secret.encode() in w]


class _Recorder(http.server.BaseHTTPRequestHandler):
    requests: list = []

    def do_GET(self):
        self.requests.append(self.path)
        body = b'<!ENTITY leak "fetched">'
        self.send_response(200)
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)

    def log_message(self, *args):
        pass


@pytest.fixture
def server():
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), _Recorder)
    _Recorder.requests = []
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()
    httpd.server_close()


def test_nothing_is_fetched_from_the_network(tmp_path, server):
    hostile = {
        "entity": with_doctype(MESH, "mesh", f'<!ENTITY n SYSTEM "{server}/entity">', "&n;"),
        "parameter": with_doctype(MESH, "mesh", f'<!ENTITY % p SYSTEM "{server}/param"> %p;'),
        "dtd": MESH.replace(DECLARATION, f'{DECLARATION}<!DOCTYPE mesh SYSTEM "{server}/dtd">\n'),
        "xinclude": MESH.replace("<submeshes>", '<submeshes xmlns:xi="http://www.w3.org/2001/'
                                 f'XInclude"><xi:include href="{server}/xinclude"/>'),
    }
    for kind, text in hostile.items():
        name = f"{kind}.mesh.xml"
        (tmp_path / name).write_text(text)
        modelgram.validate(tmp_path / name)
        try:
            modelgram.load(tmp_path / name)
        except ModelgramError:
            pass
        for args in (["validate", "--json", name], ["dump", name], ["rewrite", name, "o.xml"]):
            assert "Traceback" not in run(*args, cwd=tmp_path).stderr
    time.sleep(0.2)
    assert _Recorder.requests == []


# -- depth -------------------------------------------------------------------------------------

def nested(root: str, depth: int) -> str:
    return f"{DECLARATION}<{root}>\n" + "<x>" * depth + "</x>" * depth + f"</{root}>\n"


@pytest.mark.parametrize("depth", [175, 250, 10_000])
@pytest.mark.parametrize("root, suffix", [("mesh", ".mesh.xml"), ("skeleton", ".skeleton.xml")])
def test_a_deep_document_is_xml_too_deep_with_its_line(tmp_path, root, suffix, depth):
    path = tmp_path / f"deep{suffix}"
    path.write_text(nested(root, depth))
    with watchdog():
        report = modelgram.validate(path)
        with pytest.raises(ParseError) as raised:
            modelgram.load(path)
    assert [(f.code, f.line) for f in report.findings] == [("XML_TOO_DEEP", 3)]
    assert raised.value.line == 3 and raised.value.code == "XML_TOO_DEEP"
    for args in (["rewrite", path.name, "o.xml"], ["dump", path.name], ["info", path.name]):
        result = run(*args, cwd=tmp_path)
        assert result.returncode == 2 and "Traceback" not in result.stderr, (args, result.stderr)
        assert "nest deeper than 32 levels (deep" in result.stderr
    result = run("validate", "--json", path.name, cwd=tmp_path)
    assert result.returncode == 1 and "Traceback" not in result.stderr
    found = json.loads(result.stdout)[0]["findings"]
    assert [(f["code"], f["line"]) for f in found] == [("XML_TOO_DEEP", 3)]


def test_the_depth_limit_is_the_users_to_set(tmp_path):
    """max_depth= (--max-depth) replaces the format's own limit, for the file and the files it
    names: deeper than the user's limit is XML_TOO_DEEP, within it the file reads (past
    libxml2's 256 too)."""
    path = tmp_path / "deep.mesh.xml"
    path.write_text(nested("mesh", 300))
    assert [f.code for f in modelgram.validate(path).findings] == ["XML_TOO_DEEP"]
    with watchdog():
        report = modelgram.validate(path, max_depth=400)
    assert report.findings and "XML_TOO_DEEP" not in [f.code for f in report.findings]
    result = run("validate", "--json", "--max-depth", "400", path.name, cwd=tmp_path)
    assert "Traceback" not in result.stderr
    assert "XML_TOO_DEEP" not in codes(json.loads(result.stdout)[0])
    result = run("validate", "--json", "--max-depth", "100", path.name, cwd=tmp_path)
    assert codes(json.loads(result.stdout)[0]) == ["XML_TOO_DEEP"]
    assert "nest deeper than 100 levels" in json.loads(result.stdout)[0]["findings"][0]["message"]

    from conftest import CORPUS
    mesh = CORPUS / "ogre" / "ogre-media" / "models" / "robot.mesh.xml"
    if not mesh.is_file():
        pytest.skip("shared corpus not found")
    # the mesh nests 7 deep and its skeleton 9: the skeleton is read under the same limit
    assert len(modelgram.load(mesh, max_depth=9).skeletons) == 1
    assert modelgram.load(mesh, max_depth=8).skeletons == []     # skipped as an unread link
    with pytest.raises(ParseError) as raised:
        modelgram.load(mesh, max_depth=6)
    assert raised.value.code == "XML_TOO_DEEP"


GENERIC = xml.XmlGrammar(name="nest", root="r", schema="")


def test_the_engine_walks_any_depth_it_accepts_without_recursion():
    """At the engine's default limit every walk (read, snapshot, equality, content, write)
    runs: none recurses in Python on depth. One level more is XML_TOO_DEEP."""
    data = nested("r", GENERIC.max_depth - 1).encode()          # the root and max_depth - 1
    doc = xml.parse(GENERIC, data, "nest")
    assert xml.build(GENERIC, doc) == data
    doc.data["x"][0]["@a"] = "1"                                # an edit: the writer's walk
    assert b'<x a="1">' in xml.build(GENERIC, doc)
    assert xml.content(GENERIC, doc.data) == xml.content(GENERIC, doc.data)
    assert same_value(doc.data, xml._snapshot(doc.data))
    with pytest.raises(ParseError) as raised:
        xml.parse(GENERIC, nested("r", GENERIC.max_depth).encode(), "nest")
    assert raised.value.code == "XML_TOO_DEEP"


def test_a_grammar_may_nest_deeper_than_libxml2s_default():
    deep = xml.XmlGrammar(name="deep", root="r", schema="", max_depth=2000)
    data = nested("r", 1999).encode()
    doc = xml.parse(deep, data, "deep")
    assert same_value(doc.data, xml._snapshot(doc.data))
    innermost = doc.data
    while "x" in innermost:
        innermost = innermost["x"][0]
    innermost["@a"] = "1"
    assert xml.build(deep, doc) == data.replace(b"<x></x>", b'<x a="1"></x>')
    innermost["y"] = [{}]                                       # a structural edit
    assert b"<y/>" in xml.build(deep, doc)
    fresh = Document("deep", xml.coerce(deep, doc.data))
    assert b"<y/>" in xml.build(deep, fresh)                    # made from data alone
    with pytest.raises(ParseError) as raised:
        xml.parse(deep, nested("r", 3000).encode(), "deep")
    assert (raised.value.code, raised.value.line) == ("XML_TOO_DEEP", 3)
