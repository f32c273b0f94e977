"""The pictures of a written pair (gears.pictures)."""

from PIL import Image

from gears.pictures import ANIMATION_FRAMES

def test_pictures_are_images(published_files):
    out, record = published_files
    for name in ("pair.png", "ratio.png", "torque.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
        with Image.open(out / name) as image:
            assert image.width > 300 and image.height > 200, name
    assert (out / "animation.gif").read_bytes()[:6] in (b"GIF87a", b"GIF89a")
    with Image.open(out / "animation.gif") as gif:
        assert gif.n_frames == ANIMATION_FRAMES > 10
    assert record["files"]["animation"] == "animation.gif"
