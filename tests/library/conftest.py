"""A small gait library (2 speeds x 2 step times, 8 nodes), built once for the library tests."""

from __future__ import annotations

import pytest

from bipedlab.library import STORE_FILE, LibrarySpec, LibraryStore, build_library

SMALL = dict(robot="prototype17", speeds_m_s=(0.28, 0.32), step_times_s=(0.19, 0.21), nodes=8)


@pytest.fixture(scope="session")
def small_library(tmp_path_factory):
    out = tmp_path_factory.mktemp("library")
    spec = LibrarySpec(**SMALL)
    with LibraryStore(out / STORE_FILE) as store:
        summary = build_library(spec, store)
    return out, spec, summary
