"""A real window on the desktop: vsync where the driver has it, F11 full screen."""

from __future__ import annotations

import pygame

from . import WindowBackend
from .context import open_context, set_mode, start_pygame


class WindowedBackend(WindowBackend):
    def __init__(self, size: tuple[int, int], fullscreen: bool = False, title: str = "GForce",
                 vsync: bool = True, samples: int | None = None):  # fmt: skip
        start_pygame()
        self.vsync = vsync
        self.fullscreen = fullscreen
        self._windowed_size = size  # restored when leaving full screen
        super().__init__(open_context(self._set_mode, samples), title)

    def _set_mode(self) -> None:
        flags = pygame.OPENGL | pygame.DOUBLEBUF | pygame.RESIZABLE
        size = self._windowed_size
        if self.fullscreen:
            flags |= pygame.FULLSCREEN
            desktops = pygame.display.get_desktop_sizes()
            size = desktops[0] if desktops else size
        set_mode(size, flags, self.vsync)

    def resize(self, size: tuple[int, int]) -> None:
        self._windowed_size = (int(size[0]), int(size[1]))
        if not self.fullscreen:
            self._set_mode()  # pygame 2 keeps the GL context across set_mode

    def set_vsync(self, on: bool) -> None:
        if on != self.vsync:
            self.vsync = on
            self._set_mode()  # set_mode sets the swap interval

    def toggle_fullscreen(self) -> None:
        if not self.fullscreen:
            self._windowed_size = self.size
        self.fullscreen = not self.fullscreen
        try:
            pygame.display.toggle_fullscreen()
        except pygame.error:
            self._set_mode()  # pygame 2 keeps the GL context across set_mode
        if not self.fullscreen and self.size != self._windowed_size:
            self._set_mode()  # resized while in full screen
