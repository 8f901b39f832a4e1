# All set-up is done by these targets on a fresh machine with Python 3.11 and pip.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.fsmm-installed

.PHONY: install leaderboard leaderboard-test test bench agents clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	# torch first: the CPU wheel pinned here avoids pulling a multi-GB CUDA build
	$(PY) -m pip install --quiet torch==2.13.0
	$(PY) -m pip install --quiet -e ".[all,dev]"
	touch $(STAMP)

install: $(STAMP)

leaderboard: install
	$(VENV)/bin/fsmm leaderboard --suite standard --out results

leaderboard-test: install
	$(VENV)/bin/fsmm leaderboard --suite test --out results/test

agents: install
	scripts/train_agents.sh

test: install
	$(PY) -m pytest -q

bench: install
	$(PY) bench/env_throughput.py

clean:
	rm -rf $(VENV) build *.egg-info
