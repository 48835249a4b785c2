"""Collecting every problem of a file before reporting, so a user fixes them all in one go."""

from __future__ import annotations

from contextlib import contextmanager
from typing import Iterator

from bipedlab.exceptions import ModelError


class Problems:
    """A list of :class:`ModelError` found while reading one file.

    ``with problems.collect(): ...`` records a ModelError raised inside instead of
    propagating it (the problems of an error that :meth:`raise_all` made are taken
    one by one); :meth:`raise_all` raises one ModelError naming every problem, a
    block of one line each (``source: N problems:`` then ``  (k) ...``; the CLI
    prints it as one ``error:`` block), or nothing if there were none. That
    error's ``problems`` holds the single errors.
    """

    def __init__(self, source: str) -> None:
        self.source = source
        self.errors: list[ModelError] = []

    @contextmanager
    def collect(self) -> Iterator[None]:
        try:
            yield
        except ModelError as exc:
            self.errors.extend(exc.problems or [exc])

    def add(self, message: str, element: str | None = None) -> None:
        self.errors.append(ModelError(message, element=element))

    def raise_all(self) -> None:
        if not self.errors:
            return
        if len(self.errors) == 1:
            raise self.errors[0]
        text = "\n".join(f"  ({k}) {' '.join(str(e).split())}" for k, e in enumerate(self.errors, 1))
        raise ModelError(f"{self.source}: {len(self.errors)} problems:\n{text}", element=self.errors[0].element, problems=tuple(self.errors))
