# Two commands on a fresh machine: `make demo` and `make test`. Both set up .venv first.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: demo test bench install clean

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[dev,bench,cluster,mdf]'
	@touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(PY) -m hil demo

test: $(STAMP)
	@# compile the plant's kernels once, so that no test worker compiles beside a real-time test
	$(PY) -c "from plant_sim.simulate import warm_up; warm_up()"
	@# the slowest tests are listed: the suite must stay within 20 minutes on a 2-core machine
	$(PY) -m pytest -q -n 2 --dist loadgroup --durations=25

bench: $(STAMP)
	$(PY) -m bench

clean:
	rm -rf $(VENV) runs bench.json .pytest_cache
