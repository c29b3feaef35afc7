"""The wheel holds one package, modelgram, built from schemas/, runtime/, codegen/, fuzz/."""

import subprocess
import sys
import zipfile

from conftest import REPO


def test_wheel_contents(tmp_path):
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps",
                    "-q", "-w", str(tmp_path), str(REPO)], check=True, capture_output=True,
                   timeout=300)
    [wheel] = tmp_path.glob("modelgram-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    for required in ("modelgram/__init__.py", "modelgram/schemas/md2/md2.py", "modelgram/schemas/md2/scene.py",
                     "modelgram/runtime/binary.py", "modelgram/runtime/cli.py",
                     "modelgram/runtime/scene/__init__.py", "modelgram/codegen/codes_doc.py",
                     "modelgram/fuzz/__init__.py",
                     "modelgram/schemas/ogre/ogre_mesh.xsd", "modelgram/schemas/ogre/ogre_skeleton.xsd"):
        assert required in names
    for package in sorted((REPO / "schemas").glob("*/__init__.py")):     # every format's
        assert f"modelgram/schemas/{package.parent.name}/__init__.py" in names, package.parent.name
    assert not any(n.startswith(("modelgram/tests", "tests/", "modelgram/bench")) for n in names)
    entry = [n for n in names if n.endswith("entry_points.txt")]
    text = zipfile.ZipFile(wheel).read(entry[0]).decode()
    assert "modelgram = modelgram.runtime.cli:main" in text
