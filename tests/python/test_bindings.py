"""The Python module graspmap (python/graspmap_module.cpp) against independent oracles: the poses and
voxels CSV written by `graspmap export`, `graspmap info --json`, brute-force nearest valid voxels in
numpy and the fixture's closed forms (DESIGN.md section 4, Eqs. 8, 9, 11). Run by ctest
(Python.Bindings) with PYTHONPATH at the module's build directory and GRASPMAP_BIN,
GRASPMAP_SOURCE_DIR set."""
import csv
import gc
import json
import math
import os
import re
import subprocess
import sys

import numpy as np
import pytest

import graspmap

BIN = os.environ["GRASPMAP_BIN"]
SRC = os.environ["GRASPMAP_SOURCE_DIR"]
COARSE = os.path.join(SRC, "maps", "cylinder_study_coarse.gmap")  # 50 poses, one per voxel
FULL = os.path.join(SRC, "maps", "cylinder_study.gmap")  # 9553 poses in 4045 voxels


def run(*args):
    r = subprocess.run([BIN, *args], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r.stdout


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module", params=[COARSE, FULL], ids=["coarse", "full"])
def oracle(request, tmp_path_factory):
    path = request.param
    d = tmp_path_factory.mktemp("csv")
    poses, voxels = str(d / "poses.csv"), str(d / "voxels.csv")
    run("export", path, "--poses-csv", poses, "--voxels-csv", voxels)
    info = json.loads(run("info", path, "--json"))
    return graspmap.Map(path), read_csv(poses), read_csv(voxels), info


def col(rows, name, dtype=float):
    return np.array([dtype(r[name]) for r in rows])


def test_header_against_info_json(oracle):
    m, _, _, info = oracle
    assert len(m) == info["poses"]
    assert m.sigma == info["sigma"]
    np.testing.assert_array_equal(m.origin, info["origin"])
    assert m.grid == tuple(info["grid"])
    assert m.fingers == info["fingers"]
    assert m.valid_voxels == info["valid_voxels"] == int((m.voxel_count > 0).sum())
    assert m.zone_radii == (info["zone_inscribed_radius"], info["zone_circumscribed_radius"])
    assert m.provenance == info["provenance"]
    assert list(m.provenance) == list(info["provenance"])  # stored order
    assert graspmap.FORMAT_VERSION == info["format_version"]
    o, oi = m.object, info["object"]
    for k in ("center_of_mass", "gravity", "bbox_min", "bbox_max"):
        np.testing.assert_array_equal(getattr(o, k), oi[k])
    c = oi["inscribed_cylinder"]
    assert o.cylinder == (c["radius"], c["h_top"], c["h_bottom"])
    assert o.torque_scale == oi["torque_scale"]
    assert o.sample_points.shape == o.sample_normals.shape == (oi["samples"], 3)
    np.testing.assert_allclose(np.linalg.norm(o.sample_normals, axis=1), 1.0, atol=1e-5)
    h, hi = m.hand, info["hand"]
    assert h.name == hi["name"]
    np.testing.assert_array_equal(h.tcp, hi["tcp"])
    assert h.proxy_spheres.shape == (hi["proxy_spheres"], 4)
    eps = m.epsilon
    assert eps.min() == pytest.approx(info["epsilon"]["min"], rel=1e-6)
    assert eps.max() == pytest.approx(info["epsilon"]["max"], rel=1e-6)
    assert m.s_ricr.sum(axis=1).mean() == pytest.approx(info["s_ricr_samples"]["mean"], rel=1e-9)


def test_every_pose_against_the_poses_csv(oracle):
    m, rows, _, _ = oracle
    n, nf, nd = len(m), len(m.fingers), sum(m.finger_dofs)
    assert len(rows) == n
    assert col(rows, "pose", int).tolist() == list(range(n))
    shapes = {"positions": (n, 3), "quaternions": (n, 4), "epsilon": (n,), "s_ricr": (n, nf), "ricr_area": (n, nf),
              "q_goal": (n, nd), "contacts": (n, nf), "voxel": (n, 3), "tcp": (n, 3)}
    for name, shape in shapes.items():
        assert getattr(m, name).shape == shape, name
    # The CSV prints the stored float32 values with %.9g: they round-trip exactly.
    f32 = lambda names: np.stack([col(rows, c) for c in names], axis=1).astype(np.float32)
    np.testing.assert_array_equal(m.positions, f32(["x", "y", "z"]))
    np.testing.assert_array_equal(m.quaternions, f32(["qw", "qx", "qy", "qz"]))
    np.testing.assert_array_equal(m.epsilon, col(rows, "epsilon").astype(np.float32))
    np.testing.assert_array_equal(m.voxel, np.stack([col(rows, c, int) for c in "ijk"], axis=1))
    np.testing.assert_allclose(m.tcp, np.stack([col(rows, "tcp_" + c) for c in "xyz"], axis=1), rtol=0, atol=1e-8)
    for fi, name in enumerate(m.fingers):
        assert m.s_ricr[:, fi].tolist() == col(rows, "ricr_" + name, int).tolist()
        np.testing.assert_array_equal(m.ricr_area[:, fi], col(rows, "area_" + name).astype(np.float32))
        assert m.contacts[:, fi].tolist() == col(rows, "contact_" + name, int).tolist()
        np.testing.assert_array_equal(m.object.sample_points[m.contacts[:, fi]], f32(["cx_" + name, "cy_" + name, "cz_" + name]))
    q_names = [f"q_{f}_{d}" for f, nd_f in zip(m.fingers, m.finger_dofs) for d in range(nd_f)]
    np.testing.assert_array_equal(m.q_goal, f32(q_names))
    assert m.positions.dtype == np.float64 and m.epsilon.dtype == np.float32 and m.s_ricr.dtype == np.uint32


def rotation(q):
    w, x, y, z = q.T
    return np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
                     np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
                     np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)], -2)


