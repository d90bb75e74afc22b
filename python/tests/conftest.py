import os
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
SHARED_DATA = pathlib.Path(os.environ.get("OBJLOC_SHARED_DATA", REPO.parent / "shared" / "data"))


@pytest.fixture(scope="session")
def repo():
    return REPO


@pytest.fixture(scope="session")
def tiny_dataset():
    return REPO / "crates" / "objloc" / "tests" / "data" / "tiny-dataset"


@pytest.fixture(scope="session")
def shared_data():
    return SHARED_DATA
