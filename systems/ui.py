"""Modal dialogs drawn by the HUD: menus, confirmations and the open / save-as dialog.

A dialog owns the keyboard while it is open (the dialog system hands it every intent first);
its items carry callbacks, so the flows (ask before dropping unsaved work, ask before
overwriting) read top to bottom in the request system.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import esper

from gforce.gfx.menu_layout import menu_layout
from gforce.intents import Key, PointerDown, PointerMove, Quit, Resize

Callback = Callable[[], None] | None


@dataclass
class Dialog:
    title: str
    items: list[tuple[str, Callback]] = field(default_factory=list)
    selected: int = 0
    text: str | None = None  # a text field, when the dialog has one
    text_label: str = "Name"
    on_text: Callable[[str], None] | None = None  # Enter in the text field
    on_cancel: Callback = None
    hint: str = ""

    def rows(self) -> list[str]:
        rows = []
        if self.text is not None:
            cursor = "_" if self.selected == -1 else ""
            rows.append(f"{self.text_label}: {self.text}{cursor}")
        rows += [label for label, _ in self.items]
        return rows

    def highlighted(self) -> int:
        offset = 1 if self.text is not None else 0
        return 0 if self.selected == -1 else self.selected + offset

    def row_at(self, pos, size) -> int | None:
        """The row drawn under the pointer (the HUD's menu layout, shared with its drawing)."""
        return menu_layout(size, len(self.rows())).row_at(pos)

    def _pointer(self, intent, ui, size) -> None:
        row = self.row_at(intent.pos, size)
        if row is None or (self.text is not None and isinstance(intent, PointerMove)):
            return  # hovering never takes the keyboard away from a text field
        offset = 1 if self.text is not None else 0
        self.selected = row - offset  # the text field is row 0, when there is one
        if isinstance(intent, PointerDown) and intent.button == 1 and self.selected >= 0:
            self._activate(ui)

    def _activate(self, ui) -> None:
        label, action = self.items[self.selected]
        if self.text is not None and action is None:
            self.text = label  # picking a listed track fills the name field
            self.selected = -1
            return
        ui.dialog = None
        if action:
            action()

    def handle(self, intent, ui, size) -> None:
        if isinstance(intent, (PointerDown, PointerMove)):
            self._pointer(intent, ui, size)
            return
        if not isinstance(intent, Key):
            return
        k = intent.key
        first = -1 if self.text is not None else 0
        if k == "escape":
            ui.dialog = None
            if self.on_cancel:
                self.on_cancel()
        elif k in ("up", "[") and not (k == "[" and self.selected == -1):
            self.selected = max(first, self.selected - 1)
        elif k in ("down", "tab", "]") and not (k == "]" and self.selected == -1):
            self.selected = min(len(self.items) - 1, self.selected + 1)
        elif k in ("return", "enter", "keypad enter"):
            if self.selected == -1:
                if self.on_text:
                    self.on_text(self.text or "")
            elif self.items:
                self._activate(ui)
        elif self.selected == -1 and self.text is not None:
            if k == "backspace":
                self.text = self.text[:-1]
            elif intent.text and intent.text.isprintable() and len(self.text) < 64:
                self.text += intent.text


class DialogSystem(esper.Processor):
    """While a dialog is open it gets every intent, and the game and editor get none."""

    def __init__(self, ui, intents, view, input_state):
        self.ui, self.intents, self.view, self.input = ui, intents, view, input_state

    def process(self) -> None:
        self.input.menu_open = self.ui.dialog is not None  # a pad's A/B confirm and go back
        if self.ui.dialog is None:
            return
        pending = list(self.intents)
        self.intents.clear()
        for intent in pending:
            if self.ui.dialog is None or isinstance(intent, (Quit, Resize)):
                self.intents.append(intent)  # closed, or not the dialog's business
                continue
            self.ui.dialog.handle(intent, self.ui, self.view.size)
        self.input.menu_open = self.ui.dialog is not None
