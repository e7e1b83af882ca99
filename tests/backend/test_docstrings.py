"""Docstrings are reference, not a lab notebook: a screen at most per module, numpydoc sections only."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

import babbler

PACKAGE = Path(babbler.__file__).parent
CHECKED = ("brain", "memory", "learners", "teachers/vowel_teachers.py")
SCREEN = 45  # lines
GOOGLE_SECTION = re.compile(r"^\s*(Args|Arguments|Parameters|Attributes|Returns|Raises|Yields):\s*$", re.MULTILINE)


def _modules() -> list[Path]:
    paths: list[Path] = []
    for part in CHECKED:
        path = PACKAGE / part
        paths.extend(sorted(path.rglob("*.py")) if path.is_dir() else [path])
    return paths


def _docstrings(tree: ast.Module) -> list[tuple[str, str]]:
    found = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            doc = ast.get_docstring(node, clean=False)
            if doc:
                found.append((getattr(node, "name", "module"), doc))
    return found


@pytest.mark.parametrize("path", _modules(), ids=lambda path: str(path.relative_to(PACKAGE)))
def test_module_docstring_fits_a_screen_and_sections_are_numpydoc(path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    module_doc = ast.get_docstring(tree, clean=False) or ""
    assert len(module_doc.splitlines()) <= SCREEN, "move history and measurements to docs/decisions/"
    google = [name for name, doc in _docstrings(tree) if GOOGLE_SECTION.search(doc)]
    assert not google, f"Google-style sections in {google}"


def test_the_check_finds_a_google_section():
    assert GOOGLE_SECTION.search('"""Do it.\n\n    Args:\n        x: a number.\n    """')
    assert not GOOGLE_SECTION.search('"""Do it.\n\n    Parameters\n    ----------\n    x : float\n    """')
