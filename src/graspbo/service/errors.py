"""Errors of the study service; the HTTP layer maps each to one status code."""

from __future__ import annotations


class ServiceError(Exception):
    """Base class; ``status`` is the HTTP status code the error is reported with."""

    status = 400


class StudyNotFoundError(ServiceError):
    """No study of that name (or no such trial)."""

    status = 404


class StudyConflictError(ServiceError):
    """The request clashes with the study's state: a trial told twice, a study complete..."""

    status = 409


class InvalidInputError(ServiceError):
    """A well-formed request whose content does not fit the study; names the field.

    Parameters
    ----------
    location : tuple of str or int
        Path of the offending field in the request, e.g. ``("body", "x", 2)``.
    message : str
        What is wrong with it.
    """

    status = 422

    def __init__(self, location: tuple[str | int, ...], message: str) -> None:
        super().__init__(f"{'.'.join(str(p) for p in location)}: {message}")
        self.location = location
        self.message = message
