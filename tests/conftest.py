"""Shared test paths.  Real files from other projects are read from ../shared/corpus."""
from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
FIXTURES = ROOT / "fixtures"
CISCREA = FIXTURES / "ciscrea"
BAD = FIXTURES / "bad"
SHARED = Path(os.environ.get("AUVMODEL_SHARED", ROOT.parent / "shared"))
CORPUS = SHARED / "corpus"


@pytest.fixture
def corpus_cfd() -> Path:
    folder = CORPUS / "cfd"
    if not folder.is_dir():
        pytest.skip(f"corpus folder {folder} is absent (it sits beside the repository as "
                    "../shared/corpus; set AUVMODEL_SHARED to point elsewhere)")
    return folder
