# Two entry points do all the set-up on a fresh machine:
#   make demo   - generate the bundled example md2, validate, inspect and convert it
#   make test   - the whole test suite
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
OUT    ?= build/demo
JOBS   ?= $(shell nproc 2>/dev/null || echo 1)

.PHONY: setup system-deps bpy-venv demo test fuzz fuzz-hostile bench codegen clean

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test,bench]'
	touch $@

setup: $(VENV)/.installed

# Optional: Blender as a Python module (PyPI bpy 5.0.1, Python 3.11) for the tests marked
# `blender` (Blender's FBX importer reads what we write). bpy pins numpy 1.26, so it lives in a
# venv of its own, run as a child process; a big download (about 400 MB).
BPY_VENV ?= .venv-bpy
bpy-venv: $(BPY_VENV)/.installed
$(BPY_VENV)/.installed:
	$(PYTHON) -m venv $(BPY_VENV)
	$(BPY_VENV)/bin/python -m pip install -q --upgrade pip
	$(BPY_VENV)/bin/python -m pip install -q bpy==5.0.1
	touch $@

# The independent implementations the differential tests compare against (Debian packages).
system-deps:
	@command -v assimp >/dev/null && [ -e /usr/lib/x86_64-linux-gnu/libassimp.so.5 -o -e /usr/lib/aarch64-linux-gnu/libassimp.so.5 ] \
	  || { [ "$$(id -u)" = 0 ] && apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq assimp-utils libassimp5 >/dev/null; } \
	  || echo "note: assimp not installed (needs root); differential tests will be skipped"
	@command -v OgreXMLConverter >/dev/null \
	  || { [ "$$(id -u)" = 0 ] && apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq ogre-1.12-tools >/dev/null; } \
	  || echo "note: OgreXMLConverter (ogre-1.12-tools) not installed (needs root); the Ogre oracle tests will be skipped"
	@[ -e /usr/lib/opencollada/collada_schema_1_5.xsd ] \
	  || { [ "$$(id -u)" = 0 ] && apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq opencollada-tools >/dev/null; } \
	  || echo "note: opencollada-tools not installed (needs root); COLLADA's official 1.5 XSD and DAEValidator tests will be skipped"

demo: setup
	mkdir -p $(OUT)
	$(PY) examples/make_example.py $(OUT)/blob.md2
	$(VENV)/bin/modelgram validate $(OUT)/blob.md2
	$(VENV)/bin/modelgram info $(OUT)/blob.md2
	$(VENV)/bin/modelgram convert $(OUT)/blob.md2 $(OUT)/blob-reencoded.md2
	$(VENV)/bin/modelgram dump $(OUT)/blob.md2 -o $(OUT)/blob.json
	$(VENV)/bin/modelgram build $(OUT)/blob.json -o $(OUT)/blob-rebuilt.md2
	cmp $(OUT)/blob.md2 $(OUT)/blob-rebuilt.md2 && echo "dump -> build: byte-identical"

test: setup system-deps
	$(PY) -m pytest -q

# The full robustness campaign: every truncation and 10,000 mutations of each corpus file.
fuzz: setup
	$(VENV)/bin/modelgram fuzz $$(find ../shared/corpus/md2 ../shared/corpus/md3 -name '*.md[23]' | sort) \
	  --mutations 10000

# The independent hostile-input campaign: 10,000 inputs per format, spread over every corpus
# file and the spec-built md4/MDR files (no public ones exist); each input through validate
# --json and load in a worker with a 20 s timeout and 1 GiB of address space; failures are
# minimised into fuzz/regressions/. JOBS workers (default: every core).
fuzz-hostile: setup
	$(PY) tests/md4_samples.py build/hostile-samples
	$(PY) -m modelgram.fuzz.hostile $$(find ../shared/corpus build/hostile-samples -type f | sort) --inputs 10000 \
	  --jobs $(JOBS)

bench: setup system-deps
	rm -f build/bench/calls.jsonl
	$(PY) bench/md2.py
	$(PY) bench/md3.py
	$(PY) bench/md5.py
	$(PY) bench/obj.py
	$(PY) bench/ogre.py
	$(PY) bench/fbx.py
	$(PY) bench/collada.py
	$(PY) bench/summary.py

codegen: setup
	$(PY) -m modelgram.codegen.codes_doc
	$(PY) -m modelgram.codegen.format_index_render

clean:
	rm -rf build $(VENV) $(BPY_VENV) .pytest_cache .hypothesis
