"""Tests for :mod:`cilia_gym.plotting` (figures of short simulations)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from cilia_gym.plotting import body_outline, make_figures, spring_points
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
