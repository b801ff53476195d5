"""The procedural textures are made once and then read from the user's cache folder."""

from __future__ import annotations

import numpy as np

from gforce.gfx import textures


def test_a_cached_texture_equals_a_fresh_one_and_a_damaged_copy_is_made_again(
        tmp_path, monkeypatch):  # fmt: skip
    monkeypatch.setenv("GFORCE_CACHE_DIR", str(tmp_path))
    made = []

    def grass():
        made.append(1)
        return textures.grass_image(size=64)

    first = textures.cached_image("grass", grass)
    again = textures.cached_image("grass", grass)
    assert len(made) == 1 and np.array_equal(first, again)
    (copy,) = (tmp_path / "textures").glob("grass-*.npy")
    copy.write_bytes(b"not an array")
    assert np.array_equal(textures.cached_image("grass", grass), first) and len(made) == 2


def test_a_cache_that_cannot_be_written_costs_only_the_time(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("a file where the cache folder should be")
    monkeypatch.setenv("GFORCE_CACHE_DIR", str(blocker / "cache"))
    image = textures.cached_image("checker", lambda: textures.checker_image(size=32))
    assert image.shape == (32, 32, 4)
