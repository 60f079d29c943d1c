"""rnea's benchmarks: ``python benchmarks/run.py --help`` (see run.py)."""
