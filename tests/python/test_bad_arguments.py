# Every bad argument raises TypeError or ValueError (MemoryError over the budget) with a message
# that starts with the argument's name, quickly and without touching the interpreter's state.
import time

import numpy as np
import pytest

import pdsgen

S, M, R = pdsgen.sample, pdsgen.mask, pdsgen.rasterize
P = np.array([[1.0, 2.0], [5.0, 6.0]])

CASES = [
    # sample
    (S, dict(tile="512"), TypeError, "tile"),
    (S, dict(tile=None), TypeError, "tile"),
    (S, dict(tile=(1, 2, 3, 4)), ValueError, "tile"),
    (S, dict(tile=(64,)), ValueError, "tile"),
    (S, dict(tile=(64, "a")), TypeError, "tile[1]"),
    (S, dict(tile=(64, -3)), ValueError, "tile[1]"),
    (S, dict(tile=(64, float("nan"))), ValueError, "tile[1]"),
    (S, dict(tile=(64, float("inf"))), ValueError, "tile[1]"),
    (S, dict(tile=(64, 6), radius=4), ValueError, "tile[1]"),
    (S, dict(tile=(64, 64, 64), dim=2), ValueError, "dim"),
    (S, dict(dim=4), ValueError, "dim"),
    (S, dict(dim=2.0), TypeError, "dim"),
    (S, dict(radius="4"), TypeError, "radius"),
    (S, dict(radius=True), TypeError, "radius"),
    (S, dict(radius=0), ValueError, "radius"),
    (S, dict(radius=-1), ValueError, "radius"),
    (S, dict(radius=float("nan")), ValueError, "radius"),
    (S, dict(seed=-1), ValueError, "seed"),
    (S, dict(seed=2**64), ValueError, "seed"),
    (S, dict(seed=1.5), TypeError, "seed"),
    (S, dict(seed="1"), TypeError, "seed"),
    (S, dict(boundary="wrap"), ValueError, "boundary"),
    (S, dict(boundary=1), TypeError, "boundary"),
    (S, dict(time=-1), ValueError, "time"),
    (S, dict(time=float("inf")), ValueError, "time"),
    (S, dict(time="1"), TypeError, "time"),
    (S, dict(count=0), ValueError, "count"),
    (S, dict(count=-5), ValueError, "count"),
    (S, dict(count=2.5), ValueError, "count"),
    (S, dict(tile=16, radius=2, count=10**6), ValueError, "count"),
    (S, dict(time=1, count=3), ValueError, "time"),
    (S, dict(normalize=1), TypeError, "normalize"),
    (S, dict(return_times="yes"), TypeError, "return_times"),
    (S, dict(max_memory=0), ValueError, "max_memory"),
    (S, dict(max_memory="8G"), TypeError, "max_memory"),
    (S, dict(progress=3), TypeError, "progress"),
    (S, dict(tile=(1e6, 1e6), radius=1e-3), MemoryError, "max_memory"),
    (S, dict(tile=(1e308, 1e308), radius=1), MemoryError, "max_memory"),
    (S, dict(tile=512, radius=4, max_memory=1000), MemoryError, "max_memory"),
    # mask
    (M, dict(kind="noise"), ValueError, "kind"),
    (M, dict(kind=None), TypeError, "kind"),
    (M, dict(kind="dots", tile=(64.5, 64)), ValueError, "tile"),
    (M, dict(kind="threshold", tile=(70000, 2)), ValueError, "tile"),
    (M, dict(kind="threshold", tile=0), ValueError, "tile"),
    (M, dict(kind="threshold", radius=1), ValueError, "radius"),
    (M, dict(kind="threshold", time=1.0), ValueError, "time"),
    (M, dict(kind="threshold", count=10), ValueError, "count"),
    (M, dict(kind="threshold", boundary="bounded"), ValueError, "boundary"),
    (M, dict(dtype="int32"), ValueError, "dtype"),
    (M, dict(dtype=np.uint8), TypeError, "dtype"),
    (M, dict(channels=0), ValueError, "channels"),
    (M, dict(channels=5), ValueError, "channels"),
    (M, dict(channels=1.0), TypeError, "channels"),
    (M, dict(kind="threshold", tile=(40000, 40000)), MemoryError, "max_memory"),
    (M, dict(kind="distance", tile=(60000, 60000), radius=300), MemoryError, "max_memory"),
    # rasterize
    (R, dict(points=P, tile=(8, 8), kind="threshold"), ValueError, "kind"),
    (R, dict(points=P, tile=(8, 8), kind="x"), ValueError, "kind"),
    (R, dict(points="points", tile=(8, 8)), TypeError, "points"),
    (R, dict(points=[[1, 2, 3]], tile=(8, 8)), ValueError, "points"),
    (R, dict(points=np.zeros(4), tile=(8, 8)), ValueError, "points"),
    (R, dict(points=[[1.0, 9.0]], tile=(8, 8)), ValueError, "points[0]"),
    (R, dict(points=[[1.0, 2.0], [-0.5, 1.0]], tile=(8, 8)), ValueError, "points[1]"),
    (R, dict(points=[[float("nan"), 1.0]], tile=(8, 8)), ValueError, "points[0]"),
    (R, dict(points=P, tile=(8.5, 8)), ValueError, "tile"),
    (R, dict(points=P, tile=(8, 8), radius=0), ValueError, "radius"),
    (R, dict(points=P, tile=(8, 8), channels=2), ValueError, "channels"),
    (R, dict(points=P, tile=(8, 8), dtype="half"), ValueError, "dtype"),
    (R, dict(points=P, tile=(65536, 65536), kind="distance", channels=1, max_memory=2**30),
     MemoryError, "max_memory"),
]


