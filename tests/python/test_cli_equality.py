# The module and the pdsgen executable give the same numbers for the same arguments: points bit
# for bit (read back from the CLI's .npy with NumPy), mask pixels as the CLI's PNG holds them
# (read with the `png` module, independently of the writer), and one version everywhere.
import json
import os
import re

import numpy as np
import png
import pytest

import pdsgen

CASES = [
    (dict(tile=(512, 512), radius=4, seed=1), ["--tile", "512", "--radius", "4", "--seed", "1"]),
    (dict(tile=(97.5, 61.25), radius=1.5, seed=9, boundary="bounded"),
     ["--tile", "97.5x61.25", "--radius", "1.5", "--seed", "9", "--boundary", "bounded"]),
    (dict(tile=(30, 20, 10), radius=2, time=0.3, seed=2**64 - 1),
     ["--tile", "30x20x10", "--radius", "2", "--time", "0.3", "--seed", "18446744073709551615"]),
    (dict(tile=40, dim=3, radius=3, count=100),
     ["--tile", "40", "--dim", "3", "--radius", "3", "--count", "100"]),
    (dict(tile=(64, 32), radius=2, normalize=True),
     ["--tile", "64x32", "--radius", "2", "--normalize"]),
]


@pytest.mark.parametrize("kwargs,args", CASES)
def test_sample_equals_the_cli_npy(kwargs, args, run_cli, tmp_path):
    run_cli(*args, "-o", "points.npy")
    cli = np.load(tmp_path / "points.npy")
    module = pdsgen.sample(**kwargs)
    assert module.shape == cli.shape and module.dtype == cli.dtype
    assert module.tobytes() == cli.tobytes()


def read_png(path):
    width, height, rows, info = png.Reader(filename=str(path)).read()
    planes = info["planes"]
    dtype = np.uint16 if info["bitdepth"] == 16 else np.uint8
    image = np.vstack([np.asarray(row, dtype=dtype) for row in rows])
    image = image.reshape(height, width, planes)
    return image[..., 0] if planes == 1 else image


# PNGs of 1 or 3 channels: OpenImageIO 2.4's PNG writer treats the last of 2 or 4 channels as
# alpha and divides the others by it, so those files do not hold the pattern's values.
@pytest.mark.parametrize("kind,dtype,extra", [
    ("threshold", "uint16", ["--channels", "3"]),
    ("threshold", "uint8", ["--radius", "2.5"]),
    ("dots", "uint8", ["--radius", "3"]),
    ("distance", "uint8", ["--radius", "5", "--channels", "3"]),
    ("cells", "uint16", ["--radius", "6", "--seed", "4"]),
])
def test_mask_equals_the_cli_png(kind, dtype, extra, run_cli, tmp_path):
    run_cli("--tile", "96x64", "--mask", kind, "--type", dtype, *extra, "-o", "mask.png")
    cli = read_png(tmp_path / "mask.png")
    options = dict(zip(extra[::2], extra[1::2]))
    module = pdsgen.mask(kind, tile=(96, 64), dtype=dtype,
                         radius=float(options["--radius"]) if "--radius" in options else None,
                         channels=int(options.get("--channels", 1)),
                         seed=int(options.get("--seed", 1)))
    assert module.shape == cli.shape and module.dtype == cli.dtype
    assert np.array_equal(module, cli)


def test_rasterize_equals_the_cli_input(run_cli, tmp_path):
    points = pdsgen.sample(tile=(80, 60), radius=3, seed=11)
    np.save(tmp_path / "p.npy", points)
    run_cli("--tile", "80x60", "--input", "p.npy", "--mask", "distance", "--radius", "3",
            "--type", "uint16", "-o", "d.png")
    module = pdsgen.rasterize(points, tile=(80, 60), kind="distance", radius=3, dtype="uint16")
    assert np.array_equal(module, read_png(tmp_path / "d.png"))


def test_one_version_everywhere(run_cli, tmp_path):
    header = open(os.environ["PDSGEN_VERSION_HEADER"]).read()
    parts = [re.search(rf"#define PDSGEN_VERSION_{name} (\d+)", header).group(1)
             for name in ("MAJOR", "MINOR", "PATCH")]
    string = re.search(r'#define PDSGEN_VERSION_STRING "([^"]+)"', header).group(1)
    assert string == ".".join(parts) == os.environ["PDSGEN_PROJECT_VERSION"]
    assert pdsgen.__version__ == string
    assert run_cli("--version").stdout == f"pdsgen {string}\n"
    summary = json.loads(run_cli("--tile", "16", "--radius", "2", "--json").stdout)
    assert summary["software"] == f"pdsgen {string}"
    run_cli("--tile", "16", "--radius", "2", "-o", "p.ply")
    assert f"pdsgen {string}".encode() in (tmp_path / "p.ply").read_bytes()
