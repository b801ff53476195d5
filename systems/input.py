"""Input: window events become intents (components.intents); held keys are tracked from the
events themselves, so injected events in tests behave exactly like a real keyboard."""

from __future__ import annotations

import esper

from gforce.components.intents import Key, PointerDown, PointerMove, PointerUp, Quit, Resize, Wheel


class InputSystem(esper.Processor):
    def __init__(self, ctx, window):
        self.ctx = ctx
        self.window = window

    def process(self) -> None:
        import pygame

        ctx = self.ctx
        ctx.intents.clear()
        for ev in self.window.events():
            t = ev.type
            if t == pygame.QUIT:
                ctx.intents.append(Quit())
            elif t == pygame.KEYDOWN:
                name = pygame.key.name(ev.key).lower()
                self._mods(ev.mod)
                ctx.held.add(name)
                ctx.intents.append(Key(name, ctx.ctrl, ctx.shift, getattr(ev, "unicode", "")))
            elif t == pygame.KEYUP:
                ctx.held.discard(pygame.key.name(ev.key).lower())
                self._mods(ev.mod)
            elif t == pygame.MOUSEBUTTONDOWN and ev.button in (1, 2, 3):
                ctx.mouse = ev.pos
                ctx.intents.append(PointerDown(ev.button, ev.pos, ctx.shift, ctx.ctrl))
            elif t == pygame.MOUSEBUTTONUP and ev.button in (1, 2, 3):
                ctx.mouse = ev.pos
                ctx.intents.append(PointerUp(ev.button, ev.pos))
            elif t == pygame.MOUSEMOTION:
                ctx.mouse = ev.pos
                ctx.intents.append(PointerMove(ev.pos, ev.rel, tuple(ev.buttons), ctx.shift))
            elif t == pygame.MOUSEWHEEL:
                ctx.intents.append(Wheel(float(ev.precise_y or ev.y)))
            elif t in (pygame.VIDEORESIZE, pygame.WINDOWSIZECHANGED):
                ctx.intents.append(Resize(self.window.size))
            elif t == pygame.WINDOWFOCUSLOST:
                ctx.held.clear()  # keys released while away would otherwise stick
                ctx.ctrl = ctx.shift = False

    def _mods(self, mod: int) -> None:
        import pygame

        self.ctx.ctrl = bool(mod & pygame.KMOD_CTRL)
        self.ctx.shift = bool(mod & pygame.KMOD_SHIFT)
