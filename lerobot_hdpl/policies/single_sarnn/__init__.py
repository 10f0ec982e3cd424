"""`single_sarnn`: the single-LSTM SARNN baseline (the seed paper's Fig. 4)."""
