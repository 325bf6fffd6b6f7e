"""Numbers for tables: a value that rounds to zero prints as 0.00, never -0.00; none prints as a dash."""
from __future__ import annotations


def num(v, fmt: str = "{:.2f}", none: str = "-") -> str:
    if v is None:
        return none
    text = fmt.format(v)
    return text[1:] if text.startswith("-") and not any(ch in "123456789" for ch in text) else text
