"""Build of the compiled walking code (``bipedlab.native._tick``: C++ on Pinocchio, MuJoCo and eiquadprog).

Everything else is in pyproject.toml. The extension is compiled against the Pinocchio
(``pin``), MuJoCo and eiquadprog wheels of the build environment and Eigen from ``cmeel-eigen``
(the same wheels the package runs with; ``bipedlab.native`` checks the versions at import).
It is required: the whole-body IK and inverse dynamics exist only compiled (their Python twins
are the tests' references), so a build without a C++ compiler or the build requirements stops
with one line saying what is missing.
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
        raise SystemExit(f"bipedlab: the compiled walking code needs its build requirements ({exc})") from None
    spec = importlib.util.find_spec("pinocchio")
    if spec is None or spec.origin is None:  # pragma: no cover
        raise SystemExit("bipedlab: the compiled walking code needs pinocchio (pip package pin) to build")
    prefix = spec.origin
    while os.path.basename(prefix) != "cmeel.prefix" and prefix != os.path.dirname(prefix):
        prefix = os.path.dirname(prefix)
    mj_dir = os.path.dirname(mujoco.__file__)
    mj_lib = sorted(glob.glob(os.path.join(mj_dir, "libmujoco.so*")))
    if not mj_lib or os.path.basename(prefix) != "cmeel.prefix":  # pragma: no cover
        raise SystemExit("bipedlab: the compiled walking code needs libmujoco and the cmeel prefix of pin to build")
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
            optional=False,
        )
    ]


def _compile_in_parallel() -> None:
    """Compile the extension's translation units in parallel, one per core (each takes minutes on Pinocchio's templates):
    setuptools' own ``build_ext --parallel`` builds several extensions at once, not one extension's files, so
    pybind11's ``ParallelCompile`` (the field's helper for this) patches the compiler's ``compile``."""
    from pybind11.setup_helpers import ParallelCompile

    ParallelCompile("BIPEDLAB_BUILD_JOBS", default=os.cpu_count() or 1).install()


_compile_in_parallel()
setup(ext_modules=_native_extension())
