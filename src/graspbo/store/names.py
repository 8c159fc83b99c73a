"""The names a user gives runs and studies: one safe path component each.

A run created from the command line (``graspbo optimize --name``) or the service (a study) keeps
its pictures and summary in a folder of that name next to the store, so the name must be a single
path component that cannot lead outside it: letters, digits and ``_ . -``, starting with a letter
or a digit (so never ``..``, a hidden name or an option), at most 64 characters. Runs the tool
makes itself below such a name (``<run>/robustness``, a campaign's cells) are not user names.
"""

from __future__ import annotations

import re

#: Pattern of a user-given run or study name.
NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$"

_NAME = re.compile(NAME_PATTERN)


def check_run_name(name: str, what: str = "run name") -> str:
    """``name`` when it matches :data:`NAME_PATTERN`.

    Parameters
    ----------
    name : str
        The proposed name.
    what : str
        How the message refers to it (e.g. ``"--name"``).

    Returns
    -------
    str
        ``name`` unchanged.

    Raises
    ------
    ValueError
        Saying what is allowed, when ``name`` is anything else.
    """
    if not isinstance(name, str) or _NAME.fullmatch(name) is None:
        raise ValueError(f"{what} must be 1 to 64 letters, digits, '_', '.' or '-', starting "
                         f"with a letter or a digit; got {name!r}")
    return name


def safe_name_part(text: str, limit: int = 24) -> str:
    """``text`` made usable inside a run name: other characters become ``_``, at most ``limit``.

    Parameters
    ----------
    text : str
        E.g. the stem of an object's file name.
    limit : int
        Longest result.

    Returns
    -------
    str
        Matches :data:`NAME_PATTERN` (``"object"`` when nothing of ``text`` is usable).
    """
    cleaned = re.sub(r"[^A-Za-z0-9_.-]", "_", text).lstrip("_.-")[:limit]
    return cleaned or "object"


#: SQL condition on ``runs.name`` selecting the run named ``?1`` and its child runs
#: (``?1/...``).
FAMILY_SQL = "(name = ?1 OR substr(name, 1, length(?1) + 1) = ?1 || '/')"
