# `make compare`: BAORNN (5 seeds) against the baselines (jmpi, jmpi-nullspace, qp) on the
# paper's circle and rectangle, and the circle with the tool held down (a 6-D task), default
# scene. Included by the Makefile (BIN, STAMP).
# Configs live in experiments/compare/; runs execute one after another (`make compare`
# without -j) so the step times in the table are measured under the same conditions.
COMPARE_DIR   := results/compare
COMPARE_SEEDS := 0 1 2 3 4
COMPARE_PATHS := circle rectangle circle-down
COMPARE_BASE  := $(foreach t,$(COMPARE_PATHS),$(foreach c,jmpi jmpi-nullspace qp,$(t)-$(c)))
COMPARE_MCAP  := $(COMPARE_BASE:%=$(COMPARE_DIR)/%.mcap) \
                 $(foreach t,$(COMPARE_PATHS),$(COMPARE_SEEDS:%=$(COMPARE_DIR)/$(t)-baornn-seed%.mcap))

.PHONY: compare compare-clean

compare: $(COMPARE_DIR)/COMPARE.md  ## Compare BAORNN with JMPI, null-space and QP baselines into results/compare/
	@cat $<

$(COMPARE_DIR)/%.mcap: experiments/compare/%.yaml $(STAMP)
	@mkdir -p $(@D)
	$(BIN)/baornn run --config $< --out $(@:.mcap=.part.mcap) --force --quiet
	mv -f $(@:.mcap=.part.mcap) $@

# BAORNN seeds: circle-baornn-seed3.mcap from experiments/compare/circle-baornn.yaml
.SECONDEXPANSION:
$(COMPARE_DIR)/%.mcap: experiments/compare/$$(word 1,$$(subst -seed, ,$$*)).yaml $(STAMP)
	@mkdir -p $(@D)
	$(BIN)/baornn run --config $< --seed $(lastword $(subst -seed, ,$*)) \
		--out $(@:.mcap=.part.mcap) --force --quiet
	mv -f $(@:.mcap=.part.mcap) $@

$(COMPARE_DIR)/COMPARE.md: $(COMPARE_MCAP)
	$(BIN)/baornn write-report compare $@ $^

compare-clean:  ## Remove results/compare/
	rm -rf $(COMPARE_DIR)
