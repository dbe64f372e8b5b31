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


def corpus_folder(name: str) -> Path:
    """A folder of ../shared/corpus, or a clean skip saying where it was looked for."""
    folder = CORPUS / name
    if not folder.is_dir():
        pytest.skip(f"corpus folder {folder} is absent (it sits beside the repository as "
                    "../shared/corpus; set AUVMODEL_SHARED to point elsewhere)")
    return folder


@pytest.fixture
def corpus_cfd() -> Path:
    return corpus_folder("cfd")


@pytest.fixture
def corpus_wamit() -> Path:
    return corpus_folder("wamit")


@pytest.fixture
def corpus_tracking() -> Path:
    return corpus_folder("tracking")
