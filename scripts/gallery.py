"""Render a PNG grid of every object instance per family and split (RgbdSensor colour
images, VTK EGL) into docs/gallery/, plus an overview with one instance per family.

    python scripts/gallery.py --out docs/gallery
    python scripts/gallery.py --test          # smoke: 2 instances into a temp dir
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from dart_drake.families import family_names
from dart_drake.models.objects.preview import build_preview_scene
from dart_drake.models.objects.registry import SPLITS, list_instances
from dart_drake.models.objects.splits import unseen_feature

STATES = {"start": 0.0, "mid": 0.45, "goal": 1.0}


def render_tile(instance_id: str, width: int, height: int, state: str) -> Image.Image:
    scene = build_preview_scene(instance_id, width, height)
    h = scene.handle
    scene.set_joint(h.q_start + STATES[state] * (h.q_goal - h.q_start))
    rgb, _ = scene.images()
    tile = Image.fromarray(rgb)
    feature = unseen_feature(instance_id)
    caption = instance_id.split("/", 1)[1] + (f" ({feature})" if feature else "")
    draw = ImageDraw.Draw(tile)
    draw.rectangle([0, 0, width, 12], fill=(255, 255, 255))
    draw.text((3, 1), caption, fill=(0, 0, 0))
    return tile


def grid(tiles: list[Image.Image], cols: int) -> Image.Image:
    w, h = tiles[0].size
    rows = (len(tiles) + cols - 1) // cols
    out = Image.new("RGB", (cols * w, rows * h), (255, 255, 255))
    for k, tile in enumerate(tiles):
        out.paste(tile, ((k % cols) * w, (k // cols) * h))
    return out


def save_png(image: Image.Image, path: Path) -> None:
    """Palette PNG (256 colours): a fraction of the RGB size, fine for renders."""
    image.quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(path, optimize=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("docs/gallery"),
                        help="output folder for the PNGs (default: docs/gallery)")
    parser.add_argument("--categories", nargs="+", default=list(family_names()),
                        choices=list(family_names()), help="families to render (default: all)")
    parser.add_argument("--splits", nargs="+", default=list(SPLITS), choices=list(SPLITS),
                        help="splits to render (default: seen unseen)")
    parser.add_argument("--width", type=int, default=224, help="tile width in pixels")
    parser.add_argument("--height", type=int, default=168, help="tile height in pixels")
    parser.add_argument("--cols", type=int, default=6, help="tiles per grid row")
    parser.add_argument("--state", choices=list(STATES), default="mid",
                        help="functional joint: start (closed), mid (45%% open) or goal")
    parser.add_argument("--overview", action="store_true",
                        help="render only overview.png (seen/000 of every family in "
                             "--categories)")
    parser.add_argument("--test", action="store_true",
                        help="smoke mode: render 2 instances into a temporary folder")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    if args.test:
        with tempfile.TemporaryDirectory() as tmp:
            ids = ["toilet/seen/000", "bucket/unseen/000"]
            tiles = [render_tile(i, 96, 72, args.state) for i in ids]
            path = Path(tmp) / "smoke.png"
            save_png(grid(tiles, 2), path)
            image = np.asarray(Image.open(path).convert("RGB"))
            ok = image.shape == (72, 192, 3) and image.std() > 5.0
            print(f"gallery smoke: {path.name} {image.shape} std={image.std():.1f} "
                  f"{'ok' if ok else 'FAILED'} in {time.perf_counter() - t0:.1f}s")
            return 0 if ok else 1
    args.out.mkdir(parents=True, exist_ok=True)
    overview = []
    if args.overview:
        overview = [render_tile(list_instances(c, "seen")[0], args.width, args.height,
                                args.state) for c in args.categories]
    # overview.png shows every family: a run over some families leaves it alone
    full = set(args.categories) == set(family_names()) and "seen" in args.splits
    for category in ([] if args.overview else args.categories):
        for split in args.splits:
            ids = list_instances(category, split)
            tiles = [render_tile(i, args.width, args.height, args.state) for i in ids]
            path = args.out / f"{category}_{split}.png"
            save_png(grid(tiles, args.cols), path)
            print(f"wrote {path} ({len(ids)} instances)")
            if split == "seen" and full:
                overview.append(tiles[0])
    if overview:
        path = args.out / "overview.png"
        save_png(grid(overview, min(len(overview), 8)), path)
        print(f"wrote {path}")
    print(f"done in {time.perf_counter() - t0:.1f}s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
