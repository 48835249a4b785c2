"""Benchmarks: `make bench` runs them all; figures go to benchmarks/RESULTS.md."""
