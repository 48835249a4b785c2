"""Which joint is on which board channel (4 motors per board, thesis A.2)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

from bipedlab.exceptions import ConfigError
from bipedlab.joints.codec import CHANNELS


@dataclass(frozen=True)
class BoardLayout:
    """Joint names per board; board ids are the positions 0..n-1.

    Attributes:
        boards: per board, up to 4 joint names (``None`` for an unused channel).
    """

    boards: tuple[tuple[str | None, ...], ...]

    def __post_init__(self) -> None:
        if not self.boards:
            raise ConfigError("a board layout needs at least one board", field="boards")
        seen: set[str] = set()
        for bid, chans in enumerate(self.boards):
            if len(chans) > CHANNELS:
                raise ConfigError(f"board {bid} has {len(chans)} channels; a board drives {CHANNELS} motors", field="boards")
            for name in chans:
                if name is None:
                    continue
                if name in seen:
                    raise ConfigError(f"joint {name!r} is on two board channels", field="boards")
                seen.add(name)

    @staticmethod
    def pack(joints: Sequence[str]) -> "BoardLayout":
        """Fill boards with ``joints`` in order, 4 per board."""
        js = list(joints)
        boards = tuple(tuple(js[i : i + CHANNELS]) for i in range(0, len(js), CHANNELS))
        return BoardLayout(boards=boards)

    @property
    def board_ids(self) -> tuple[int, ...]:
        return tuple(range(len(self.boards)))

    @property
    def joints(self) -> tuple[str, ...]:
        return tuple(n for chans in self.boards for n in chans if n is not None)

    def channels(self, board_id: int) -> tuple[str | None, str | None, str | None, str | None]:
        """The 4 channel joint names of ``board_id`` (padded with None).

        Raises:
            ConfigError: unknown board id (names the valid ones).
        """
        self.check_board(board_id)
        chans = tuple(self.boards[board_id])
        return chans + (None,) * (CHANNELS - len(chans))  # type: ignore[return-value]

    def check_board(self, board_id: int) -> None:
        if not isinstance(board_id, int) or not 0 <= board_id < len(self.boards):
            raise ConfigError(
                f"unknown board id {board_id!r}; boards: {', '.join(map(str, self.board_ids))}", field="board_id"
            )

    def locate(self, joint: str) -> tuple[int, int]:
        """(board id, channel) of ``joint``.

        Raises:
            ConfigError: the joint is on no board.
        """
        for bid, chans in enumerate(self.boards):
            if joint in chans:
                return bid, chans.index(joint)
        raise ConfigError(f"joint {joint!r} is on no board; joints: {', '.join(self.joints)}", field="joint")
