""" "Did you mean …": the closest known name to a misspelt one, and what kind of name it is.

A name the user gives in the wrong place (``run(duraton=1)``, ``plant={"k": 20}``) is looked
up among every kind of name the call accepts (scenario fields, plant options, a controller's
gains), so the message says both the likely spelling and where that name belongs.
"""

from __future__ import annotations

import difflib
from collections.abc import Collection, Iterable, Mapping

from ptc_ndof.errors import ParameterError

__all__ = ["check_names", "closest", "did_you_mean"]


def closest(name: str, kinds: Mapping[str, Collection[str]]) -> tuple[str, str] | None:
    """(known name, its kind) nearest to ``name``: the same name in another kind, else the
    same name but for case, else :func:`difflib.get_close_matches` over every kind (first
    kind first on ties); None when nothing is close."""
    owner = {known: kind for kind, names in reversed(list(kinds.items())) for known in names}
    if name in owner:
        return name, owner[name]
    folded = {known.lower(): known for known in reversed(list(owner))}
    if name.lower() in folded:
        known = folded[name.lower()]
        return known, owner[known]
    match = difflib.get_close_matches(name, list(owner), n=1, cutoff=0.6)
    return (match[0], owner[match[0]]) if match else None


def did_you_mean(name: str, kinds: Mapping[str, Collection[str]]) -> str:
    """A phrase for an error message: "'duration' is a scenario field" when ``name`` exactly
    names something of another kind, "did you mean 'duration' (a scenario field)?" when it is
    close to one, else an empty string. ``kinds`` maps a kind ("a scenario field") to its
    names."""
    found = closest(name, kinds)
    if found is None:
        return ""
    known, kind = found
    if known == name:
        return f"{name!r} is {kind}"
    return f"did you mean {known!r} ({kind})?"


def check_names(
    given: Iterable[str], kinds: Mapping[str, Collection[str]], kind: str, what: str, listing: str
) -> None:
    """ParameterError when a name of ``given`` is not one of ``kinds[kind]``.

    ``what`` names them, "{}" standing for their list ("plant option(s) {}"); each unknown
    one gets :func:`did_you_mean` over every kind; the message ends with ``listing`` ("the
    options are") and the names of ``kind``."""
    known = kinds[kind]
    unknown = [name for name in given if name not in known]
    if unknown:
        hints = "; ".join(f"{n!r}: {did_you_mean(n, kinds) or 'no such name'}" for n in unknown)
        raise ParameterError(
            f"unknown {what.format(unknown)} ({hints}); {listing} {', '.join(sorted(known))}"
        )
