"""`make bench`: run every benchmark module, then rebuild benchmarks/RESULTS.md.

Each ``benchmarks/<topic>.py`` has a ``main()`` that measures and writes its
figures (with the command and the machine) to ``benchmarks/results/<topic>.md``;
RESULTS.md is those files, in order, under one header.

    python -m benchmarks.run            # run all, then collect
    python -m benchmarks.run gait knee  # run some, then collect
    python -m benchmarks.run --collect  # only rebuild RESULTS.md
"""

from __future__ import annotations

import importlib
import platform
import sys
import traceback
from pathlib import Path

HERE = Path(__file__).resolve().parent
SKIP = {"__init__", "run"}


def topics() -> list[str]:
    return sorted(p.stem for p in HERE.glob("*.py") if p.stem not in SKIP and not p.stem.startswith("_"))


def collect() -> Path:
    parts = [
        "# Benchmark results\n",
        "Figures recorded by `make bench` (`python -m benchmarks.run`); each section names the command that",
        "produced it and the machine. Timings on shared 2-core machines are noisy: sections compare ratios",
        "measured side by side in one run and quote medians.\n",
    ]
    for md in sorted((HERE / "results").glob("*.md")):
        lines = md.read_text().strip().splitlines()
        if lines and lines[0].startswith("#"):
            lines = lines[1:]  # replaced by the section title below
        body = "\n".join("###" + ln.lstrip("#") if ln.startswith("#") else ln for ln in lines)
        parts.append(f"## {md.stem}\n\n{body.strip()}\n")
    out = HERE / "RESULTS.md"
    out.write_text("\n".join(parts))
    return out


def main(argv: list[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    failed = []
    if "--collect" not in args:
        chosen = args or topics()
        print(f"machine: {platform.machine()}, {platform.processor() or 'cpu'}, python {platform.python_version()}")
        for topic in chosen:
            print(f"== benchmarks.{topic}")
            try:
                importlib.import_module(f"benchmarks.{topic}").main()
            except Exception:  # keep going: one broken benchmark must not hide the others
                traceback.print_exc()
                failed.append(topic)
    print(f"wrote {collect()}")
    if failed:
        print(f"failed: {', '.join(failed)}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
