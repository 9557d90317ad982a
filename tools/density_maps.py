#!/usr/bin/python3
"""Writes the two density maps of the README's "Variable density" pictures into data/:
density_gradient.png, a left-to-right ramp (64 x 8 texels), and density_painted.png, a
"painted" 256 x 256 map made procedurally (smooth blobs, a ring, a zero-density disc and the
word "pdsgen"), 8-bit greyscale (pdsgen reads 255 as density 1). Deterministic: the same
bytes on every run (NumPy's seeded generator, Pillow's bundled DejaVu font)."""
import sys
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFilter, ImageFont

out = Path(sys.argv[1] if len(sys.argv) > 1 else "data")

# The ramp: density (i + 0.5) / 64 at texel i, so the tile's left edge is nearly empty.
ramp = ((np.arange(64) + 0.5) / 64 * 255).round().astype(np.uint8)
Image.fromarray(np.tile(ramp, (8, 1)), "L").save(out / "density_gradient.png", optimize=True)

n = 256
y, x = np.mgrid[0:n, 0:n] + 0.5
rng = np.random.default_rng(14)
field = np.zeros((n, n))
for cx, cy, s, a in zip(rng.uniform(0, n, 9), rng.uniform(0, n, 9), rng.uniform(18, 45, 9),
                        rng.uniform(0.3, 0.7, 9)):
    # Wrapped distances: the map tiles like the points.
    dx = np.minimum(abs(x - cx), n - abs(x - cx))
    dy = np.minimum(abs(y - cy), n - abs(y - cy))
    field += a * np.exp(-(dx ** 2 + dy ** 2) / (2 * s ** 2))
field = 0.04 + 0.5 * (field - field.min()) / (field.max() - field.min())
ring = np.hypot(x - 0.72 * n, y - 0.3 * n)
field += 0.45 * np.exp(-((ring - 34) ** 2) / (2 * 5.0 ** 2))
field[np.hypot(x - 0.72 * n, y - 0.3 * n) < 20] = 0  # an empty disc inside the ring
image = Image.fromarray((np.clip(field, 0, 1) * 255).round().astype(np.uint8), "L")
text = Image.new("L", (n, n), 0)
font = ImageFont.truetype("/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf", 54)
ImageDraw.Draw(text).text((n // 2, int(0.72 * n)), "pdsgen", fill=255, font=font, anchor="mm")
text = text.filter(ImageFilter.GaussianBlur(1.2))
painted = np.maximum(np.asarray(image), np.asarray(text))
Image.fromarray(painted, "L").save(out / "density_painted.png", optimize=True)
