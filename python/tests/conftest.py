"""The module under test is python/splitsum (found through this file's folder) over the built
libsplitsum.so named by SPLITSUM_LIBRARY; the CLI to compare against is SPLITSUM."""
import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("SPLITSUM")
    if not path or not os.access(path, os.X_OK):
        pytest.skip("SPLITSUM (the CLI to compare with) is not set")
    return path