def test_tcp_is_position_plus_rotated_hand_tcp(oracle):
    m = oracle[0]
    q = m.quaternions
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-6)
    assert (q[:, 0] >= 0).all()
    np.testing.assert_allclose(m.tcp, m.positions + rotation(q) @ m.hand.tcp, atol=1e-6)


def test_poses_in_voxel_against_the_csv_grouping(oracle):
    m, rows, _, _ = oracle
    groups = {}
    for r in rows:
        groups.setdefault((int(r["i"]), int(r["j"]), int(r["k"])), []).append(int(r["pose"]))
    assert len(groups) == m.valid_voxels
    for ijk, poses in groups.items():
        assert m.poses_in_voxel(*ijk).tolist() == poses
        assert m.voxel_count[ijk] == len(poses)
    empty = np.argwhere(m.voxel_count == 0)[:50]
    for ijk in empty:
        assert m.poses_in_voxel(*ijk).size == 0
    nx, ny, nz = m.grid
    for bad in [(-1, 0, 0), (nx, 0, 0), (0, ny, 0), (0, 0, nz)]:
        with pytest.raises(IndexError, match="outside the grid"):
            m.poses_in_voxel(*bad)


def test_nearest_table_against_the_voxels_csv(oracle):
    m, _, rows, _ = oracle
    nx, ny, nz = m.grid
    assert len(rows) == nx * ny * nz
    ijk = np.stack([col(rows, c, int) for c in "ijk"], axis=1)
    nijk = np.stack([col(rows, c, int) for c in ("ni", "nj", "nk")], axis=1)
    flat = nijk[:, 0] + nx * (nijk[:, 1] + ny * nijk[:, 2])
    got = m.nearest[ijk[:, 0], ijk[:, 1], ijk[:, 2]]
    assert got.tolist() == flat.tolist()
    np.testing.assert_allclose(m.nearest_distance[ijk[:, 0], ijk[:, 1], ijk[:, 2]], col(rows, "distance"), rtol=1e-6)
    assert m.nearest.dtype == np.int64
    # flat index convention i + nx (j + ny k)
    i, j, k = np.unravel_index(m.nearest, m.grid, order="F")
    assert (m.voxel_count[i, j, k] > 0).all()


