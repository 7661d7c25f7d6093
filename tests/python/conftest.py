"""Shared fixtures: the repository's files, and the flatnav module of the build under test.

ctest runs these with PYTHONPATH at the build's python/ folder and FLATNAV_SOURCE_DIR and
FLATNAV_CLI set; run by hand, they fall back to the repository and build/.
"""
import os
import pathlib

import pytest

SOURCE = pathlib.Path(os.environ.get("FLATNAV_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture(scope="session")
def depot_yaml():
    return str(SOURCE / "config" / "maps" / "depot.yaml")


@pytest.fixture(scope="session")
def data_maps():
    return SOURCE / "tests" / "data" / "maps"


@pytest.fixture(scope="session")
def cli():
    return os.environ.get("FLATNAV_CLI", str(SOURCE / "build" / "flatnav"))
