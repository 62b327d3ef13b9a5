import io

import numpy as np
import pytest

from qhlab.generators.gallery import gallery, thumbnail, thumbnail_points

PNG = b"\x89PNG\r\n\x1a\n"


def test_thumbnail_is_a_png_of_the_requested_size():
    from matplotlib.image import imread

    png = thumbnail("troublesome_hull", size_px=120)
    assert png.startswith(PNG)
    img = imread(io.BytesIO(png))
    assert img.shape[:2] == (120, 120)
    assert img[..., :3].std() > 0  # something was drawn


def test_gallery_subset_and_far_offset():
    g = gallery(["prism", "cylinder"], size_px=64)
    assert set(g) == {"prism", "cylinder"} and all(v.startswith(PNG) for v in g.values())
    assert thumbnail("cylinder", offset=1e6, size_px=64).startswith(PNG)


def test_thumbnail_bad_input():
    with pytest.raises(ValueError, match="points"):
        thumbnail_points(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="size_px"):
        thumbnail_points(np.zeros((3, 3)), size_px=5)
    with pytest.raises(ValueError, match="nope"):
        thumbnail("nope")
