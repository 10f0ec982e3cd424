"""`hierarchical_sarnn`: Left-, Right- and Union-LSTM SARNN (the seed paper's model)."""
