"""What run logs say: metrics, the report renderer, figures, the paper report and comparisons."""
