"""Bad-file tests: a built-in file with one edit, and the one clear error it must give."""
from pathlib import Path

import pytest

from typedtoml import ConfigError


def edited(src: Path, tmp_path: Path, old: str, new: str, name: str | None = None) -> Path:
    """`src` with the first `old` replaced by `new`, written into tmp_path (`old` must be there)."""
    text = src.read_text()
    assert old in text, f"{old!r} not in {src}"
    out = tmp_path / (name or src.name)
    out.write_text(text.replace(old, new, 1))
    return out


def raises(fn, path: Path, key: str, words: str):
    """fn(path) raises a ConfigError naming the file, the key and the problem."""
    assert key and words, "name the key and the words of the problem the message must hold"
    with pytest.raises(ConfigError) as e:
        fn(path)
    msg = str(e.value)
    assert str(path) in msg and f"'{key}'" in msg and words in msg, msg
