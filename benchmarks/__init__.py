"""Benchmarks: figures measured on real runs, recorded with the machine (see README.md here).

Run each from the repository root as a module: ``python -m benchmarks.<name> --help``."""