def centres(m, ijk):
    return np.asarray(m.origin) + m.sigma * (np.asarray(ijk, dtype=float) + 0.5)


def test_nearest_valid_against_brute_force(oracle):
    m = oracle[0]
    grid = np.array(m.grid)
    valid = np.argwhere(m.voxel_count > 0)
    vc = centres(m, valid)
    rng = np.random.default_rng(13)
    lo, hi = np.asarray(m.origin), np.asarray(m.origin) + m.sigma * grid
    points = rng.uniform(lo, hi, size=(300, 3))
    points = np.vstack([points, lo, hi - 1e-9, vc[:5] + 0.4 * m.sigma])
    for p in points:
        got = m.nearest_valid(p)
        cell = np.floor((p - lo) / m.sigma).astype(int)
        assert m.voxel_of(p) == tuple(cell)
        d = np.linalg.norm(vc - centres(m, cell), axis=1)
        assert m.voxel_count[got] > 0
        # ties allowed: any valid voxel at the minimum distance
        assert np.linalg.norm(centres(m, got) - centres(m, cell)) == pytest.approx(d.min(), abs=1e-9)
        np.testing.assert_allclose(m.voxel_center(*got), centres(m, got), atol=1e-12)
    for ijk in valid[:20]:  # a valid voxel is its own nearest
        assert m.nearest_valid(centres(m, ijk)) == tuple(ijk)


def test_nearest_valid_outside_the_grid_raises():
    m = graspmap.Map(COARSE)
    hi = np.asarray(m.origin) + m.sigma * np.array(m.grid)
    for p in [np.asarray(m.origin) - 1e-6, hi, [0.0, 0.0, 10.0], [math.nan, 0, 0]]:
        with pytest.raises(ValueError, match="outside the map's grid"):
            m.nearest_valid(p)


def test_arrays_are_read_only_and_cached():
    m = graspmap.Map(COARSE)
    for name in ("positions", "quaternions", "epsilon", "s_ricr", "ricr_area", "q_goal", "contacts", "voxel", "tcp",
                 "nearest", "nearest_distance", "voxel_count", "voxel_first", "origin"):
        a = getattr(m, name)
        assert not a.flags.writeable, name
        with pytest.raises(ValueError):
            a[(0,) * a.ndim] = 1
    assert m.positions is m.positions  # one copy per map
    assert not m.object.sample_points.flags.writeable and not m.hand.proxy_spheres.flags.writeable
    pos = m.positions
    del m
    gc.collect()
    assert pos.shape[1] == 3 and np.isfinite(pos).all()  # arrays own their data


