# Set-up is automatic: every target that needs the environment depends on `install`.
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp
export SDL_VIDEODRIVER ?= dummy
export SDL_AUDIODRIVER ?= dummy

.PHONY: install demo test coverage lint bench bench-suite bench-core bench-pf bench-controllers ablation soak clean

install: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

demo: install
	mkdir -p out
	$(VENV)/bin/pathfollow run scenarios/follow_patrol.toml --time-limit 20 --gif out/demo.gif

test: install
	$(PY) -m pytest -q -n auto

coverage: install
	$(PY) -m pytest -q -n auto --cov=pathfollow --cov-report=term

lint: install
	$(VENV)/bin/ruff check pathfollow tests tools examples
	$(VENV)/bin/ruff format --check pathfollow tests tools examples
	$(VENV)/bin/mypy
	$(VENV)/bin/lint-imports

bench: install
	$(PY) tools/results.py

bench-suite: install
	$(PY) tools/suite.py

bench-core: install
	$(PY) tools/bench_core.py

bench-pf: install
	$(PY) tools/bench_pf.py

bench-controllers: install
	$(PY) tools/bench_controllers.py

ablation: install
	$(PY) tools/ablation.py

soak: install
	$(PY) tools/soak.py

clean:
	rm -rf $(VENV) out .pytest_cache .mypy_cache .ruff_cache
