"""Shared fixtures: the package from the build folder (PYTHONPATH set by ctest) and small scenes."""
import os
import pathlib

import pytest

SOURCE = pathlib.Path(__file__).resolve().parents[2]
SHARED = SOURCE.parent / "shared"


@pytest.fixture(scope="session")
def paper1():
    import fruitcover
    return fruitcover.Scene(scenario="paper-1")


@pytest.fixture(scope="session")
def shared_dir():
    """The paper authors' Gazebo assets beside the checkout; CI fails loudly without them."""
    if not (SHARED / "gazebo").is_dir():
        if os.environ.get("CI"):
            pytest.fail(f"{SHARED / 'gazebo'} is missing")
        pytest.skip("no ../shared/gazebo beside the checkout")
    return SHARED / "gazebo"


@pytest.fixture(scope="session")
def cli():
    exe = os.environ.get("FRUITCOVER_EXE")
    if not exe:
        pytest.fail("FRUITCOVER_EXE is not set (ctest sets it to the fruitcover executable)")
    return exe
