"""The CLI fuzzer: every command and option from the CLI's own definition, every experiment's --set keys.

:func:`cases` enumerates hostile inputs (nan, +-inf, 0, -1, 1e308, 1e-308, '', 'abc', long
strings, huge integers, reversed and zero-step ranges, bad files) from the click tree of
``bipedlab`` and the experiments' config dataclasses. :func:`run_case` runs one in-process
through :func:`bipedlab.cli.main.main` with a time bound; :func:`problems` lists what broke the
CLI's promise:

- the exit code is not in {0, 2, 3};
- a traceback reached the terminal, or an error exit did not print exactly one ``error:`` line;
- exit 0 with NaN or inf in ``metrics.json``;
- the case did not end within its time bound.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import re
import signal
import time
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

FLOATS = ("nan", "inf", "-inf", "0", "-1", "1e308", "-1e308", "1e-308", "", "abc")
INTS = ("0", "-1", "1e3", "", "abc", str(10**30), str(-(10**30)), "9223372036854775808")
STRINGS = ("", "abc", "x" * 300, "\u00e9\u00e9", "../..", "-")
RANGES = ("10:20:1e-9", "10:1e308:1", "20:10:1", "10:20:0", "0.3:0.6:1e-12", "nan:1:0.1", "1:2:-1", "", "abc", "1,,2", "1e308")
PATHS = ("", "x" * 300, "/dev/null", "/etc/passwd/x", "{binary}", "{deep_json}", "{dir}", "{missing}")

# A valid, cheap run of every command: a hostile value replaces one of these (or is added).
BASE: dict[str, dict[str, Any]] = {
    "balance": {"robot": "theta", "out": "{out}", "stand_s": "0.2"},
    "design": {"out": "{out}", "gait": "analytic"},
    "catalog": {"out": "{out}"},
    "gait": {"out": "{out}", "nodes": "8", "replay": False},
    "report": {"folder": "{run}"},
    "replay": {"folder": "{run}", "serve_s": "0.05"},
    "robots": {},
    "show": {"robot": "theta"},
    "export": {"robot": "theta", "format": "urdf", "out": "{out}/robot.urdf"},
    "walk": {"out": "{out}", "no_video": True, "steps": "1"},
    "joints layout": {},
    "joints link": {"duration_s": "0.5", "out": "{out}"},
    "posture walk": {"out": "{out}", "fast": True},
    "posture analyze": {"out": "{out}", "fast": True},
    "posture scara": {"out": "{out}", "fast": True},
    "sweep design": {"masses": "10", "speeds": "0.5", "voltages": "42", "evaluator": "analytic", "out": "{out}"},
    "experiment list": {},
    "library build": {"speeds": "0.3", "step_times": "0.2", "nodes": "8", "max_iterations": "30", "check_points": "0", "out": "{out}"},
    "library show": {"library": "{run}"},
}
SKIP = {"joints firmware-test": "builds the C firmware (make); tested in tests/joints"}
RANGE_OPTIONS = {"masses", "speeds", "voltages", "voltage"}


@dataclass(frozen=True)
class Case:
    """One hostile input: ``argv`` (with ``{out}`` etc. placeholders) and where it came from."""

    command: str
    param: str
    value: str
    argv: tuple[str, ...]

    @property
    def label(self) -> str:
        return f"{self.command} {self.param}={self.value[:40]!r}"


@dataclass
class Outcome:
    case: Case
    argv: list[str]
    rc: int | None
    out: str
    err: str
    elapsed_s: float
    out_dir: Path
    metrics_text: str | None = None
    timed_out: bool = False
    extra: list[str] = field(default_factory=list)


class CaseTimeout(BaseException):
    """Raised by SIGALRM in the case's thread (a BaseException: the CLI's guards must not swallow it)."""


def leaf_commands(cli: Any, prefix: str = "") -> dict[str, Any]:
    """``{"sweep design": command, ...}`` of every runnable command in the click tree."""
    found = {}
    for name, sub in sorted(getattr(cli, "commands", {}).items()):
        path = f"{prefix} {name}".strip()
        if getattr(sub, "commands", None):
            found.update(leaf_commands(sub, path))
        else:
            found[path] = sub
    return found


def _kind(param: Any) -> str:
    desc = getattr(param, "type_descriptor", None)
    ann = getattr(desc, "annotation", None)
    if getattr(param, "is_flag", False) or ann is bool:
        return "flag"
    if getattr(desc, "is_choice", False):
        return "choice"
    if getattr(desc, "is_path", False):
        return "path"
    if ann is float:
        return "float"
    if ann is int:
        return "int"
    return "str"


def render(command: Any, values: dict[str, Any]) -> list[str]:
    """argv of ``command`` (without its path) for ``values`` by parameter name."""
    args: list[str] = []
    for param in command.params:
        if param.name not in values or getattr(param, "opts", None) is None:
            continue
        v = values[param.name]
        if param.param_type_name == "argument":
            args.append(str(v))
        elif v is True:
            args.append(param.opts[0])
        elif v is False:
            if getattr(param, "secondary_opts", None):
                args.append(param.secondary_opts[0])
        else:
            for item in v if isinstance(v, list) else [v]:
                args += [param.opts[0], str(item)]
    return args


def hostile_values(param: Any) -> tuple[str, ...]:
    kind = _kind(param)
    if param.name in RANGE_OPTIONS:
        return RANGES
    return {"float": FLOATS, "int": INTS, "path": PATHS, "choice": ("", "abc", "x" * 300), "str": STRINGS + FLOATS[:3]}.get(kind, ())


def command_cases(cli: Any) -> list[Case]:
    """Every (command, option, hostile value) of the CLI, on a cheap valid base run."""
    out = []
    for path, command in leaf_commands(cli).items():
        if path in SKIP or path == "experiment run":
            continue
        if path not in BASE:
            raise AssertionError(f"the fuzzer has no base run for the new command {path!r}: add it to BASE")
        for param in command.params:
            if param.name == "help" or _kind(param) == "flag":
                continue
            for value in hostile_values(param):
                argv = [*path.split(), *render(command, {**BASE[path], param.name: value})]
                out.append(Case(path, param.name, value, tuple(argv)))
    return out


def _field_values(hint: Any) -> tuple[str, ...]:
    origin = typing.get_origin(hint)
    args = [a for a in typing.get_args(hint) if a is not type(None)]
    if origin in (typing.Union, getattr(__import__("types"), "UnionType", None)) and args:
        return _field_values(args[0]) + ("none",)
    if origin in (tuple, list):
        return ("", "nan", "1,nan", "1e308", "-1", "0", "abc", ",".join(["1"] * 100000))
    if hint is float:
        return FLOATS
    if hint is int:
        return INTS
    if hint is bool:
        return ("abc", "")
    return STRINGS


def experiment_cases() -> list[Case]:
    """Every experiment's every --set key with hostile values (on the --fast variant)."""
    from bipedlab import experiments

    out = []
    for name in experiments.names():
        exp = experiments.get(name)
        hints = typing.get_type_hints(exp.config_type)
        for f in dataclasses.fields(exp.config_type):
            for value in _field_values(hints.get(f.name)):
                argv = ("experiment", "run", name, "--out", "{out}", "--fast", "--set", f"{f.name}={value}")
                out.append(Case(f"experiment run {name}", f.name, value, argv))
    return out


