from __future__ import annotations

from pathlib import Path

import pytest

DATA = Path(__file__).parent / "data"
EXAMPLE_SPLIT = DATA / "example-split"


@pytest.fixture
def example_split() -> Path:
    """The small example split shipped with the tests (made by tests/data/make_example_split.py)."""
    return EXAMPLE_SPLIT
