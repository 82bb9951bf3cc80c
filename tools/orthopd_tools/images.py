"""Montages of the solver's damage images: frames pasted pixel for pixel (no resampling, so
the text stays sharp) on white, keeping the palette they share (small files)."""

from pathlib import Path

from PIL import Image


def shared_palette(images):
    """The palette every frame uses, or None when they differ (or are not palette images)."""
    if not all(im.mode == "P" for im in images):
        return None
    first = images[0].getpalette()
    return first if all(im.getpalette() == first for im in images) else None


def montage(images, columns, gap=6):
    """The frames in a grid, left to right then top to bottom, on white."""
    columns = max(1, min(columns, len(images)))
    rows = (len(images) + columns - 1) // columns
    cell_w = max(im.width for im in images)
    cell_h = max(im.height for im in images)
    size = (columns * cell_w + (columns - 1) * gap, rows * cell_h + (rows - 1) * gap)
    palette = shared_palette(images)
    if palette is not None:
        white = next((i for i in range(len(palette) // 3) if palette[3 * i:3 * i + 3] == [255, 255, 255]), 0)
        out = Image.new("P", size, white)
        out.putpalette(palette)
    else:
        out = Image.new("RGB", size, (255, 255, 255))
        images = [im.convert("RGB") for im in images]
    for k, im in enumerate(images):
        out.paste(im, ((k % columns) * (cell_w + gap), (k // columns) * (cell_h + gap)))
    return out


def padded(images):
    """Frames of one size (an animation needs it), padded with white at the right and bottom."""
    w, h = max(im.width for im in images), max(im.height for im in images)
    return [montage([im], 1).crop((0, 0, w, h)) if (im.width, im.height) != (w, h) else im for im in images]


def save_atomic(image, out, **kw):
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    part = out.with_name(out.name + ".part")
    image.save(part, format=out.suffix.lstrip(".").upper().replace("JPG", "JPEG"), **kw)
    part.replace(out)
