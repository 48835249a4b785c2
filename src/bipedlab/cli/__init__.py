"""The ``bipedlab`` command line."""
