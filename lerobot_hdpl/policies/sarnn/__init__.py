"""Shared SARNN blocks: layers (spatial softmax, heatmaps, conv stacks), config base, core model, policy wrapper."""
