"""Peterson & Barney's (1952) per-token F1/F2 (``shared/pb_tokens.json``) as arrays, read once per process.

Peterson, G. E. & Barney, H. L. (1952), "Control methods used in a study of the vowels", J. Acoust.
Soc. Am. 24(2), 175-184; the file's ``source`` field names the per-token transcription used.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from babbler.errors import InvalidInput
from babbler.paths import SHARED_DIR

PB_TOKENS_JSON = SHARED_DIR / "pb_tokens.json"


@dataclass(frozen=True)
class PBTokens:
    """Peterson & Barney's (1952) per-token formants.

    Attributes
    ----------
    speakers : ndarray, shape (n,), object
        "man", "woman" or "child".
    vowels : ndarray, shape (n,), object
        Babbler's vowel keys ("a", "iy", ...).
    ipa : ndarray, shape (n,), object
        IPA symbols.
    f1, f2 : ndarray, shape (n,), float64
        Hz.
    """

    speakers: np.ndarray
    vowels: np.ndarray
    ipa: np.ndarray
    f1: np.ndarray
    f2: np.ndarray


def pb_tokens_from_document(document: Mapping[str, Any]) -> PBTokens:
    """Read the parsed ``shared/pb_tokens.json`` (``columns``, ``types``, ``tokens``) into :class:`PBTokens`.

    Raises
    ------
    InvalidInput
        A column is missing.
    """
    columns = list(document["columns"])
    missing = {"type", "vowel", "ipa", "f1", "f2"} - set(columns)
    if missing:
        raise InvalidInput(f"pb_tokens: missing column(s) {', '.join(sorted(missing))}")
    tokens = document["tokens"]
    types = document.get("types", {})

    def column(name: str) -> list[Any]:
        position = columns.index(name)
        return [token[position] for token in tokens]

    return PBTokens(
        speakers=np.array([types.get(code, code) for code in column("type")], dtype=object),
        vowels=np.array(column("vowel"), dtype=object),
        ipa=np.array(column("ipa"), dtype=object),
        f1=np.array(column("f1"), dtype=np.float64),
        f2=np.array(column("f2"), dtype=np.float64),
    )


@functools.cache
def pb_tokens() -> PBTokens:
    """The tokens of :data:`PB_TOKENS_JSON` (cached; treat the arrays as read-only)."""
    with PB_TOKENS_JSON.open(encoding="utf-8") as handle:
        return pb_tokens_from_document(json.load(handle))
