"""The simulated hand: its specification (dimensions, limits, gains) and its URDF."""
