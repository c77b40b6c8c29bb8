"""Benchmarks: `python -m benchmarks [SECTION ...]` prints the figures the README quotes."""
