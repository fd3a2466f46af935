# `make paper`: the paper's Section IV experiments (included by the Makefile, which defines
# BIN and STAMP). Each run's config is a file in experiments/paper/, runnable by hand with
# `baornn run --config`. Real file dependencies: a second `make paper` does nothing,
# editing one config reruns only that run, its figure, its overlay and REPORT.md;
# `make -j2 paper` runs two simulations at a time. (Code changes do not retrigger runs:
# `make paper-clean paper` after changing the controller.)
PAPER_DIR  := results/paper
PAPER_RUNS := $(basename $(notdir $(wildcard experiments/paper/*.yaml)))
PAPER_MCAP := $(PAPER_RUNS:%=$(PAPER_DIR)/%.mcap)
PAPER_PNG  := $(PAPER_RUNS:%=$(PAPER_DIR)/%.png)
PAPER_OVERLAYS := $(PAPER_DIR)/fig4-overlay.png $(PAPER_DIR)/fig5-overlay.png

.PHONY: paper paper-clean

paper: $(PAPER_MCAP) $(PAPER_PNG) $(PAPER_OVERLAYS) $(PAPER_DIR)/REPORT.md  ## Reproduce the paper's Section IV into results/paper/ (MCAPs, figures, REPORT.md)

# Written to a temporary name and renamed when complete: an interrupted run never
# leaves a file that make would take as up to date.
$(PAPER_DIR)/%.mcap: experiments/paper/%.yaml $(STAMP)
	@mkdir -p $(@D)
	rm -f $(@:.mcap=.part.mcap)
	$(BIN)/baornn run --config $< --out $(@:.mcap=.part.mcap) --force --quiet
	mv -f $(@:.mcap=.part.mcap) $@

$(PAPER_DIR)/%.png: $(PAPER_DIR)/%.mcap
	$(BIN)/baornn plot $< -o $@ --force

$(PAPER_DIR)/fig4-overlay.png: $(PAPER_DIR)/fig4-rect-a.mcap $(PAPER_DIR)/fig4-rect-f.mcap
	$(BIN)/baornn plot $^ -o $@ --force

$(PAPER_DIR)/fig5-overlay.png: $(PAPER_DIR)/fig5-circle-a.mcap $(PAPER_DIR)/fig5-circle-f.mcap
	$(BIN)/baornn plot $^ -o $@ --force

$(PAPER_DIR)/REPORT.md: $(PAPER_MCAP)
	$(BIN)/baornn write-report paper $@ $^

paper-clean:  ## Remove results/paper/
	rm -rf $(PAPER_DIR)
