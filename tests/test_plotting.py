"""Tests for :mod:`cilia_gym.plotting` (figures of short simulations)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from cilia_gym.plotting import GIF_MAX_BYTES, body_outline, make_figures, save_gif, spring_points
from cilia_gym.simulate import simulate

THESIS_FIGURES = ["snapshots.png", "body_com.png", "basal_angles.png", "tips.png", "inextensibility.png", "animation.gif"]
CANTILEVER_FIGURES = ["snapshots.png", "tips.png", "inextensibility.png", "animation.gif"]


def _check_outputs(paths: list[Path], out_dir: Path, expected: list[str]) -> None:
    assert sorted(p.name for p in paths) == sorted(expected)
    for name in expected:
        path = out_dir / name
        assert path in [Path(p) for p in paths]
        assert path.is_file() and path.stat().st_size > 0, name
        with Image.open(path) as image:
            width, height = image.size
            assert width > 100 and height > 100, (name, image.size)
            if name.endswith(".gif"):
                assert getattr(image, "n_frames", 1) > 1
                assert path.stat().st_size <= GIF_MAX_BYTES


@pytest.mark.slow
def test_thesis_figures(tmp_path: Path) -> None:
    result = simulate("thesis", t_final=1.0, dt_out=0.1, rtol=1e-2, atol=1e-5)
    paths = make_figures(result, tmp_path)
    _check_outputs(paths, tmp_path, THESIS_FIGURES)

    # the drawn body is the thesis' U: the spring attachment points B_1..B_{N+2} lie on it
    scene = result.scene
    outline = body_outline(scene, np.array([*scene.body.centre_of_mass, 0.0]))
    x, y = outline[:, 0], outline[:, 1]
    assert np.isclose(y.max() - y.min(), scene.body.length)
    assert np.isclose(x.max() - x.min(), scene.body.breadth)
    b = scene.body.attachment_offsets + np.array(scene.body.centre_of_mass)
    assert np.all((b[:, 0] >= x.min() - 1e-12) & (b[:, 0] <= x.max() + 1e-12))
    assert np.all((b[:, 1] >= y.min() - 1e-12) & (b[:, 1] <= y.max() + 1e-12))


@pytest.mark.slow
def test_cantilever_figures(tmp_path: Path) -> None:
    result = simulate("cantilever_gravity", t_final=0.2, dt_out=0.02)
    paths = make_figures(result, tmp_path)
    _check_outputs(paths, tmp_path, CANTILEVER_FIGURES)


def test_spring_points_span_the_segment() -> None:
    z = spring_points((0.0, 0.0), (0.0, 2.0), coils=10, width=0.1)
    assert np.allclose(z[0], (0.0, 0.0)) and np.allclose(z[-1], (0.0, 2.0))
    assert np.isclose(np.abs(z[:, 0]).max(), 0.05)  # zig-zag across the segment
    assert np.all(np.diff(z[:, 1]) >= 0)


def _noisy_frames(count: int, size: int, patch: int) -> list[np.ndarray]:
    """White frames with a square of random colours moving across them."""
    rng = np.random.default_rng(0)
    frames = []
    for k in range(count):
        frame = np.full((size, size, 3), 255, np.uint8)
        x = k % (size - patch)
        frame[size // 4:size // 4 + patch, x:x + patch] = rng.integers(0, 256, (patch, patch, 3))
        frames.append(frame)
    return frames


def test_save_gif_shrinks_to_the_budget_in_real_time(tmp_path: Path) -> None:
    frames = _noisy_frames(60, 200, 20)
    unlimited = save_gif(frames, tmp_path / "unlimited.gif", 0.05, max_bytes=10**9)
    assert unlimited.stat().st_size > 20_000  # the budget below forces a reduction
    with Image.open(unlimited) as gif:
        assert gif.n_frames == 60

    path = save_gif(frames, tmp_path / "small.gif", 0.05, max_bytes=20_000)
    assert path.stat().st_size <= 20_000
    with Image.open(path) as gif:
        durations = []
        for i in range(gif.n_frames):
            gif.seek(i)
            durations.append(gif.info["duration"])
        assert gif.info["loop"] == 0
    kept = len(durations)
    assert kept <= 60 and 60 % kept == 0
    assert durations == [50 * 60 // kept] * kept  # every kept frame shows the frames it replaces
    assert abs(sum(durations) - 60 * 50) <= max(durations)


def test_save_gif_raises_when_the_budget_cannot_be_met(tmp_path: Path) -> None:
    path = tmp_path / "tiny.gif"
    with pytest.raises(ValueError, match="tiny.gif"):
        save_gif(_noisy_frames(20, 32, 16), path, 0.1, max_bytes=100)
    assert not path.exists()
