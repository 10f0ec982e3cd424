"""The paper's experiments: reproduce Table I / Table II (and the comparisons it left for later)."""
