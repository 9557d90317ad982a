# Variable density from Python: density= / radius_map= arrays, radius_max=, conflict= and
# return_radii=. Bad arguments raise TypeError or ValueError naming the argument (the table is
# in test_bad_arguments.py; here the texel a message names); the points equal the CLI's for the
# same map (8-bit slices written with the `png` module, read by the CLI as value / 255), keep
# the rule, and follow the map. Tests marked `engine` sample with a map.
import numpy as np
import pytest

import pdsgen


def test_a_bad_texel_is_named_in_array_order():
    d = np.ones((3, 5))
    d[2, 4] = -1
    with pytest.raises(ValueError, match=r"^density: element \[2, 4\] is -1: densities must be"):
        pdsgen.sample(tile=64, density=d)
    v = np.ones((2, 3, 5))
    v[1, 0, 2] = np.nan
    with pytest.raises(ValueError, match=r"^density: element \[1, 0, 2\] is nan"):
        pdsgen.sample(tile=(32, 32, 32), radius=3, density=v)


def test_the_docstrings_describe_the_map_arguments():
    for name in ("density", "radius_map", "radius_max", "conflict", "return_radii"):
        assert name in pdsgen.sample.__doc__
    assert "density" in pdsgen.mask.__doc__


def torus_distances(points, extent):
    diff = np.abs(points[:, None, :] - points[None, :, :])
    diff = np.minimum(diff, np.asarray(extent) - diff)
    return np.sqrt((diff ** 2).sum(-1))


@pytest.mark.engine
def test_float32_float64_and_strided_maps_give_the_same_points():
    d = np.linspace(0.1, 1.0, 32).reshape(4, 8)
    a = pdsgen.sample(tile=64, radius=3, density=d, seed=4)
    b = pdsgen.sample(tile=64, radius=3, density=d.astype(np.float32), seed=4)
    wide = np.zeros((4, 16))
    wide[:, ::2] = d
    c = pdsgen.sample(tile=64, radius=3, density=wide[:, ::2], seed=4)
    assert a.tobytes() == b.tobytes() == c.tobytes()
    assert not wide[:, ::2].flags.c_contiguous


@pytest.mark.engine
@pytest.mark.parametrize("conflict", ["max", "sum"])
def test_points_keep_the_rule_and_follow_the_map(conflict):
    # Left half empty, right half density 1: every point on the right, radii from the map.
    d = np.zeros((2, 8))
    d[:, 4:] = 1.0
    p, t, r = pdsgen.sample(tile=(64, 32), radius=2.5, density=d, conflict=conflict,
                            return_times=True, return_radii=True)
    assert p.shape[0] == t.shape[0] == r.shape[0] > 20
    assert r.dtype == np.float64
    # Texel centres at x = 4, 12, ..., 60: w > 0 only strictly between 28 and 68 (wrapping).
    assert np.all((p[:, 0] > 28) | (p[:, 0] < 4))
    assert np.all(r >= 2.5 - 1e-12)
    dist = torus_distances(p, (64, 32))
    np.fill_diagonal(dist, np.inf)
    if conflict == "max":
        bound = np.maximum(r[:, None], r[None, :])
    else:
        bound = (r[:, None] + r[None, :]) / 2
    assert np.all(dist >= bound * (1 - 1e-12))


@pytest.mark.engine
def test_a_constant_map_is_the_uniform_run_and_mask_takes_a_map():
    uniform = pdsgen.sample(tile=(96, 64), radius=3, seed=2)
    assert pdsgen.sample(tile=(96, 64), radius=3, seed=2,
                         density=np.ones((3, 5))).tobytes() == uniform.tobytes()
    dots = pdsgen.mask("dots", tile=(96, 64), radius=3, seed=2, density=np.ones((3, 5)))
    assert np.array_equal(dots, pdsgen.mask("dots", tile=(96, 64), radius=3, seed=2))
    # Texels 0.05 to 0.49 on the left half, 0.56 to 1 on the right: points per area follow the
    # density (about 2.9 times as many on the right; less where the periodic map wraps).
    ramp = np.linspace(0.05, 1, 16)[None, :].repeat(4, 0)
    stipple = pdsgen.mask("dots", tile=(128, 64), radius=2, density=ramp)
    assert stipple[:, 64:].sum() > 2 * stipple[:, :64].sum()


@pytest.mark.engine
def test_radius_map_and_3d_equal_the_cli(run_cli, tmp_path):
    # The CLI reads 8-bit slices as value / 255; the module takes the same floats.
    import png
    levels = [[[40, 255], [255, 128]], [[255, 255], [90, 200]]]
    for z, plane in enumerate(levels):
        png.from_array(plane, "L").save(str(tmp_path / f"d_{z}.png"))
    run_cli("--tile", "24x20x16", "--radius", "2", "--density", "d_%d.png", "-o", "p.npy")
    cli = np.load(tmp_path / "p.npy")
    density = np.asarray(levels, dtype=np.float64) / 255.0
    module = pdsgen.sample(tile=(24, 20, 16), radius=2, density=density)
    assert module.tobytes() == cli.tobytes()
