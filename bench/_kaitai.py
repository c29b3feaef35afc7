"""Compile a Kaitai Struct grammar (.ksy) to a Python parser, for benchmarks.

The npm package `kaitai-struct-compiler` has only a programmatic API, so a few lines of node
call it. Everything lands in a folder the caller owns (a temporary one): the compiled parser
is generated output and is never committed.
"""

from __future__ import annotations

import importlib.util
import json
import shutil
import subprocess
from pathlib import Path
from types import ModuleType

NPM_PACKAGES = ("kaitai-struct-compiler", "js-yaml")

# argv: ksy path, output folder. Prints {"version": ..., "files": [...]} on stdout.
_COMPILE_JS = """\
const ksc = require('kaitai-struct-compiler'), yaml = require('js-yaml'), fs = require('fs');
const [ksy, out] = process.argv.slice(2);
ksc.compile('python', yaml.load(fs.readFileSync(ksy, 'utf8')), null, false).then(files => {
  for (const [name, text] of Object.entries(files)) fs.writeFileSync(out + '/' + name, text);
  console.log(JSON.stringify({version: ksc.version, files: Object.keys(files)}));
}).catch(e => { console.error(String(e)); process.exit(1); });
"""


class Unavailable(Exception):
    """The peer cannot run here; the message says why (printed as the skip reason)."""


def compile_ksy(ksy: Path, workdir: Path, timeout: float = 300) -> tuple[ModuleType, str]:
    """The compiled parser module and the compiler's version. Installs the npm packages into
    `workdir`, so nothing global changes."""
    for tool in ("node", "npm"):
        if not shutil.which(tool):
            raise Unavailable(f"{tool} not found")
    try:
        import kaitaistruct  # noqa: F401  (the runtime the generated code imports)
    except ImportError:
        raise Unavailable("the PyPI package kaitaistruct is not installed") from None

    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "package.json").write_text('{"private": true}\n')
    _run(["npm", "install", "--no-audit", "--no-fund", "--loglevel=error", *NPM_PACKAGES],
         workdir, timeout, "npm install")
    (workdir / "compile.js").write_text(_COMPILE_JS)
    out = workdir / "generated"
    out.mkdir(exist_ok=True)
    result = json.loads(_run(["node", "compile.js", str(ksy), str(out)], workdir, timeout,
                             "kaitai-struct-compiler"))
    path = out / result["files"][0]
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except Exception as e:  # e.g. the runtime is older than the compiler's API
        raise Unavailable(f"the generated parser does not import: {e}") from None
    return module, result["version"]


def _run(cmd: list[str], cwd: Path, timeout: float, what: str) -> str:
    try:
        done = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise Unavailable(f"{what} timed out after {timeout:.0f} s (offline?)") from None
    if done.returncode:
        lines = (done.stderr or done.stdout).strip().splitlines() or [f"exit {done.returncode}"]
        # npm's first "...: message" line names the cause; its last is a log file's path
        reason = next((line for line in lines if ": " in line), lines[-1])
        raise Unavailable(f"{what} failed: {reason[:200]}")
    return done.stdout
