"""Bayesian optimization engine, pure numpy/scipy (never imports a simulator)."""
