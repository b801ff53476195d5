"""The undo stack, modelled on Qt's QUndoStack.

`push` runs the command; a command with the same non-None `merge_id` as the top one merges into
it (a whole drag is one step) until `close_merge()` (mouse release), an undo or redo, a macro
boundary or the clean index intervenes. The clean index marks the saved state; macros group a
compound edit into one step; `limit` bounds the number of steps kept.

Every operation returns what it changed, for the mesh regeneration: the set of dirty segment
indices, or None when the structure changed (rebuild all).

Where this differs from Qt, on purpose: a command that changes nothing (`obsolete`) pushed on
its own leaves the redo steps alone; an empty macro adds no step; `abort_macro` rolls back a
compound edit that could not be finished.
"""

from __future__ import annotations

from gforce.editor.commands import Command
from gforce.track.model import Track


def union(a: set[int] | None, b: set[int] | None) -> set[int] | None:
    """Dirty sets combined: None (rebuild all) wins."""
    return None if a is None or b is None else a | b


class Macro(Command):
    """Commands grouped into one undo step; they were applied when they were pushed."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.children: list[Command] = []

    def do(self, track: Track) -> None:
        for cmd in self.children:
            cmd.do(track)

    def undo(self, track: Track) -> None:
        for cmd in reversed(self.children):
            cmd.undo(track)

    def dirty(self, track: Track) -> set[int] | None:
        out: set[int] | None = set()
        for cmd in self.children:
            out = union(out, cmd.dirty(track))
        return out


class CommandStack:
    def __init__(self, limit: int = 0) -> None:
        self._commands: list[Command] = []
        self._index = 0  # commands below it are done; from it on they are undone (redo)
        self._clean = 0  # -1: the saved state was discarded
        self._macros: list[Macro] = []
        self._merge_open = False
        self._limit = 0
        self.limit = limit

    # --- state ------------------------------------------------------------------------------
    @property
    def index(self) -> int:
        return self._index

    @property
    def clean_index(self) -> int:
        return self._clean

    def __len__(self) -> int:
        return len(self._commands)

    @property
    def limit(self) -> int:
        """Most undo steps kept (0: no limit); the oldest go first."""
        return self._limit

    @limit.setter
    def limit(self, value: int) -> None:
        if value < 0:
            raise ValueError("the undo limit is a count of steps, 0 for no limit")
        self._limit = value
        self._trim()

    def in_macro(self) -> bool:
        return bool(self._macros)

    def can_undo(self) -> bool:
        return not self._macros and self._index > 0

    def can_redo(self) -> bool:
        return not self._macros and self._index < len(self._commands)

    def undo_text(self) -> str:
        return self._commands[self._index - 1].text if self.can_undo() else ""

    def redo_text(self) -> str:
        return self._commands[self._index].text if self.can_redo() else ""

    def top(self) -> Command | None:
        """The step undo would take back (None at the bottom)."""
        return self._commands[self._index - 1] if self._index else None

    def latest(self) -> Command | None:
        """The command the next push would merge with: the last one in the open macro, or
        the top step."""
        if self._macros:
            children = self._macros[-1].children
            return children[-1] if children else None
        return self.top()

    def drop_latest_if_obsolete(self) -> None:
        """After a correction of the latest command: forget it if it now changes nothing."""
        cmd = self.latest()
        if cmd is None or not cmd.obsolete:
            return
        if self._macros:
            self._macros[-1].children.pop()
        else:
            self._commands.pop(self._index - 1)
            self._index -= 1
            if self._clean > self._index:
                self._clean = -1

    def distance_to(self, cmd: Command | None) -> int | None:
        """Redos (positive) or undos (negative) that make `cmd` the top step; None when the
        history no longer holds it."""
        if cmd is None:
            return -self._index
        for at, other in enumerate(self._commands):
            if other is cmd:
                return at + 1 - self._index
        return None

    def is_clean(self) -> bool:
        return not self._macros and self._index == self._clean

    def set_clean(self) -> None:
        """The current state is the saved one."""
        self._require_no_macro("set_clean")
        self._clean = self._index

    def reset_clean(self) -> None:
        """No state is the saved one (e.g. the file was lost): never clean until set_clean."""
        self._clean = -1

    def clear(self) -> None:
        """Forgets every step; the current state becomes the clean one."""
        self._require_no_macro("clear")
        self._commands.clear()
        self._index = self._clean = 0
        self._merge_open = False

    # --- editing ----------------------------------------------------------------------------
    def push(self, cmd: Command, track: Track) -> set[int] | None:
        """Applies cmd and records it; EditRefused from cmd.do() leaves the stack as it was."""
        cmd.do(track)
        return self.record(cmd, track)

    def record(self, cmd: Command, track: Track) -> set[int] | None:
        """Records a command already done (the track document applies and validates it
        first, so a refused command never reaches the stack)."""
        dirty = cmd.dirty(track)
        if self._macros:
            children = self._macros[-1].children
            top = children[-1] if children else None
            if self._merge(top, cmd):
                if top.obsolete:
                    children.pop()
            elif not cmd.obsolete:
                children.append(cmd)
        else:
            top = self._commands[self._index - 1] if self._index else None
            # Merging into the step that ends on the saved state would change that state.
            if self._index != self._clean and self._merge(top, cmd):
                self._drop_redo()
                if top.obsolete:
                    self._commands.pop()
                    self._index -= 1
            elif not cmd.obsolete:
                self._append(cmd)
        self._merge_open = True
        return dirty

    def close_merge(self) -> None:
        """The next push starts a new step even if it could merge (end of a drag)."""
        self._merge_open = False

    def undo(self, track: Track) -> set[int] | None:
        self._require_no_macro("undo")
        if not self.can_undo():
            return set()
        cmd = self._commands[self._index - 1]
        cmd.undo(track)
        self._index -= 1
        self._merge_open = False
        return cmd.dirty(track)

    def redo(self, track: Track) -> set[int] | None:
        self._require_no_macro("redo")
        if not self.can_redo():
            return set()
        cmd = self._commands[self._index]
        cmd.do(track)
        self._index += 1
        self._merge_open = False
        return cmd.dirty(track)

    # --- macros -----------------------------------------------------------------------------
    def begin_macro(self, text: str) -> None:
        """Until the matching end_macro, pushed commands gather into one step (macros nest)."""
        self._macros.append(Macro(text))
        self._merge_open = False

    def end_macro(self) -> None:
        if not self._macros:
            raise RuntimeError("end_macro without begin_macro")
        macro = self._macros.pop()
        if macro.children:
            if self._macros:
                self._macros[-1].children.append(macro)
            else:
                self._append(macro)
        self._merge_open = False

    def abort_macro(self, track: Track) -> set[int] | None:
        """Undoes what the innermost open macro did and forgets it."""
        if not self._macros:
            raise RuntimeError("abort_macro without begin_macro")
        macro = self._macros.pop()
        macro.undo(track)
        self._merge_open = False
        return macro.dirty(track)

    # --- internals --------------------------------------------------------------------------
    def _merge(self, top: Command | None, cmd: Command) -> bool:
        if top is None or not self._merge_open or top.merge_id is None:
            return False
        return top.merge_id == cmd.merge_id and top.merge(cmd)

    def _drop_redo(self) -> None:
        del self._commands[self._index :]
        if self._clean > self._index:
            self._clean = -1  # the saved state was among the dropped steps

    def _append(self, cmd: Command) -> None:
        self._drop_redo()
        self._commands.append(cmd)
        self._index += 1
        self._trim()

    def _trim(self) -> None:
        extra = min(len(self._commands) - self._limit, self._index)
        if self._limit <= 0 or extra <= 0:
            return
        del self._commands[:extra]
        self._index -= extra
        if self._clean != -1:
            self._clean = self._clean - extra if self._clean >= extra else -1

    def _require_no_macro(self, what: str) -> None:
        if self._macros:
            raise RuntimeError(f"{what} while a macro is open")