def test_missing_and_corrupt_files(tmp_path):
    missing = tmp_path / "missing.gmap"
    with pytest.raises(FileNotFoundError, match="missing.gmap") as e:
        graspmap.Map(str(missing))
    assert e.value.filename == str(missing)
    bad = tmp_path / "bad.gmap"
    bad.write_bytes(b"GRASPMAP but not really")
    with pytest.raises(ValueError, match=re.escape(str(bad))) as e:
        graspmap.Map(bad)  # os.PathLike accepted
    assert isinstance(e.value, graspmap.InputError)
    # a flipped byte in the pose section: checksum
    data = bytearray(open(COARSE, "rb").read())
    data[len(data) // 2] ^= 0xFF
    with pytest.raises(graspmap.InputError, match=r"^mem\.gmap: .*(checksum|corrupt)"):
        graspmap.Map.from_bytes(bytes(data), "mem.gmap")
    with pytest.raises(graspmap.InputError, match="truncated"):
        graspmap.Map.from_bytes(open(COARSE, "rb").read()[:100], "short.gmap")
    assert len(graspmap.Map.from_bytes(open(COARSE, "rb").read())) == 50


# ---- fixture -------------------------------------------------------------------------------------

def test_config_fields_and_validation():
    c = graspmap.FixtureConfig()
    assert (c.d1, c.d2, c.d3) == (0.10, 0.03, 0.12)
    assert c.d_out == pytest.approx(0.25)
    assert c.w_align == c.w_tot == c.w_roll == pytest.approx(1 / math.pi)
    assert (c.slerp_hysteresis, c.max_angular_rate, c.period) == (0.1, 1.5, 0.001)
    c2 = graspmap.FixtureConfig(d1=0.2, max_angular_rate=math.inf)
    assert (c2.d1, c2.d2, c2.max_angular_rate) == (0.2, 0.03, math.inf)
    c2.d3 = 0.0
    with pytest.raises(ValueError, match=r"fixture\.d3 = 0: must be > 0 m"):
        c2.validate()
    m = graspmap.Map(COARSE)
    with pytest.raises(graspmap.InputError, match=r"fixture\.d3 = 0: must be > 0 m"):
        graspmap.TargetSelector(m, c2)
    with pytest.raises(graspmap.InputError, match=r"fixture\.d3 = 0: must be > 0 m"):
        graspmap.VelocityMapper(c2)
    d = graspmap.defaults_from_map(m)
    assert (d.d1, d.d1 + d.d2, d.d3) == pytest.approx((*m.zone_radii, 0.12))


def test_zones_and_blend_closed_form():
    c = graspmap.FixtureConfig()  # d1 = 0.10, d2 = 0.03, d3 = 0.12, d_out = 0.25
    Z = graspmap.Zone
    for d, z in [(0.0, Z.Autonomous), (0.05, Z.Autonomous), (0.10, Z.Autonomous), (0.115, Z.Buffer),
                 (0.13, Z.Buffer), (0.2, Z.Interpolation), (0.25, Z.Interpolation), (0.26, Z.Outer), (5.0, Z.Outer)]:
        assert graspmap.zone_of(d, c) == z, d
        assert graspmap.zone_of(d) == z  # default config
    assert str(Z.Autonomous) == "autonomous" and Z.Outer.name == "Outer"
    for d in (0.115, 0.2, 0.25):
        assert graspmap.blend_alpha(d, c) == pytest.approx(math.exp(-(d - 0.10) / 0.12))
        assert graspmap.slerp_parameter(d, c) == pytest.approx(min(1.0, (0.25 - d) / 0.12))
    assert graspmap.blend_alpha(0.05, c) == 1.0 and graspmap.blend_alpha(0.3, c) == 0.0


def quat_angle(a, b):
    return 2 * math.acos(min(1.0, abs(float(np.dot(a, b)))))


def test_mapper_step_closed_form():
    c = graspmap.FixtureConfig(max_angular_rate=math.inf)
    p_cm = np.zeros(3)
    t = graspmap.Target()
    t.valid, t.tcp, t.orientation = True, [0.0, 0.0, 0.05], [math.cos(0.3), 0, 0, math.sin(0.3)]
    q_init = np.array([1.0, 0, 0, 0])
    v = np.array([-0.1, 0.02, 0.0])
    for d in (0.05, 0.12, 0.2, 0.3):
        p = np.array([d, 0.0, 0.0])
        o = graspmap.VelocityMapper(c).step(p, q_init, v, p_cm, t, q_init)
        a = graspmap.blend_alpha(d, c)
        e = t.tcp - p
        assert o.zone == graspmap.zone_of(d, c) and o.alpha == pytest.approx(a)
        assert not o.retracting
        np.testing.assert_allclose(o.v_res, (1 - a) * v + a * np.linalg.norm(v) * e / np.linalg.norm(e), atol=1e-12)
        # Eq. 10/11: SLERP from q_init towards the target by t; no rate limit: commanded = slerp target
        ts = min(1.0, max(0.0, (c.d_out - d) / c.d3))
        assert o.t == pytest.approx(ts)
        assert quat_angle(o.slerp_target, q_init) == pytest.approx(ts * 0.6, abs=1e-9)
        np.testing.assert_allclose(o.orientation, o.slerp_target, atol=1e-12)
    # retracting: the user moves away from the target
    o = graspmap.VelocityMapper(c).step([0.2, 0, 0], q_init, [0.1, 0, 0], p_cm, t, q_init)
    assert o.retracting and o.v_res.tolist() == [0.1, 0, 0]
    # no target: the user's command, orientation back towards q_init
    o = graspmap.VelocityMapper(c).step([0.2, 0, 0], q_init, v, p_cm, graspmap.Target(), q_init)
    assert o.alpha == 0.0 and o.v_res.tolist() == v.tolist()
    # the rate limit: at most max_angular_rate * period per step
    lim = graspmap.VelocityMapper(graspmap.FixtureConfig())
    o = lim.step([0.05, 0, 0], q_init, v, p_cm, t, q_init)
    assert quat_angle(o.orientation, q_init) == pytest.approx(1.5 * 0.001, rel=1e-6)


def test_quaternions_are_checked_and_normalised():
    vm = graspmap.VelocityMapper()
    t = graspmap.Target()
    with pytest.raises(ValueError, match=r"q_msr = \(0, 0, 0, 0\)"):
        vm.step([0.3, 0, 0], [0, 0, 0, 0], [0, 0, 0], [0, 0, 0], t, [1, 0, 0, 0])
    with pytest.raises(ValueError, match="q_init"):
        vm.step([0.3, 0, 0], [1, 0, 0, 0], [0, 0, 0], [0, 0, 0], t, [math.nan, 0, 0, 0])
    t.orientation = [2.0, 0, 0, 0]
    assert t.orientation.tolist() == [1, 0, 0, 0]


def test_selector_picks_a_map_pose_and_keeps_the_map_alive():
    m = graspmap.Map(COARSE)
    c = graspmap.defaults_from_map(m)
    pos, quat, tcp, count = m.positions.copy(), m.quaternions.copy(), m.tcp.copy(), len(m)
    s = graspmap.TargetSelector(m, c)
    del m
    gc.collect()  # the selector holds the map
    lo, hi = s.map_box
    np.testing.assert_allclose(lo, tcp.min(axis=0) - 0.015)
    np.testing.assert_allclose(hi, tcp.max(axis=0) + 0.015)
    q0 = np.array([1.0, 0, 0, 0])
    t = s.select([0.4, 0.0, 0.05], q0, [-0.1, 0, 0], q0)
    assert t.valid and 0 <= t.pose < count and 0 < t.lambda_ <= 1
    np.testing.assert_array_equal(t.position, pos[t.pose])
    np.testing.assert_allclose(t.orientation, quat[t.pose], atol=1e-7)
    np.testing.assert_allclose(t.tcp, tcp[t.pose], atol=1e-12)
    # frozen in the autonomous zone until reset
    inside = s.select([0.01, 0.0, 0.0], q0, [0.0, 0, 0.1], q0)
    assert inside.pose == t.pose and inside.lambda_ == t.lambda_
    s.reset()
    # the mapper stepped with the selected target moves towards its TCP
    o = graspmap.VelocityMapper(c).step([0.2, 0.0, 0.05], q0, [-0.1, 0, 0], np.zeros(3), t, q0)
    assert np.dot(o.v_res, t.tcp - [0.2, 0.0, 0.05]) > 0


def test_selector_is_deterministic():
    m = graspmap.Map(FULL)
    c = graspmap.defaults_from_map(m)
    q0 = np.array([math.cos(0.2), 0, math.sin(0.2), 0])
    rng = np.random.default_rng(5)
    for p in rng.uniform(-0.4, 0.4, size=(10, 3)):
        a = graspmap.TargetSelector(m, c).select(p, q0, -p, q0)
        b = graspmap.TargetSelector(m, c).select(p, q0, -p, q0)
        assert (a.valid, a.pose, a.voxel, a.lambda_) == (b.valid, b.pose, b.voxel, b.lambda_)
        if a.valid:
            assert m.voxel_count[np.unravel_index(a.voxel, m.grid, order="F")] > 0
            assert a.pose in m.poses_in_voxel(*np.unravel_index(a.voxel, m.grid, order="F")).tolist()


def test_docs_example_runs():
    text = open(os.path.join(SRC, "docs", "python.md")).read()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks, "docs/python.md has no python example"
    r = subprocess.run([sys.executable, "-c", blocks[0]], cwd=SRC, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip()


def test_regions_against_lookup_regions_json():
    """Map.region(pose, finger) and object.region_points against `graspmap lookup --pose N --regions
    --json` (the CLI's own reader and printer): the same region samples and points, for every finger
    of a spread of poses; a region holds its finger's contact; bad indices raise InputError."""
    m = graspmap.Map(COARSE)
    pts = m.object.region_points
    assert pts.shape[0] >= m.object.sample_points.shape[0]
    assert np.array_equal(pts[:m.object.sample_points.shape[0]], m.object.sample_points)
    for pose in range(0, len(m), 7):
        rec = json.loads(run("lookup", COARSE, "--pose", str(pose), "--regions", "--json"))["record"]
        for f, contact in enumerate(rec["contacts"]):
            region = m.region(pose, f)
            assert region.dtype == np.uint32
            assert [r["sample"] for r in contact["region"]] == region.tolist()
            assert len(region) == m.s_ricr[pose, f]
            assert contact["sample"] in region.tolist()
            for r, s in zip(contact["region"], region):
                assert np.allclose(r["point"], pts[s], atol=0, rtol=0)
    with pytest.raises(graspmap.InputError, match="pose 100000 is not one of"):
        m.region(100000, 0)
    with pytest.raises(graspmap.InputError, match="finger 3 is not one of"):
        m.region(0, 3)


def test_input_error_is_the_packages():
    """graspmap.InputError is a ValueError named by its package (not graspmap._graspmap), and is what a
    corrupt map raises; the classes say graspmap too."""
    assert issubclass(graspmap.InputError, ValueError)
    assert graspmap.InputError.__module__ == "graspmap"
    assert repr(graspmap.InputError) == "<class 'graspmap.InputError'>"
    with pytest.raises(graspmap.InputError) as e:
        graspmap.Map.from_bytes(b"GRASPMAP", "tiny.gmap")
    assert type(e.value) is graspmap.InputError and str(e.value).startswith("tiny.gmap: ")
    for name in ("Map", "ObjectRecord", "HandRecord", "Zone", "FixtureConfig", "Target", "TargetSelector",
                 "MapperOutput", "VelocityMapper"):
        assert getattr(graspmap, name).__module__ == "graspmap", name


def test_batched_voxel_queries_equal_the_per_point_ones(oracle):
    """nearest_valid and voxel_of of an (N, 3) array: (N, 3) int32, row n the single-point answer;
    lists, float32 and Fortran-ordered input accepted; a point outside names its row; bad shapes."""
    m = oracle[0]
    lo, hi = np.asarray(m.origin), np.asarray(m.origin) + m.sigma * np.array(m.grid)
    points = np.random.default_rng(5).uniform(lo, hi, size=(200, 3))
    got = m.nearest_valid(points)
    assert got.dtype == np.int32 and got.shape == (200, 3) and not got.flags.writeable
    np.testing.assert_array_equal(got, np.array([m.nearest_valid(p) for p in points]))
    cells = m.voxel_of(points)
    np.testing.assert_array_equal(cells, np.floor((points - lo) / m.sigma).astype(np.int32))
    np.testing.assert_array_equal(m.nearest_valid(np.asfortranarray(points)), got)
    np.testing.assert_array_equal(m.nearest_valid(points[:3].tolist()), got[:3])
    p32 = points.astype(np.float32)
    np.testing.assert_array_equal(m.voxel_of(p32), [m.voxel_of(p) for p in p32.astype(np.float64)])
    assert m.nearest_valid(np.zeros((0, 3))).shape == (0, 3)
    bad = points.copy()
    bad[7] = hi
    with pytest.raises(ValueError, match=r"^points\[7\] .* is outside the map's grid"):
        m.nearest_valid(bad)
    for shape in [(4,), (2, 4), (2, 3, 1)]:
        with pytest.raises(ValueError, match=re.escape("p must have shape (3,) or (N, 3), not (%s)" %
                                                       (", ".join(map(str, shape)) + ("," if len(shape) == 1 else "")))):
            m.voxel_of(np.zeros(shape))


def number_after(text, key):
    """The float that follows `key=` in a repr."""
    return float(re.search(re.escape(key) + r"=\(?([-+0-9.e]+|nan|inf)", text).group(1))


def test_reprs_hold_the_values():
    """Each repr names its class and holds the real values, each reading back exactly (round-trip
    floats)."""
    m = graspmap.Map(FULL)
    r = repr(m)
    assert r.startswith("graspmap.Map(%r, poses=%d, grid=%r" % (FULL, len(m), m.grid)), r
    assert number_after(r, "sigma") == m.sigma and ("valid_voxels=%d)" % m.valid_voxels) in r
    o = repr(m.object)
    assert o.startswith("graspmap.ObjectRecord(center_of_mass=(")
    assert number_after(o, "torque_scale") == m.object.torque_scale
    assert number_after(o, "cylinder") == m.object.cylinder[0]
    assert "samples=%d, region_points=%d)" % (len(m.object.sample_points), len(m.object.region_points)) in o
    h = repr(m.hand)
    assert h.startswith("graspmap.HandRecord(name=%r, tcp=(" % m.hand.name)
    assert number_after(h, "tcp") == m.hand.tcp[0] and "proxy_spheres=%d)" % len(m.hand.proxy_spheres) in h
    cfg = graspmap.defaults_from_map(m)
    assert number_after(repr(cfg), "d1") == cfg.d1
    selector = graspmap.TargetSelector(m, cfg)
    lo, hi = selector.map_box
    assert repr(selector) == "graspmap.TargetSelector(map_box=((%r, %r, %r), (%r, %r, %r)))" % (*lo, *hi)
    p, q, v = np.array([0.3, 0.0, 0.05]), np.array([1.0, 0, 0, 0]), np.array([-0.1, 0, 0])
    t = selector.select(p, q, v, q)
    assert repr(t) == "graspmap.Target(valid=True, pose=%d, voxel=%d, lambda_=%r, tcp=(%r, %r, %r))" % (
        t.pose, t.voxel, t.lambda_, *t.tcp)
    out = graspmap.VelocityMapper(cfg).step(p, q, v, m.object.center_of_mass, t, q)
    assert repr(out) == ("graspmap.MapperOutput(zone=%s, alpha=%r, t=%r, v_res=(%r, %r, %r), retracting=%r)" %
                         (out.zone, out.alpha, out.t, *out.v_res, out.retracting))


def stub_names(path):
    """{None: top-level public names, class name: its public members} of a .pyi file."""
    import ast
    tree = ast.parse(open(path).read())

    def names(body):
        out = set()
        for node in body:
            if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
                out.add(node.name)
            elif isinstance(node, ast.AnnAssign):
                out.add(node.target.id)
        return {n for n in out if not n.startswith("_")}
    result = {None: names(tree.body)}
    result.update({c.name: names(c.body) for c in tree.body if isinstance(c, ast.ClassDef)})
    return result


def runtime_names(module):
    result = {None: {n for n in vars(module) if not n.startswith("_")}}
    for n, obj in vars(module).items():
        if isinstance(obj, type) and not n.startswith("_") and not issubclass(obj, BaseException):
            result[n] = {k for k in vars(obj) if not k.startswith("_")}
    return result


@pytest.mark.parametrize("name", ["_graspmap", "_models"])
def test_stubs_match_the_modules(name):
    """The .pyi of each extension declares exactly the public names the module and its classes define."""
    import importlib
    module = importlib.import_module("graspmap." + name)
    stub = stub_names(os.path.join(SRC, "python", "graspmap", name + ".pyi"))
    runtime = runtime_names(module)
    for key in sorted(set(stub) | set(runtime), key=str):
        if key is not None and issubclass(getattr(module, key, type), BaseException):
            continue  # exception classes: declared, members inherited
        assert stub.get(key) == runtime.get(key), key
    assert os.path.isfile(os.path.join(os.path.dirname(graspmap.__file__), "py.typed"))