ONES = np.ones((4, 8))
# density=, radius_map=, radius_max=, conflict=, return_radii= (a 64 x 64 tile)
MAP_CASES = [
    (S, dict(density=[[1.0, 1.0]]), TypeError, "density"),
    (S, dict(density=np.ones((4, 4), np.uint8)), TypeError, "density"),
    (S, dict(density=np.ones((4, 4), np.int64)), TypeError, "density"),
    (S, dict(density=np.ones((4, 4), np.complex64)), TypeError, "density"),
    (S, dict(radius_map="map.png"), TypeError, "radius_map"),
    (S, dict(density=np.ones(4)), ValueError, "density"),
    (S, dict(density=np.ones((2, 4, 4))), ValueError, "density"),
    (S, dict(tile=(32, 32, 32), radius=3, density=np.ones((4, 4))), ValueError, "density"),
    (S, dict(density=np.ones((0, 4))), ValueError, "density"),
    (S, dict(density=-ONES), ValueError, "density"),
    (S, dict(density=np.full((4, 8), np.nan)), ValueError, "density"),
    (S, dict(density=np.full((4, 8), np.inf)), ValueError, "density"),
    (S, dict(density=np.zeros((4, 8))), ValueError, "density"),
    (S, dict(radius_map=np.zeros((4, 8))), ValueError, "radius_map"),
    (S, dict(radius_map=-ONES), ValueError, "radius_map"),
    (S, dict(density=ONES, radius_map=ONES), ValueError, "density"),
    (S, dict(radius_max=8), ValueError, "radius_max"),
    (S, dict(conflict="sum"), ValueError, "conflict"),
    (S, dict(density=ONES, conflict="min"), ValueError, "conflict"),
    (S, dict(density=ONES, conflict=1), TypeError, "conflict"),
    (S, dict(density=ONES, radius_max=2), ValueError, "radius_max"),
    (S, dict(density=ONES, radius_max=0), ValueError, "radius_max"),
    (S, dict(density=ONES, radius_max=float("nan")), ValueError, "radius_max"),
    (S, dict(density=ONES, radius_max="8"), TypeError, "radius_max"),
    (S, dict(return_radii=True), ValueError, "return_radii"),
    (S, dict(density=ONES, return_radii=1), TypeError, "return_radii"),
    (S, dict(density=ONES, max_memory=100), MemoryError, "max_memory"),
    (M, dict(kind="threshold", density=ONES), ValueError, "density"),
    (M, dict(kind="threshold", radius_max=3), ValueError, "radius_max"),
    (M, dict(kind="threshold", conflict="sum"), ValueError, "conflict"),
    (M, dict(density=-ONES), ValueError, "density"),
]
CASES += [(f, {"tile": 64, **kwargs}, error, name) for f, kwargs, error, name in MAP_CASES]


@pytest.mark.parametrize("function,kwargs,error,name", CASES)
def test_bad_argument(function, kwargs, error, name):
    start = time.perf_counter()
    with pytest.raises(error) as raised:
        function(**kwargs)
    assert str(raised.value).startswith(name + ": "), str(raised.value)
    assert "\n" not in str(raised.value)
    # Refused before any real work or allocation.
    assert time.perf_counter() - start < 0.5


def test_positional_misuse_is_a_type_error():
    with pytest.raises(TypeError):
        pdsgen.sample(512, 4, 1)  # seed is keyword-only
    with pytest.raises(TypeError):
        pdsgen.sample(tile=16, colour="red")
