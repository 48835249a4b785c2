"""Experiment lookup: `get(name)` imports only the experiment's own module, and finds the same one as full discovery."""

from __future__ import annotations

import subprocess
import sys

import pytest

import bipedlab.experiments as experiments


def test_lookup_by_module_equals_discovery():
    registry = experiments._discover()
    assert len(registry) >= 15
    for name, exp in registry.items():
        found = experiments._from_its_module(name)
        assert found is not None and found.name == name and found.run is exp.run, name


def test_get_imports_only_the_experiments_module():
    code = (
        "import sys, bipedlab.experiments as e; e.get('ch5-walk-absorption');"
        "print(sorted(m for m in sys.modules if m.startswith('bipedlab.experiments.') and not m.split('.')[-1].startswith('_')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "['bipedlab.experiments.base', 'bipedlab.experiments.ch5_walk']"


def test_unknown_name_still_lists_the_known_ones():
    with pytest.raises(experiments.ConfigError, match="ch5-walk"):
        experiments.get("ch5-nosuch")
