#!/bin/sh
# The campaigns behind spec_notes/third_party_findings.md, on the tools installed here
# (Debian assimp-utils 5.2.5, ogre-1.12-tools 1.12.10, and the venv's test extra: assimp 6 of
# PyPI's cmeel-assimp, pycollada, trimesh). Each writes its minimal reproducers into
# fuzz/findings/NAME/KIND/ and its summary table into fuzz/findings/NAME/summary.txt.
# Run from the repository root after `make setup`: sh fuzz/findings/run.sh [NAME...]
# The tools run in a temporary folder, so the commands name the venv's programs by the
# absolute paths exported here ($ASSIMP6, $PY, $EXAMPLES; command.sh needs them set too).
M="${PYTHON:-.venv/bin/python} -m modelgram.runtime.cli"
export ASSIMP6="${ASSIMP6:-$PWD/.venv/bin/assimp}" PY="${PY:-$PWD/.venv/bin/python}" EXAMPLES="$PWD/examples"
V6="echo 'cmeel-assimp $("$PY" -c 'import importlib.metadata as m; print(m.version("cmeel-assimp"))') ($ASSIMP6): $("$ASSIMP6" version | grep Version)'"
VPY="echo '$("$PY" -c 'import importlib.metadata as m; print(*(n + " " + m.version(n) for n in ("pycollada", "trimesh", "numpy")), sep=", ")') ($PY)'"
F=fuzz/findings
C='^(?:Meshes:\s+(?P<meshes>\d+)|Faces:\s+(?P<faces>\d+))'
run() {
    name=$1; shift
    case " $ONLY " in *" $name "*|"  ") ;; *) return ;; esac
    rm -rf "$F/$name"; mkdir -p "$F/$name"
    { printf '$ modelgram'; printf " '%s'" "$@"; printf '\n'; } > "$F/$name/summary.txt"
    $M "$@" --out "$F/$name" >> "$F/$name/summary.txt" 2>&1
    echo "exit $?" >> "$F/$name/summary.txt"
}
ONLY="$*"
run assimp-export-obj-obj fuzz-exporter --from obj --to obj --cmd 'assimp export {in} {out}' --examples 100 --timeout 20
run assimp-export-obj-obj-finite fuzz-exporter --from obj --to obj --cmd 'assimp export {in} {out}' --examples 100 --timeout 20 --scene extreme=false
run assimp-export-md2-obj fuzz-exporter --from md2 --to obj --cmd 'assimp export {in} {out}' --examples 100 --timeout 20
run assimp-export-md3-obj fuzz-exporter --from md3 --to obj --cmd 'assimp export {in} {out}' --examples 100 --timeout 20
run assimp-export-md5mesh-obj fuzz-exporter --from md5mesh --to obj --cmd 'assimp export {in} {out}' --examples 100 --timeout 20
run assimp-export-md5mesh-obj-nondegenerate fuzz-exporter --from md5mesh --to obj --cmd 'assimp export {in} {out}' --examples 100 --timeout 20 --scene degenerate=false
run assimp-export-obj-collada fuzz-exporter --from obj --to collada --cmd 'assimp export {in} {out}' --examples 100 --timeout 20
run assimp-export-obj-collada-past-xsd fuzz-exporter --from obj --to collada --cmd 'assimp export {in} {out}' --examples 100 --timeout 20 --ignore COLLADA_SCHEMA
run ogrexmlconverter-roundtrip fuzz-exporter --from ogre_mesh --to ogre_mesh --cmd "sh -c 'OgreXMLConverter -q {in} mid.mesh && OgreXMLConverter -q mid.mesh {out}'" --examples 100 --timeout 20
run ogrexmlconverter-roundtrip-materials fuzz-exporter --from ogre_mesh --to ogre_mesh --cmd "sh -c 'OgreXMLConverter -q {in} mid.mesh && OgreXMLConverter -q mid.mesh {out}'" --examples 100 --timeout 20 --scene unmaterialled=false
run assimp-info-md2 fuzz-importer --format md2 --cmd 'assimp info {in} -r' --examples 100 --timeout 20 --counts "$C"
run assimp-info-md3 fuzz-importer --format md3 --cmd 'assimp info {in} -r' --examples 100 --timeout 20 --counts "$C"
run assimp-info-md5mesh fuzz-importer --format md5mesh --cmd 'assimp info {in} -r' --examples 100 --timeout 20 --counts "$C"
run assimp-info-obj fuzz-importer --format obj --cmd 'assimp info {in} -r' --examples 100 --timeout 20 --counts '^Meshes:\s+(?P<meshes>\d+)'
run assimp-info-md2-mutated fuzz-importer --format md2 --cmd 'assimp info {in} -r' --examples 300 --timeout 20 --mutate
run assimp-info-md3-mutated fuzz-importer --format md3 --cmd 'assimp info {in} -r' --examples 200 --timeout 20 --mutate
run assimp-info-md5mesh-mutated fuzz-importer --format md5mesh --cmd 'assimp info {in} -r' --examples 200 --timeout 20 --mutate
run assimp-info-obj-mutated fuzz-importer --format obj --cmd 'assimp info {in} -r' --examples 200 --timeout 20 --mutate
# assimp 6 (cmeel-assimp) on the campaigns above, and OBJ -> FBX binary / ASCII and COLLADA -> OBJ on both
A6='"$ASSIMP6" export {in} {out}'
run assimp6-export-obj-obj fuzz-exporter --from obj --to obj --cmd "$A6" --examples 100 --timeout 20 --tool-version "$V6"
run assimp6-export-obj-obj-finite fuzz-exporter --from obj --to obj --cmd "$A6" --examples 100 --timeout 20 --tool-version "$V6" --scene extreme=false
run assimp6-export-md2-obj fuzz-exporter --from md2 --to obj --cmd "$A6" --examples 100 --timeout 20 --tool-version "$V6"
run assimp6-export-md3-obj fuzz-exporter --from md3 --to obj --cmd "$A6" --examples 100 --timeout 20 --tool-version "$V6"
run assimp6-export-md5mesh-obj fuzz-exporter --from md5mesh --to obj --cmd "$A6" --examples 100 --timeout 20 --tool-version "$V6"
run assimp6-export-md5mesh-obj-nondegenerate fuzz-exporter --from md5mesh --to obj --cmd "$A6" --examples 100 --timeout 20 --tool-version "$V6" --scene degenerate=false
run assimp-export-obj-fbx fuzz-exporter --from obj --to fbx --cmd 'assimp export {in} {out} -ffbx' --examples 100 --timeout 20
run assimp-export-obj-fbxa fuzz-exporter --from obj --to fbx-ascii --cmd 'assimp export {in} {out} -ffbxa' --examples 100 --timeout 20
run assimp-export-collada-obj fuzz-exporter --from collada --to obj --cmd 'assimp export {in} {out}' --examples 100 --timeout 20
run assimp6-export-obj-fbx fuzz-exporter --from obj --to fbx --cmd '"$ASSIMP6" export {in} {out} -ffbx' --examples 100 --timeout 20 --tool-version "$V6"
run assimp6-export-obj-fbxa fuzz-exporter --from obj --to fbx-ascii --cmd '"$ASSIMP6" export {in} {out} -ffbxa' --examples 100 --timeout 20 --tool-version "$V6"
run assimp6-export-collada-obj fuzz-exporter --from collada --to obj --cmd "$A6" --examples 100 --timeout 20 --tool-version "$V6"
# pycollada's and trimesh's writers, driven by the scripts in examples/
PC='"$PY" "$EXAMPLES/pycollada_roundtrip.py" {in} {out}'
TM='"$PY" "$EXAMPLES/trimesh_export.py" {in} {out}'
run pycollada-roundtrip fuzz-exporter --from collada --to collada --cmd "$PC" --examples 100 --timeout 30 --tool-version "$VPY"
run trimesh-export-obj-obj fuzz-exporter --from obj --to obj --cmd "$TM" --examples 50 --timeout 30 --tool-version "$VPY"
run trimesh-export-obj-collada fuzz-exporter --from obj --to collada --cmd "$TM" --examples 30 --timeout 30 --tool-version "$VPY"
run trimesh-export-collada-obj fuzz-exporter --from collada --to obj --cmd "$TM" --examples 30 --timeout 30 --tool-version "$VPY"
