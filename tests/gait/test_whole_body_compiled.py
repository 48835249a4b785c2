"""CasADi functions compiled by the system C compiler and cached on disk (bipedlab.gait.whole_body.compiled)."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from bipedlab.gait.whole_body import compiled
from bipedlab.gait.whole_body.compiled import CompiledFunction
from bipedlab.gait.whole_body.problem import whole_body_model

needs_cc = pytest.mark.skipif(not any(shutil.which(c) for c in ("cc", "gcc")), reason="no C compiler")


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """A fresh cache, compilation on (the suite's conftest turns it off for every other test)."""
    monkeypatch.setenv("BIPEDLAB_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("BIPEDLAB_COMPILE", "1")
    return tmp_path


@pytest.fixture(scope="module")
def feet_pose():
    return whole_body_model("prototype17").feet_pose  # q -> both soles' positions and rotations


def _q(model_n: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1.0, 1.0, model_n)


@needs_cc
def test_the_compiled_function_gives_the_virtual_machines_bits(cache, feet_pose):
    cf = CompiledFunction(feet_pose, background=False)
    assert cf.compiled and cf.compile_time_s > 0 and cf.library.parent == cache
    for seed in range(5):
        q = _q(feet_pose.size1_in(0), seed)
        for a, b in zip(cf(q), feet_pose(q)):
            assert np.array_equal(np.array(a), np.array(b))


@needs_cc
def test_a_second_instance_loads_the_cached_library(cache, feet_pose):
    CompiledFunction(feet_pose, background=False)
    again = CompiledFunction(feet_pose)
    assert again.compiled and again.compile_time_s is None
    assert [p.suffix for p in cache.iterdir()] == [".so"]  # the source and the partial library are gone


def test_without_a_compiler_it_stays_on_the_virtual_machine(cache, feet_pose, monkeypatch):
    monkeypatch.setattr(compiled, "compiler", lambda: None)
    cf = CompiledFunction(feet_pose, background=False)
    q = _q(feet_pose.size1_in(0), 0)
    assert not cf.compiled and not cf.wait() and cf.library is None
    assert np.array_equal(np.array(cf(q)[0]), np.array(feet_pose(q)[0]))


@needs_cc
def test_a_failed_compilation_stays_on_the_virtual_machine(cache, feet_pose, monkeypatch):
    monkeypatch.setattr(compiled, "FLAGS", ("-no-such-flag-xyz",))
    cf = CompiledFunction(feet_pose, background=False)
    assert not cf.compiled and cf.compile_time_s is not None
    assert list(cache.iterdir()) == [cf.library.with_suffix(".failed")]  # the source and the partial library are gone
    q = _q(feet_pose.size1_in(0), 1)
    assert np.array_equal(np.array(cf(q)[1]), np.array(feet_pose(q)[1]))
    again = CompiledFunction(feet_pose, background=False)  # the failure is remembered: no second attempt
    assert not again.compiled and again.compile_time_s is None


@needs_cc
def test_two_instances_of_one_source_share_one_compilation(cache, feet_pose):
    first, second = CompiledFunction(feet_pose), CompiledFunction(feet_pose)
    assert second._build is first._build is not None
    assert second.wait() and first.wait() and first.compile_time_s == second.compile_time_s > 0
    assert [p.suffix for p in cache.iterdir()] == [".so"]


@needs_cc
def test_an_unwritable_cache_or_an_unloadable_library_stays_on_the_virtual_machine(cache, feet_pose):
    blocked = cache / "file"
    blocked.write_text("")
    import os
    os.environ["BIPEDLAB_CACHE_DIR"] = str(blocked / "sub")  # a directory under a file: mkdir fails (monkeypatch restores)
    cf = CompiledFunction(feet_pose, background=False)
    assert not cf.compiled and cf.compile_time_s is None
    os.environ["BIPEDLAB_CACHE_DIR"] = str(cache)
    library = CompiledFunction(feet_pose, background=False).library
    library.write_bytes(b"not a shared library")
    broken = CompiledFunction(feet_pose)
    q = _q(feet_pose.size1_in(0), 2)
    assert not broken.compiled and np.array_equal(np.array(broken(q)[0]), np.array(feet_pose(q)[0]))


def test_compilation_can_be_switched_off(monkeypatch):
    monkeypatch.setenv("BIPEDLAB_COMPILE", "0")
    assert compiled.compiler() is None
