# `make beyond`: worlds beyond the paper: a moving ball, an arch as one hull and
# as convex parts, two obstacles at once, a path that folds the arm onto itself (with and
# without self-collision), the default circle with and without joint velocity and
# acceleration limits, and the default circle as the cost reference. Included by the
# Makefile (BIN, STAMP). Each run's config is a file in experiments/beyond/ (scenes and
# paths in its subfolders), runnable by hand with `baornn run --config`. As `make paper`:
# real file dependencies (editing a config, its scene or path reruns that run and the
# report), `make -j2 beyond` runs two simulations at a time; code changes do not retrigger
# runs (`make beyond-clean beyond`). REPORT.md and its claim figures come from
# `baornn write-report beyond`.
BEYOND_DIR    := results/beyond
BEYOND_RUNS   := $(basename $(notdir $(wildcard experiments/beyond/*.yaml)))
BEYOND_MCAP   := $(BEYOND_RUNS:%=$(BEYOND_DIR)/%.mcap)
BEYOND_PNG    := $(BEYOND_RUNS:%=$(BEYOND_DIR)/%.png)
BEYOND_INPUTS := $(wildcard experiments/beyond/scenes/* experiments/beyond/paths/*) \
                 meshes/scenes/arch.stl

.PHONY: beyond beyond-clean

beyond: $(BEYOND_MCAP) $(BEYOND_PNG) $(BEYOND_DIR)/REPORT.md  ## Worlds beyond the paper (moving, non-convex, several obstacles; self-collision) into results/beyond/

# Written to a temporary name and renamed when complete (see paper.mk). Every run depends
# on every scene and path file of the pack and on the arch mesh they use: an edit reruns
# all eleven runs (about a minute), never leaves one stale.
$(BEYOND_DIR)/%.mcap: experiments/beyond/%.yaml $(BEYOND_INPUTS) $(STAMP)
	@mkdir -p $(@D)
	rm -f $(@:.mcap=.part.mcap)
	$(BIN)/baornn run --config $< --out $(@:.mcap=.part.mcap) --force --quiet
	mv -f $(@:.mcap=.part.mcap) $@

$(BEYOND_DIR)/%.png: $(BEYOND_DIR)/%.mcap
	$(BIN)/baornn plot $< -o $@ --force

$(BEYOND_DIR)/REPORT.md: $(BEYOND_MCAP)
	$(BIN)/baornn write-report beyond $@ $^

beyond-clean:  ## Remove results/beyond/
	rm -rf $(BEYOND_DIR)
