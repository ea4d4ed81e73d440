"""Names of the entries of a kernel array, generated from the kernel's own index constants.

A kernel addresses its arrays by index constants (``engine.kernel.C_*``, ``hydraulics.kernel.ACC_*``, ...); the
Python side names the entries. :func:`names_in_order` builds the name list from a mapping *constant -> name*, so the
position of a name is the kernel's index and a missing or doubled entry fails at import, not as a wrong signal.
"""

from __future__ import annotations

from collections.abc import Mapping


def names_in_order(by_index: Mapping[int, str], size: int, what: str) -> tuple[str, ...]:
    """Names of an array of ``size`` entries, in index order, from ``{index constant: name}``.

    Raises RuntimeError (a programming error, not user input) unless the indices are exactly 0 .. size-1 and the
    names distinct; ``what`` names the array in the message."""
    idx = sorted(by_index)
    names = [by_index[i] for i in idx]
    if idx != list(range(size)) or len(set(names)) != len(names):
        missing = sorted(set(range(size)) - set(idx))
        extra = [i for i in idx if not 0 <= i < size]
        raise RuntimeError(
            f"layout names of {what}: {len(by_index)} names for {size} entries (missing indices "
            f"{missing}, out of range {extra}, names must be distinct)"
        )
    return tuple(names)
