# The two set-up commands of the README: `make reproduce` and `make test`.
# Both create .venv when it is missing, install the project into it (once: a
# stamp file records the install, redone only when pyproject.toml changes), and
# install the system library open3d needs (libusb-1.0-0) with apt-get when absent.

PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
SYSLIB_STAMP := $(VENV)/.syslibs
export MPLBACKEND := Agg
export MPLCONFIGDIR := $(CURDIR)/.cache/matplotlib
export PYTHONDONTWRITEBYTECODE := 1

.PHONY: reproduce test test-all lint typecheck pytest install docs clean

# The main job: the paper's Table 1 in simulation (every run mode, every row, point-cloud percepts).
reproduce: $(STAMP)
	$(PY) -m experiments reproduce

test: lint typecheck pytest

test-all: $(STAMP)
	$(PY) -m pytest -m "" -q

install: $(STAMP)

# An extra, not a set-up command: the API reference site, with the design notes and the
# notebooks as committed, built by mkdocs in strict mode (a warning fails) into site/. The two
# variables silence banners about a future MkDocs 2.0; pyproject.toml pins mkdocs 1.6.
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 DISABLE_MKDOCS_2_WARNING=true $(VENV)/bin/mkdocs build --strict

$(SYSLIB_STAMP):
	@if ! ldconfig -p 2>/dev/null | grep -q 'libusb-1.0.so.0'; then \
	  echo "installing libusb-1.0-0 (needed by open3d)"; \
	  SUDO=; if [ "$$(id -u)" != 0 ]; then SUDO=sudo; fi; \
	  $$SUDO apt-get update -qq && $$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libusb-1.0-0 >/dev/null; \
	fi
	@mkdir -p $(VENV) && touch $@

$(STAMP): pyproject.toml | $(SYSLIB_STAMP)
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[dev]'
	@touch $@

lint: $(STAMP)
	$(VENV)/bin/ruff format --check .
	$(VENV)/bin/ruff check .

typecheck: $(STAMP)
	$(VENV)/bin/mypy

pytest: $(STAMP)
	$(PY) -m pytest -q

clean:
	rm -rf $(VENV) .cache .pytest_cache .mypy_cache .ruff_cache site
