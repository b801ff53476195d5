"""Modal dialogs drawn by the HUD: menus, confirmations and the open / save-as dialog.

A dialog owns the keyboard while it is open (the dialog system hands it every intent first);
its items carry callbacks, so the flows (ask before dropping unsaved work, ask before
overwriting) read top to bottom in the request system.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import esper

from components.intents import Key, PointerDown, Quit, Resize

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

    def handle(self, intent, ctx) -> None:
        if isinstance(intent, PointerDown):
            return
        if not isinstance(intent, Key):
            return
        k = intent.key
        first = -1 if self.text is not None else 0
        if k == "escape":
            ctx.dialog = None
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
                label, action = self.items[self.selected]
                if self.text is not None and action is None:
                    self.text = label  # picking a listed track fills the name field
                    self.selected = -1
                    return
                ctx.dialog = None
                if action:
                    action()
        elif self.selected == -1 and self.text is not None:
            if k == "backspace":
                self.text = self.text[:-1]
            elif intent.text and intent.text.isprintable() and len(self.text) < 64:
                self.text += intent.text


class DialogSystem(esper.Processor):
    """While a dialog is open it gets every intent, and the game and editor get none."""

    def __init__(self, ctx):
        self.ctx = ctx

    def process(self) -> None:
        ctx = self.ctx
        if ctx.dialog is None:
            return
        intents, ctx.intents = ctx.intents, []
        for intent in intents:
            if ctx.dialog is None or isinstance(intent, (Quit, Resize)):
                ctx.intents.append(intent)  # closed, or not the dialog's business
                continue
            ctx.dialog.handle(intent, ctx)
