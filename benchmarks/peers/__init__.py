"""Peers for the side-by-side benchmarks (not part of kinecert)."""
