# shadertoy-cli: `make demo` and `make test` install whatever is missing, then do their job.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed-stamp
SYSDEPS_STAMP := $(VENV)/.sysdeps-stamp
OUT := out
PYTEST_ARGS ?=

.PHONY: all setup sysdeps browser-deps demo test bench sheet lint golden-update clean screenshot

all: test

# System packages (Mesa EGL + llvmpipe, glslang-tools, python3-venv) via apt-get when absent.
sysdeps:
	@scripts/ensure-system-deps

# Chromium for the real-browser tests (preview page, lint --engine browser): only `make test`
# needs it, so `make demo` never installs it.
browser-deps:
	@scripts/ensure-system-deps --browser

# The virtual environment with the project installed editable (re-made when pyproject changes).
$(STAMP): pyproject.toml | sysdeps
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	@$(PY) -m pip install -q --upgrade pip
	@$(PY) -m pip install -q -e '.[test]'
	@touch $@

setup: sysdeps $(STAMP)

demo: setup
	@$(PY) scripts/demo.py $(OUT)

test: setup browser-deps
	@$(PY) -m mypy
	@$(PY) -m pytest -q $(PYTEST_ARGS)

bench: setup
	@$(PY) bench/bench.py

sheet: setup
	@$(VENV)/bin/shadertoy chapters sheet -o docs/gallery.jpg --size 256x144

lint: setup
	@$(VENV)/bin/shadertoy lint chapters shaders

# The README's screenshot of the preview page, taken by the tests' headless Chromium.
screenshot: setup browser-deps
	@$(PY) scripts/preview_screenshot.py docs/preview.jpg

golden-update: setup
	@$(VENV)/bin/shadertoy golden update chapters

clean:
	rm -rf $(OUT) .pytest_cache build *.egg-info

# Agreement with a real browser's WebGL2 (headless Chromium, ANGLE on SwiftShader): renders and
# lint verdicts compared (tools/webgl, docs/webgl-agreement.md). Installs chromium if missing;
# too heavy for CI, so not part of `make test`.
.PHONY: webgl-check
webgl-check: setup
	@tools/webgl/ensure-chromium
	@$(PY) tools/webgl/compare.py --json $(OUT)/webgl/results.json
