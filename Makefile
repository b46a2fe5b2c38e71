# Two entry points: `make demo` (set up, then the main job) and `make test`.
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.setup-stamp

.PHONY: setup demo test bench clean

setup: $(STAMP)

# Re-run the install when the package metadata changes.
$(STAMP): pyproject.toml embodiments/shadow/pyproject.toml embodiments/allegro/pyproject.toml constraints.txt
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q -c constraints.txt torch==2.13.0
	$(BIN)/pip install -q -c constraints.txt -e '.[dev]' -e embodiments/shadow -e embodiments/allegro
	touch $(STAMP)

# The main job: a real M3 (thumb-index pinch) grasp of the bundled mug with the Allegro
# hand, rendered, then checked in PyBullet under the strict (headline) preset.
demo: setup
	$(BIN)/coto embodiment list
	$(BIN)/coto grasp --hand allegro --topology M3 --num 2 --seed 0 --out out/allegro_M3.json --render out/allegro_M3.png
	$(BIN)/coto simulate out/allegro_M3.json --protocol strict

test: setup
	$(BIN)/python -m pytest -q

# Benchmarks (minutes; results in benchmarks/results/).
bench: setup
	$(BIN)/python benchmarks/bench_foundation.py
	$(BIN)/python benchmarks/bench_objects.py
	$(BIN)/python benchmarks/bench_network.py
	$(BIN)/python benchmarks/bench_grasp.py

clean:
	rm -rf $(VENV)
