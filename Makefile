# baornn — every target creates and uses .venv itself.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
DOCS_STAMP := $(VENV)/.docs-stamp
# Material for MkDocs prints a banner about its successor on every build; the build is quiet.
export NO_MKDOCS_2_WARNING := 1

.DEFAULT_GOAL := help
.PHONY: help install demo test lint bench docs docs-serve docs-tables clean

include paper.mk
include compare.mk
include beyond.mk

help:  ## Show this help
	@awk 'BEGIN {FS = ":.*## "} /^[a-zA-Z_-]+:.*## / {printf "  \033[36m%-14s\033[0m %s\n", $$1, $$2}' $(MAKEFILE_LIST)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

install: $(STAMP)  ## Create .venv and install baornn with its dev tools

demo: $(STAMP)  ## Run a short default experiment (circle, first 10 s), print its summary, plot it
	$(BIN)/baornn run --traj circle --lambda 0.005 --duration 10 --out runs/demo-circle.mcap --force
	$(BIN)/baornn plot runs/demo-circle.mcap -o runs/demo-circle.png --force
	@echo "Replay runs/demo-circle.mcap in Foxglove with the layout from 'baornn layout -o baornn-layout.json'."

test: $(STAMP)  ## Run the test suite (lint included)
	$(BIN)/ruff check baornn_cli tests scripts examples
	$(BIN)/mypy
	$(BIN)/python -m pytest -n 2 -q

lint: $(STAMP)  ## ruff + mypy
	$(BIN)/ruff check baornn_cli tests scripts examples
	$(BIN)/ruff format --check baornn_cli tests scripts examples
	$(BIN)/mypy

bench: $(STAMP)  ## Control-loop benchmark: coal, coal+rec, fcl+rec, with and without limits, a plain loop on eight worlds
	$(BIN)/python scripts/bench.py

$(DOCS_STAMP): $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[dev,docs]'
	touch $(DOCS_STAMP)

docs: $(DOCS_STAMP)  ## Build the documentation site into site/ (strict: any warning fails; offline)
	$(BIN)/python -m baornn_cli.cli.doc_tables --check
	$(BIN)/mkdocs build --strict
	$(BIN)/python scripts/check_site.py site

docs-serve: $(DOCS_STAMP)  ## Preview the documentation site at http://127.0.0.1:8000 (live reload)
	$(BIN)/mkdocs serve

docs-tables: $(STAMP)  ## Rewrite the generated tables in docs/ (run options, report keys) from the code
	$(BIN)/python -m baornn_cli.cli.doc_tables

clean:  ## Remove the venv and build outputs
	rm -rf $(VENV) build dist site *.egg-info .pytest_cache .mypy_cache .ruff_cache
