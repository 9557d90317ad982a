# No reference or memory leak over 10^4 calls, on success and on error paths.
import gc
import sys

import numpy as np

import pdsgen


def rss_bytes():
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * 4096


def test_no_leak_over_ten_thousand_calls():
    tile = (16, 12)
    progress = lambda fraction: None  # noqa: E731
    points = np.array([[1.0, 2.0], [3.0, 4.0]])
    watched = [tile, progress, points, "distance"]

    def calls():
        pdsgen.sample(tile=tile, radius=2, seed=3, progress=progress)
        pdsgen.sample(tile=tile, radius=2, return_times=True)
        pdsgen.mask("distance", tile=tile, radius=3)
        pdsgen.rasterize(points, tile=tile, kind="distance")
        try:
            pdsgen.sample(tile=tile, radius=-1)
        except ValueError:
            pass
        try:
            pdsgen.rasterize(points, tile=tile, kind="threshold")
        except ValueError:
            pass

    for _ in range(500):  # warm up allocator pools and caches
        calls()
    gc.collect()
    refs = [sys.getrefcount(x) for x in watched]
    objects = len(gc.get_objects())
    rss = rss_bytes()
    for _ in range(10_000):
        calls()
    gc.collect()
    assert [sys.getrefcount(x) for x in watched] == refs
    assert len(gc.get_objects()) <= objects + 10
    # Each round returns about 4 KiB of arrays: a leak of any of them would be 40 MB.
    assert rss_bytes() - rss < 4 << 20
