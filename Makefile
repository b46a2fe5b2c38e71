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

# Until grasp synthesis lands (`coto grasp`), the main job shows the hands, their
# handprints and workspaces, and a topology template drawn on the hand.
demo: setup
	$(BIN)/coto embodiment list
	$(BIN)/coto embodiment show allegro
	$(BIN)/coto topology list --hand allegro
	$(BIN)/coto topology show M3 --hand allegro --render out/allegro_M3.png
	$(BIN)/coto embodiment render allegro --out out/allegro_handprint.png

test: setup
	$(BIN)/python -m pytest -q

clean:
	rm -rf $(VENV)
