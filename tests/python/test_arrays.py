# Shapes, dtypes, ownership and guarantees of what pdsgen.sample/mask/rasterize return.
import sys
import weakref

import numpy as np
import pytest
from scipy.spatial import cKDTree

import pdsgen


def test_sample_2d_shape_dtype_and_ownership():
    p = pdsgen.sample(tile=(64, 48), radius=2, seed=3)
    assert p.dtype == np.float64 and p.ndim == 2 and p.shape[1] == 2 and p.shape[0] > 100
    assert p.flags.c_contiguous and not p.flags.owndata
    # The buffer is the sampler's, handed over in a capsule (no copy).
    assert type(p.base).__name__ == "PyCapsule"
    assert (p >= 0).all() and (p[:, 0] < 64).all() and (p[:, 1] < 48).all()


def test_sample_3d_with_times():
    p, t = pdsgen.sample(tile=(24, 24, 24), radius=3, time=1.0, return_times=True)
    assert p.shape == (t.shape[0], 3) and t.dtype == np.float64 and t.ndim == 1
    assert (t <= 1.0).all() and (t >= 0).all()
    full, full_t = pdsgen.sample(tile=(24, 24, 24), radius=3, return_times=True)
    # A run stopped at tau is the saturated run's points with time <= tau.
    assert np.array_equal(np.sort(full_t[full_t <= 1.0]), np.sort(t))


def test_sample_count_dim_and_normalize():
    p = pdsgen.sample(tile=40, radius=2, dim=3, count=25)
    assert p.shape == (25, 3)
    q = pdsgen.sample(tile=(40, 20), radius=2, normalize=True)
    r = pdsgen.sample(tile=(40, 20), radius=2)
    assert np.array_equal(q, r / np.array([40.0, 20.0]))
    assert pdsgen.sample(tile=16, radius=2, time=0.0).shape == (0, 2)


@pytest.mark.parametrize("tile", [(128, 96), (20, 20, 20)])
def test_minimum_distance_on_the_torus(tile):
    radius = 2.5
    p = pdsgen.sample(tile=tile, radius=radius, seed=7)
    pairs = cKDTree(p, boxsize=tile).query_pairs(radius * (1 - 1e-12))
    assert not pairs
    # Maximal: no probe point of the box is farther than radius from the set.
    probes = np.random.default_rng(1).uniform(0, 1, (20000, len(tile))) * np.array(tile)
    distance, _ = cKDTree(p, boxsize=tile).query(probes)
    assert distance.max() < radius


def test_seeds_differ_and_repeat():
    a = pdsgen.sample(tile=32, radius=2, seed=1)
    assert np.array_equal(a, pdsgen.sample(tile=32, radius=2, seed=1))
    assert not np.array_equal(a, pdsgen.sample(tile=32, radius=2, seed=2))


@pytest.mark.parametrize("dtype,numpy_type", [("uint8", np.uint8), ("uint16", np.uint16),
                                              ("float16", np.float16), ("float32", np.float32),
                                              ("float64", np.float64)])
@pytest.mark.parametrize("kind", ["dots", "distance", "cells", "threshold"])
def test_mask_shapes_and_dtypes(kind, dtype, numpy_type):
    m = pdsgen.mask(kind, tile=(40, 24), dtype=dtype)
    assert m.shape == (24, 40) and m.dtype == numpy_type and m.flags.c_contiguous
    m4 = pdsgen.mask(kind, tile=(16, 12, 8), radius=2, dtype=dtype, channels=3)
    assert m4.shape == (8, 12, 16, 3) and m4.dtype == numpy_type


def test_threshold_mask_is_a_permutation_with_flat_levels():
    m = pdsgen.mask("threshold", tile=(64, 32), dtype="float64", channels=2)
    n = 64 * 32
    for c in range(2):
        ranks = np.sort(m[..., c].ravel() * n - 0.5)
        assert np.allclose(ranks, np.arange(n))
    assert not np.array_equal(m[..., 0], m[..., 1])
    levels = pdsgen.mask("threshold", tile=(64, 64), dtype="uint8")
    assert np.bincount(levels.ravel(), minlength=256).tolist() == [16] * 256


def test_dots_mark_the_sampled_points():
    p = pdsgen.sample(tile=(50, 30), radius=3, seed=5)
    m = pdsgen.mask("dots", tile=(50, 30), radius=3, seed=5, dtype="uint8")
    assert m.sum() == 255 * len(p)
    assert (m[p[:, 1].astype(int), p[:, 0].astype(int)] == 255).all()
    assert np.array_equal(pdsgen.rasterize(p, tile=(50, 30), dtype="uint8"), m)


def test_rasterize_distance_matches_a_brute_force_torus_distance():
    p = pdsgen.sample(tile=(20, 16), radius=3, seed=2)
    d = pdsgen.rasterize(p, tile=(20, 16), kind="distance")
    y, x = np.mgrid[0:16, 0:20] + 0.5
    centres = np.stack([x.ravel(), y.ravel()], 1)
    delta = np.abs(centres[:, None, :] - p[None, :, :])
    delta = np.minimum(delta, np.array([20.0, 16.0]) - delta)
    expected = np.sqrt((delta ** 2).sum(2)).min(1).reshape(16, 20)
    assert d.dtype == np.float32 and np.allclose(d, expected, atol=1e-5)


def test_rasterize_accepts_other_dtypes_and_lists():
    p = [[1.5, 2.5], [10.0, 3.0]]
    a = pdsgen.rasterize(p, tile=(12, 8), kind="cells", channels=2)
    b = pdsgen.rasterize(np.asarray(p, dtype=np.float32), tile=(12, 8), kind="cells", channels=2)
    assert a.shape == (8, 12, 2) and np.array_equal(a, b)


def test_arrays_free_their_buffer():
    p = pdsgen.sample(tile=32, radius=2)
    base = p.base
    refs = sys.getrefcount(base)
    view = p[1:]
    assert sys.getrefcount(base) == refs  # a view holds the array, not the capsule
    gone = weakref.ref(p)
    del p, base
    assert gone() is not None  # the view keeps it alive
    del view
    assert gone() is None


def test_version():
    major, minor, patch = (int(x) for x in pdsgen.__version__.split("."))
    assert major >= 0 and minor >= 0 and patch >= 0


def test_no_image_library_is_loaded():
    pdsgen.mask("distance", tile=32, radius=4)
    with open("/proc/self/maps") as maps:
        loaded = maps.read()
    assert "OpenImageIO" not in loaded and "pdsgen_image" not in loaded
