# Set-up is automatic: every target that needs the environment depends on `install`.
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp
export SDL_VIDEODRIVER ?= dummy
export SDL_AUDIODRIVER ?= dummy

.PHONY: install browser demo test coverage lint docs bench bench-suite bench-core bench-pf bench-controllers ablation soak clean

install: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

demo: install
	mkdir -p out
	$(VENV)/bin/pathfollow run scenarios/follow_patrol.toml --time-limit 20 --gif out/demo.gif

# The replay's browser tests drive Debian's chromium with selenium: installed here when
# missing (apt, as root), saying so first, with apt's messages shown if it fails;
# PATHFOLLOW_NO_APT=1 skips it. Where chromium is missing the tests skip and say why.
APT_PACKAGES := chromium chromium-driver
browser:
	@if [ -n "$$PATHFOLLOW_NO_APT" ] && [ "$$PATHFOLLOW_NO_APT" != 0 ]; then \
	  command -v chromium >/dev/null && command -v chromedriver >/dev/null || \
	  echo "pathfollow: PATHFOLLOW_NO_APT is set: not installing $(APT_PACKAGES); the replay's browser tests will be skipped"; \
	elif command -v chromium >/dev/null && command -v chromedriver >/dev/null; then :; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	  echo "pathfollow: installing $(APT_PACKAGES) with apt-get, for the replay's browser tests (PATHFOLLOW_NO_APT=1 skips this)"; \
	  log=$$(mktemp); \
	  if apt-get install -y -q $(APT_PACKAGES) >"$$log" 2>&1 || \
	     { apt-get update -q >>"$$log" 2>&1 && apt-get install -y -q $(APT_PACKAGES) >>"$$log" 2>&1; }; then \
	    rm -f "$$log"; \
	  else \
	    grep -E '^(E|Err|W):' "$$log" >&2 || tail -n 20 "$$log" >&2; rm -f "$$log"; \
	    echo "pathfollow: could not install $(APT_PACKAGES) (apt-get's messages above); the replay's browser tests will be skipped" >&2; \
	  fi; \
	else echo "pathfollow: no chromium and not root: not installing $(APT_PACKAGES); the replay's browser tests will be skipped"; fi

test: install browser
	$(PY) -m pytest -q -n auto

coverage: install
	$(PY) -m pytest -q -n auto --cov=pathfollow --cov-report=term

lint: install
	$(VENV)/bin/ruff check pathfollow tests tools examples
	$(VENV)/bin/ruff format --check pathfollow tests tools examples
	$(VENV)/bin/mypy
	$(VENV)/bin/lint-imports

# The documentation site (mkdocs.yml) into out/site; strict: any warning fails the build
# (not --quiet, which hides the warnings and so lets strict mode pass them).
# `.venv/bin/mkdocs serve` serves it while you edit. NO_MKDOCS_2_WARNING=1 hides Material's
# banner about its end of life, which is not a warning of this build.
docs: install
	NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict

bench: install
	$(VENV)/bin/pathfollow bench results

bench-suite: install
	$(VENV)/bin/pathfollow bench suite

bench-core: install
	$(VENV)/bin/pathfollow bench core

bench-pf: install
	$(VENV)/bin/pathfollow bench pf

bench-controllers: install
	$(VENV)/bin/pathfollow bench controllers

ablation: install
	$(VENV)/bin/pathfollow bench ablation

soak: install
	$(VENV)/bin/pathfollow bench soak

clean:
	rm -rf $(VENV) out .pytest_cache .mypy_cache .ruff_cache
