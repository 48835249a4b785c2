"""Build of the optional compiled walking tick (``bipedlab.native._tick``, C++ on Pinocchio and MuJoCo).

Everything else is in pyproject.toml. The extension is compiled against the Pinocchio
(``pin``) and MuJoCo wheels of the build environment and Eigen from ``cmeel-eigen``
(the same wheels the package runs with; ``bipedlab.native`` checks the versions at import).
It is optional: without a C++ compiler the package installs without it and walks with the
Python controller.
"""

from __future__ import annotations

import glob
import importlib.util
import os

from setuptools import Extension, setup


def _native_extension() -> list[Extension]:
    try:
        import mujoco
        import pybind11
    except ImportError as exc:  # pragma: no cover - build requirements missing
        print(f"bipedlab: not building the compiled walking tick ({exc})")
        return []
    spec = importlib.util.find_spec("pinocchio")
    if spec is None or spec.origin is None:  # pragma: no cover
        print("bipedlab: not building the compiled walking tick (pinocchio not found)")
        return []
    prefix = spec.origin
    while os.path.basename(prefix) != "cmeel.prefix" and prefix != os.path.dirname(prefix):
        prefix = os.path.dirname(prefix)
    mj_dir = os.path.dirname(mujoco.__file__)
    mj_lib = sorted(glob.glob(os.path.join(mj_dir, "libmujoco.so*")))
    if not mj_lib or os.path.basename(prefix) != "cmeel.prefix":  # pragma: no cover
        print("bipedlab: not building the compiled walking tick (libmujoco or the cmeel prefix not found)")
        return []
    lib = os.path.join(prefix, "lib")
    return [
        Extension(
            "bipedlab.native._tick",
            sources=sorted(glob.glob("src/bipedlab/native/*.cpp")),
            depends=sorted(glob.glob("src/bipedlab/native/*.hpp")),
            include_dirs=[pybind11.get_include(), os.path.join(prefix, "include"), os.path.join(prefix, "include", "eigen3"), os.path.join(mj_dir, "include")],
            library_dirs=[lib],
            libraries=["pinocchio_default", "boost_serialization", "eiquadprog"],
            extra_objects=[mj_lib[-1]],
            # the libraries are the ones `import pinocchio` / `import mujoco` load first (bipedlab.native
            # imports both before the extension); the rpaths find them in an installed site-packages too
            extra_link_args=["-Wl,-rpath,$ORIGIN/../../cmeel.prefix/lib", "-Wl,-rpath,$ORIGIN/../../mujoco"],
            define_macros=[("BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", None), ("BOOST_MPL_LIMIT_LIST_SIZE", "30"), ("BOOST_MPL_LIMIT_VECTOR_SIZE", "30"), ("BOOST_FUSION_INVOKE_MAX_ARITY", "12")],
            extra_compile_args=["-std=c++17", "-O2", "-g0", "-fvisibility=hidden", "-Wno-deprecated-declarations"],
            language="c++",
            optional=True,
        )
    ]


setup(ext_modules=_native_extension())
