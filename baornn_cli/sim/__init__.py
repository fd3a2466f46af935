"""Running an experiment: prepare and check its inputs, step the loop, record it, summarise it."""
