"""Post-processing of afpform results (fibre angles, comparisons with measurements)."""
