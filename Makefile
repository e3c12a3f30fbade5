# Two set-up commands: `make demo` builds the default design, `make test` runs the tests.
# Each creates the virtual environment in .venv and installs what it needs first; the install is
# made again whenever pyproject.toml or a file of the package, of rules/ or of soils/ changes.
PYTHON ?= $(shell command -v python3.11 2>/dev/null || command -v python3)
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
SOURCES := $(shell find opener_cad rules soils -type f -not -path '*/__pycache__/*' -not -name '*.pyc' \
                                           -not -path 'opener_cad/serve/web/vendor/*')
# The live page's JavaScript libraries (opener-cad serve, docs/serve.md): npm installs the packages of
# package.json at package-lock.json's versions from the npm registry, tools/web_assets.py copies the files
# the page loads into the package, before it is installed. Nothing is fetched when the page runs.
WEB_ASSETS := opener_cad/serve/web/vendor/files.json

.PHONY: demo test bench mutate clean

$(WEB_ASSETS): package.json package-lock.json tools/web_assets.py
	command -v npm >/dev/null 2>&1 || sh tools/debian-packages.sh npm
	npm ci --ignore-scripts --no-audit --no-fund --loglevel=error
	$(PYTHON) tools/web_assets.py

$(STAMP): pyproject.toml $(SOURCES) $(WEB_ASSETS)
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet '.[test]'
	touch $(STAMP)

# The review's off-screen renders: VTK through EGL on Mesa's software renderer (docs/review.md).
# tools/debian-packages.sh installs those of the Debian packages that are missing.
RENDER_PACKAGES := libegl1 libegl-mesa0 libgl1-mesa-dri

demo: $(STAMP)
	sh tools/debian-packages.sh $(RENDER_PACKAGES)
	$(BIN)/opener-cad build --force --review
	@echo "The default design is in outputs/default/; open outputs/default/review/index.html"

test: $(STAMP)
	sh tools/debian-packages.sh $(RENDER_PACKAGES)
	$(BIN)/python -m pytest -n 2 --dist loadgroup -q

# Mutation testing of the core modules (docs/mutation.md): long, and part of neither `make test` nor CI.
# All of them: make mutate; one: make mutate MODULE=opener_cad/frame.py (or MODULE=frame).
MUTATE_STAMP := $(VENV)/.installed-mutate

$(MUTATE_STAMP): $(STAMP)
	$(BIN)/python -m pip install --quiet '.[test,mutate]'
	touch $(MUTATE_STAMP)

mutate: $(MUTATE_STAMP)
	nice -n 19 $(BIN)/python benchmarks/mutation.py $(if $(MODULE),--module $(MODULE))

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_build.py
	$(BIN)/python benchmarks/bench_check.py
	$(BIN)/python benchmarks/bench_space.py

clean:
	rm -rf outputs/default
