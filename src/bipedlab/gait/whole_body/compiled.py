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

import functools
import hashlib
import os
import platform
import shlex
import shutil
import subprocess
import tempfile
import threading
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


_COMPILING: dict[Path, "_Build"] = {}  # this process's running compilations by library, shared by same-hash instances
COMPILE_TIMEOUT_S = 600  # a compilation still running after this is stopped (and remembered as failed) [s]


@functools.lru_cache(maxsize=None)
def _compiler_id(cc: str) -> bytes:
    """What the cached library depends on besides the source and the flags: the compiler's version line and the machine."""
    try:
        version = subprocess.run([cc, "--version"], capture_output=True, timeout=30).stdout.split(b"\n", 1)[0]
    except (OSError, subprocess.SubprocessError):
        version = b""
    return cc.encode() + version + platform.machine().encode()


class _Build:
    """One background compilation: the shell that compiles, moves the library into place and cleans up; the wall time
    from its start to its end, stamped by a thread that waits for it."""

    def __init__(self, script: str) -> None:
        self.t0, self.seconds = time.perf_counter(), None
        # its own session: a Ctrl-C of this process does not cut the compilation off halfway (it lands, or fails and
        # leaves its marker, and cleans up after itself); niced, so that it takes the idle share of the cores
        self.proc = subprocess.Popen(["sh", "-c", script], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        threading.Thread(target=self._stamp, daemon=True).start()

    def _stamp(self) -> None:
        self.proc.wait()
        self.seconds = time.perf_counter() - self.t0

    def done(self) -> bool:
        return self.proc.poll() is not None


def _script(cc: str, source: Path, partial: Path, library: Path) -> str:
    """The shell that compiles ``source`` to ``partial`` and moves it to ``library`` (atomic: another process finds a
    whole library or none), or on failure (or after :data:`COMPILE_TIMEOUT_S`) leaves ``library``'s ``.failed`` marker."""
    q = shlex.quote
    compile_cmd = shlex.join([cc, *FLAGS, "-fPIC", "-shared", str(source), "-o", str(partial)])
    if shutil.which("timeout"):
        compile_cmd = f"timeout {COMPILE_TIMEOUT_S} {compile_cmd}"
    if shutil.which("nice"):
        compile_cmd = f"nice -n 10 {compile_cmd}"
    failed = library.with_suffix(".failed")
    return f"{compile_cmd} && mv -f {q(str(partial))} {q(str(library))} || touch {q(str(failed))}; rm -f {q(str(source))} {q(str(partial))}"


class CompiledFunction:
    """A CasADi function run compiled once its shared library exists (built in the background), until then on the SX VM.

    A compilation that failed (or timed out) leaves a ``.failed`` marker beside where its library would be, and the
    function stays on the virtual machine in every later process too (delete the marker to try again). Two instances
    of one source in a process share one compilation; two processes may both compile it (the later ``mv`` wins, with an
    identical library). A cache directory that cannot be written, or a library that does not load, leaves the function
    on the virtual machine.

    Args:
        f: the function (its name names the C symbol).
        background: compile in a background process (True) or wait for it here.
    """

    def __init__(self, f: ca.Function, *, background: bool = True) -> None:
        self.function = f
        self.compile_time_s: float | None = None  # wall time of this process's compilation, None when cached or none
        self._external: ca.Function | None = None
        self._build: _Build | None = None
        self.library: Path | None = None
        cc = compiler()
        if cc is None:
            return
        with tempfile.TemporaryDirectory() as tmp:
            gen = ca.CodeGenerator(f"{f.name()}.c")
            gen.add(f)
            gen.generate(f"{tmp}{os.sep}")
            code = (Path(tmp) / f"{f.name()}.c").read_bytes()
        digest = hashlib.sha256(code + " ".join(FLAGS).encode() + _compiler_id(cc)).hexdigest()[:20]
        self.library = cache_dir() / f"{f.name()}_{digest}.so"
        if self.library.exists():
            self._load()
        elif not self.library.with_suffix(".failed").exists():
            self._build = _COMPILING.get(self.library) or self._start(cc, code)
        if self._build is not None and not background:
            self.wait()

    def _start(self, cc: str, code: bytes) -> _Build | None:
        try:
            self.library.parent.mkdir(parents=True, exist_ok=True)
            fd, name = tempfile.mkstemp(suffix=".c", prefix=f"{self.library.stem}.", dir=self.library.parent)
            with os.fdopen(fd, "wb") as out:
                out.write(code)
        except OSError:
            return None  # a cache that cannot be written: the virtual machine
        source = Path(name)
        build = _COMPILING[self.library] = _Build(_script(cc, source, source.with_suffix(".so.tmp"), self.library))
        return build

    @property
    def compiled(self) -> bool:
        """The compiled code is loaded (it runs from the next call)."""
        self._poll()
        return self._external is not None

    def wait(self) -> bool:
        """Wait for the compilation; True when the compiled code runs from now on."""
        if self._build is not None:
            self._build.proc.wait()
            while self._build.seconds is None:  # the stamping thread's last instruction
                time.sleep(1e-3)
        return self.compiled

    def __call__(self, *args):
        self._poll()
        return (self.function if self._external is None else self._external)(*args)

    def _poll(self) -> None:
        if self._build is None or not self._build.done() or self._build.seconds is None:
            return
        self.compile_time_s = self._build.seconds
        _COMPILING.pop(self.library, None)
        self._build = None
        if self.library.exists():
            self._load()

    def _load(self) -> None:
        try:
            self._external = ca.external(self.function.name(), str(self.library))
        except RuntimeError:
            self._external = None  # e.g. a library of another machine in a shared cache: the virtual machine
