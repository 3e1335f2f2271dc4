# apf_planner: set-up, run and test from a fresh clone (needs only python3).
#   make run    the planner node on its embedded default world (goal (6.5, 2); Ctrl-C stops)
#   make test   the whole test suite
#   make test-core   the core's tests alone, in seconds (no ROS graph, linter or generated examples)
#   make plan   the offline planner on the same world
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
# setup.cfg puts the executables where ros2 run looks for them: <prefix>/lib/apf_planner.
LIBEXEC := $(VENV)/lib/apf_planner
# DDS traffic stays on this machine; a domain of its own (override: make run ROS_DOMAIN_ID=7).
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
ROS_DOMAIN_ID ?= 42
GOAL ?= [6.5, 2.0]

.PHONY: venv run plan test test-core lint figures benchmark clean

venv: $(VENV)/.installed

$(VENV)/.installed: requirements.txt requirements-dev.txt setup.py package.xml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade-strategy only-if-needed -r requirements-dev.txt
	$(BIN)/pip install --quiet --no-deps --no-build-isolation -e .
	touch $@

run: venv
	ROS_DOMAIN_ID=$(ROS_DOMAIN_ID) $(LIBEXEC)/planner_node --ros-args \
	  --params-file config/planner.yaml -p "goal:=$(GOAL)"

plan: venv
	$(LIBEXEC)/plan_path --params-file config/planner.yaml -p "goal:=$(GOAL)"

test: venv
	$(BIN)/python -m pytest -q -p no:cacheprovider

# The markers are given by test/conftest.py and registered in setup.cfg.
test-core: venv
	$(BIN)/python -m pytest -q -p no:cacheprovider -m "not ros and not slow and not property"

lint: venv
	$(BIN)/python -m pytest -q -p no:cacheprovider test/test_flake8.py test/test_pep257.py

figures: venv
	$(BIN)/python -m benchmarks.figures

# The benchmark has an environment of its own: its peers need numpy < 2 (requirements-bench.txt).
BENCH_VENV ?= .venv-bench

$(BENCH_VENV)/.installed: requirements-bench.txt setup.py package.xml
	$(PYTHON) -m venv $(BENCH_VENV)
	$(BENCH_VENV)/bin/pip install --quiet -r requirements-bench.txt
	$(BENCH_VENV)/bin/pip install --quiet --no-deps --no-build-isolation -e .
	touch $@

# Random worlds, step costs, paper worlds, the peers, the node (about 6 minutes on 2 cores).
benchmark: $(BENCH_VENV)/.installed
	ROS_DOMAIN_ID=$(ROS_DOMAIN_ID) $(BENCH_VENV)/bin/python -m benchmarks.run

clean:
	rm -rf $(VENV) $(BENCH_VENV) build install log .pytest_cache
