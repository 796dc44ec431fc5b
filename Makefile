# Two commands for a newcomer: `make demo` and `make test`. Both set up .venv on first use.
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test test-long lint setup clean

setup: $(STAMP)

$(STAMP): pyproject.toml .ci/setup-system
	@bash .ci/setup-system
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV) || python3 -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[dev]'
	@touch $(STAMP)

demo: $(STAMP)
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/stacktamp demo scenarios/default.yaml --out out/demo
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/stacktamp run scenarios/default.yaml --out out/demo --yaw-profile 37 \
	  || echo "demo: stacktamp run did not reach the goal (reason above); see out/demo/report.html"

test: $(STAMP)
	$(BIN)/ruff check .
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/python -m pytest -q -m "not long"

test-long: $(STAMP)
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/python -m pytest -q -m long

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

clean:
	rm -rf $(VENV) out *.egg-info
