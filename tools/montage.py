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

from orthopd_tools.images import montage, padded, save_atomic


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