def cases(cli: Any) -> list[Case]:
    return command_cases(cli) + experiment_cases()


def materialize(case: Case, tmp: Path) -> tuple[list[str], Path]:
    """Fill the placeholders of ``case.argv`` with files under ``tmp``; returns (argv, out folder)."""
    out = tmp / "out"
    run = tmp / "run"
    run.mkdir(exist_ok=True)
    (run / "metrics.json").write_text('{"experiment": "fuzz", "x_m": 1.0}\n')
    binary = tmp / "binary.bin"
    binary.write_bytes(bytes(range(256)) * 64)
    deep = tmp / "deep.json"
    deep.write_text("[" * 100_000 + "]" * 100_000)
    (tmp / "dir").mkdir(exist_ok=True)
    subs = {"{out}": str(out), "{run}": str(run), "{binary}": str(binary), "{deep_json}": str(deep), "{dir}": str(tmp / "dir"), "{missing}": str(tmp / "missing.csv")}
    argv = []
    for a in case.argv:
        for k, v in subs.items():
            a = a.replace(k, v)
        argv.append(a)
    return argv, out


def run_case(case: Case, tmp: Path, *, time_limit_s: float = 60.0) -> Outcome:
    """Run ``case`` in-process (``bipedlab.cli.main.main``) with stdout/stderr captured and SIGALRM as the time bound."""
    from bipedlab.cli.main import main

    argv, out_dir = materialize(case, tmp)
    so, se = io.StringIO(), io.StringIO()

    def alarm(signum, frame):  # noqa: ARG001
        raise CaseTimeout()

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, time_limit_s)
    t0 = time.perf_counter()
    rc, timed_out = None, False
    try:
        with contextlib.redirect_stdout(so), contextlib.redirect_stderr(se):
            rc = main(argv)
    except CaseTimeout:
        timed_out = True
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    elapsed = time.perf_counter() - t0
    metrics = out_dir / "metrics.json"
    text = metrics.read_text() if metrics.is_file() else None
    return Outcome(case, argv, rc, so.getvalue(), se.getvalue(), elapsed, out_dir, text, timed_out)


_NONFINITE = re.compile(r"\b(NaN|-?Infinity)\b")


def problems(o: Outcome) -> list[str]:
    """What in ``o`` breaks the CLI's promise (empty: nothing)."""
    found = []
    if o.timed_out:
        return [f"did not end within its time bound ({o.elapsed_s:.0f} s)"]
    if o.rc not in (0, 2, 3):
        found.append(f"exit code {o.rc}")
    if "Traceback (most recent call last)" in o.out + o.err:
        found.append("a traceback on the terminal")
    err_lines = [ln for ln in o.err.splitlines() if ln.strip()]
    if o.rc in (2, 3):
        errors = [ln for ln in err_lines if ln.startswith("error:")]
        if len(errors) != 1:
            found.append(f"{len(errors)} 'error:' lines")
        elif err_lines[0] != errors[0]:
            found.append(f"output before the error line: {err_lines[0][:100]!r}")
    if o.rc == 0 and o.metrics_text is not None:
        if _NONFINITE.search(o.metrics_text):
            found.append("NaN/inf in metrics.json with exit 0")
        try:
            data = json.loads(o.metrics_text)
        except ValueError:
            found.append("unreadable metrics.json with exit 0")
        else:
            if isinstance(data, dict) and data.get("nonfinite_metrics"):
                found.append(f"exit 0 with non-finite metrics {data['nonfinite_metrics']}")
    return found


def describe(o: Outcome, issues: list[str]) -> str:
    tail = (o.err.strip().splitlines() or [""])[-1][:200]
    return f"{o.case.label}: {'; '.join(issues)} (rc {o.rc}, {o.elapsed_s:.1f} s): {tail}"
