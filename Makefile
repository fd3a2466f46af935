# baornn — every target creates and uses .venv itself.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp

.DEFAULT_GOAL := help
.PHONY: help install demo test lint bench paper compare clean

help:  ## Show this help
	@awk 'BEGIN {FS = ":.*## "} /^[a-zA-Z_-]+:.*## / {printf "  \033[36m%-10s\033[0m %s\n", $$1, $$2}' $(MAKEFILE_LIST)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

install: $(STAMP)  ## Create .venv and install baornn with its dev tools

demo: $(STAMP)  ## Run a short default experiment (circle, 10 s) and print its summary
	$(BIN)/baornn inspect

test: $(STAMP)  ## Run the test suite (lint included)
	$(BIN)/ruff check baornn_cli tests scripts
	$(BIN)/mypy
	$(BIN)/python -m pytest -n 2 -q

lint: $(STAMP)  ## ruff + mypy
	$(BIN)/ruff check baornn_cli tests scripts
	$(BIN)/ruff format --check baornn_cli tests scripts
	$(BIN)/mypy

clean:  ## Remove the venv and build outputs
	rm -rf $(VENV) build dist *.egg-info .pytest_cache .mypy_cache .ruff_cache
