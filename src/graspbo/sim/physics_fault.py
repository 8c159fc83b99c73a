"""The failure of a simulation run, in any engine."""

from __future__ import annotations


class PhysicsFault(Exception):
    """A simulation run went wrong; ``reason`` is one of the outcome failure reasons."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


__all__ = ["PhysicsFault"]
