import importlib

import pytest


@pytest.mark.parametrize("package", ["bipedlab.actuators", "bipedlab.sweep"])
def test_every_exported_name_exists(package):
    mod = importlib.import_module(package)
    for name in mod.__all__:
        assert hasattr(mod, name), f"{package}.{name} is exported but missing"
