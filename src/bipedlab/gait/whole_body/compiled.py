"""CasADi functions compiled by the system C compiler, cached on disk: :class:`CompiledFunction`.

A function's generated C source is hashed (with the compiler flags); the shared library of
that hash is looked up in the cache directory (``BIPEDLAB_CACHE_DIR``, else
``~/.cache/bipedlab/casadi``) and built there when missing, by ``cc`` in a background process,
so the first calls run on CasADi's SX virtual machine while it compiles and the later ones
(and every later process) on the compiled code, loaded with ``casadi.external``. Without a C
compiler, when the compilation fails, or with ``BIPEDLAB_COMPILE=0``, the function stays on
the virtual machine. The
generated code makes the same floating-point operations in the same order as the virtual
machine (:mod:`tests.gait.test_whole_body_compiled` checks bit equality).

Measured (prototype17 16-node step, the parametric re-solve's KKT residual, 236 k SX
instructions, 6.4 MB of C, gcc 12): ``-O1`` 41-70 s wall to compile (by load), 0.29 ms per
call against 1.37 ms on the virtual machine; ``-O0`` 35 s, 0.50 ms; ``-O2`` 81 s, 0.29 ms.
"""

from __future__ import annotations

import hashlib
import os
import shlex
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import casadi as ca

FLAGS = ("-O1",)  # -O0 compiles 2x faster and runs 1.7x slower; -O2 compiles slower for nothing (module docstring)


def cache_dir() -> Path:
    """Where compiled functions are kept: ``BIPEDLAB_CACHE_DIR``, else ``~/.cache/bipedlab/casadi``."""
    env = os.environ.get("BIPEDLAB_CACHE_DIR")
    return Path(env) if env else Path.home() / ".cache" / "bipedlab" / "casadi"


def compiler() -> str | None:
    """The system C compiler (``CC``, ``cc`` or ``gcc`` on the path), None without one or with ``BIPEDLAB_COMPILE=0``."""
    if os.environ.get("BIPEDLAB_COMPILE", "1") == "0":
        return None
    for name in (os.environ.get("CC"), "cc", "gcc"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


class CompiledFunction:
    """A CasADi function run compiled once its shared library exists (built in the background), until then on the SX VM.

    Args:
        f: the function (its name names the C symbol).
        background: compile in a background process (True) or wait for it here.
    """

    def __init__(self, f: ca.Function, *, background: bool = True) -> None:
        self.function = f
        self.compile_time_s: float | None = None  # wall time of this process's compilation, None when cached or none
        self._external: ca.Function | None = None
        self._proc: subprocess.Popen | None = None
        self._t0 = 0.0
        self.library: Path | None = None
        cc = compiler()
        if cc is None:
            return
        with tempfile.TemporaryDirectory() as tmp:
            gen = ca.CodeGenerator(f"{f.name()}.c")
            gen.add(f)
            gen.generate(f"{tmp}{os.sep}")
            code = (Path(tmp) / f"{f.name()}.c").read_bytes()
        digest = hashlib.sha256(code + " ".join(FLAGS).encode() + cc.encode()).hexdigest()[:20]
        self.library = cache_dir() / f"{f.name()}_{digest}.so"
        if self.library.exists():
            self._load()
            return
        self.library.parent.mkdir(parents=True, exist_ok=True)
        source = self.library.with_suffix(f".{os.getpid()}.c")
        source.write_bytes(code)
        partial = self.library.with_suffix(f".{os.getpid()}.tmp")
        # the library is moved into place by the same shell (atomic: another process finds a whole library or none),
        # so it lands even when this process exits first
        script = (f"{shlex.join([cc, *FLAGS, '-fPIC', '-shared', str(source), '-o', str(partial)])} && mv -f {shlex.quote(str(partial))} "
                  f"{shlex.quote(str(self.library))}; rm -f {shlex.quote(str(source))} {shlex.quote(str(partial))}")
        self._t0 = time.perf_counter()
        self._proc = subprocess.Popen(["sh", "-c", script], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        if not background:
            self.wait()

    @property
    def compiled(self) -> bool:
        """The compiled code is loaded (it runs from the next call)."""
        self._poll()
        return self._external is not None

    def wait(self) -> bool:
        """Wait for the compilation; True when the compiled code runs from now on."""
        if self._proc is not None:
            self._proc.wait()
        return self.compiled

    def __call__(self, *args):
        self._poll()
        return (self.function if self._external is None else self._external)(*args)

    def _poll(self) -> None:
        if self._proc is None or self._proc.poll() is None:
            return
        self._proc, self.compile_time_s = None, time.perf_counter() - self._t0
        if self.library.exists():
            self._load()

    def _load(self) -> None:
        self._external = ca.external(self.function.name(), str(self.library))
