"""Benchmark of grasp optimizers against their peers and against a dense search (the limit).

Run ``PYTHONPATH=bench python -m grasp_peers --help``; ``make bench`` runs the full campaign and
writes ``docs/bench_ungated.md``.
"""
