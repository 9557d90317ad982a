"""Multi-channel PNG masks as a fresh Python reads them with pypng (Debian's python3-png), which
does no alpha handling: every channel holds its pattern, channel 0 is the one-channel mask of the
same seed, and the channels differ. Run by ctest through pytest; PDSGEN names the binary."""
import os
import subprocess

import png
import pytest

PDSGEN = os.environ.get("PDSGEN", "pdsgen")
WIDTH, HEIGHT = 48, 40


def write(tmp_path, name, *args):
    path = str(tmp_path / name)
    subprocess.run([PDSGEN, "--tile", f"{WIDTH}x{HEIGHT}", "--mask", "threshold", "--seed", "5",
                    *args, "-o", path], check=True)
    return path


def channels_of(path):
    width, height, rows, info = png.Reader(filename=path).read()
    assert (width, height) == (WIDTH, HEIGHT)
    planes = info["planes"]
    pixels = [value for row in rows for value in row]
    return info, [pixels[c::planes] for c in range(planes)]


@pytest.mark.parametrize("bits,type_name", [(8, "uint8"), (16, "uint16")])
@pytest.mark.parametrize("count", [2, 3, 4])
def test_every_channel_is_a_full_mask(tmp_path, bits, type_name, count):
    one_info, (one,) = channels_of(write(tmp_path, "one.png", "--type", type_name))
    info, channels = channels_of(
        write(tmp_path, "many.png", "--type", type_name, "--channels", str(count)))
    assert info["bitdepth"] == bits and one_info["bitdepth"] == bits
    assert len(channels) == count
    # PNG's colour types with 2 and 4 channels are the alpha ones; the data must not be.
    assert info["alpha"] == (count in (2, 4))
    assert channels[0] == one
    n = WIDTH * HEIGHT
    for c, values in enumerate(channels):
        if bits == 8:
            # 1920 pixels over 256 levels: 7 or 8 each (a channel divided by another would pile
            # up at 255).
            counts = [values.count(level) for level in range(256)]
            assert min(counts) >= 7 and max(counts) <= 8, f"channel {c}"
        else:
            assert len(set(values)) == n, f"channel {c}"
        for other in channels[:c]:
            same = sum(a == b for a, b in zip(values, other))
            assert same < n // 10, f"channel {c} repeats another"
