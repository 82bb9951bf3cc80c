#!/usr/bin/python3
"""A montage of damage images (one PNG, frames in a grid), and an animation of them.

    tools/montage.py RUN_OR_IMAGES... --out montage.png [--columns N] [--gif anim.gif] [--mp4 anim.mp4]

Each argument is a run folder (its images/damage-*.png, in time order) or a PNG file. The
frames are pasted pixel for pixel (no resampling, so the text stays sharp); OrthoPD's
frames share one palette, and the montage keeps it (small files). The GIF is written with
Pillow (a dependency of Debian's python3-matplotlib); the MP4 needs ffmpeg, and without it
the MP4 is skipped with a message (the exit code stays 0).
"""

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from PIL import Image


def frames_of(args):
    paths = []
    for a in args:
        p = Path(a)
        if p.is_dir():
            found = sorted((p / "images").glob("damage-*.png"))
            if not found:
                raise SystemExit(f"montage: {p}: no images/damage-*.png (does the scene ask for images?)")
            paths += found
        elif p.is_file():
            paths.append(p)
        else:
            raise SystemExit(f"montage: {p}: no such file or folder")
    return paths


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


def write_gif(images, out, fps):
    frames = padded(images)
    save_atomic(frames[0], out, save_all=True, append_images=frames[1:], duration=int(1000 / fps), loop=0)


def write_mp4(paths, out, fps):
    ffmpeg = shutil.which("ffmpeg")
    if not ffmpeg:
        print(f"montage: ffmpeg is not installed: no {out} (apt-get install ffmpeg; the GIF needs nothing)")
        return False
    with tempfile.TemporaryDirectory() as tmp:
        frames = padded([Image.open(p) for p in paths])
        for k, im in enumerate(frames):
            im.convert("RGB").save(Path(tmp) / f"frame-{k:05d}.png")
        part = Path(out).with_name(Path(out).name + ".part.mp4")
        cmd = [ffmpeg, "-loglevel", "error", "-y", "-framerate", str(fps), "-i", str(Path(tmp) / "frame-%05d.png"),
               "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2:color=white", "-pix_fmt", "yuv420p", str(part)]
        subprocess.run(cmd, check=True)
        part.replace(out)
    return True


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("inputs", nargs="+", help="run folders or PNG files")
    p.add_argument("--out", required=True, help="montage PNG")
    p.add_argument("--columns", type=int, default=3)
    p.add_argument("--gif", help="also an animated GIF of the frames")
    p.add_argument("--mp4", help="also an MP4 of the frames (needs ffmpeg)")
    p.add_argument("--fps", type=float, default=2.0, help="frames per second of the animations")
    a = p.parse_args(argv)
    if a.columns < 1 or a.fps <= 0:
        p.error("--columns must be >= 1 and --fps > 0")

    paths = frames_of(a.inputs)
    images = [Image.open(p) for p in paths]
    save_atomic(montage(images, a.columns), a.out, optimize=True)
    print(f"montage: {len(paths)} frames -> {a.out}")
    if a.gif:
        write_gif(images, a.gif, a.fps)
        print(f"montage: {a.gif}")
    if a.mp4 and write_mp4(paths, a.mp4, a.fps):
        print(f"montage: {a.mp4}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
