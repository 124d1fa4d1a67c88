"""graspmap.load_object and graspmap.load_hand (the lazily imported graspmap._models), against the
CLI's `object info --json` and `hand info --json` (another path through the same files), closed
forms (the study cylinder's signed distance) and finite differences (the fingertip Jacobian).
Run by ctest (Python.Models) with PYTHONPATH, GRASPMAP_BIN and GRASPMAP_SOURCE_DIR set."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import graspmap

BIN = os.environ["GRASPMAP_BIN"]
SRC = os.environ["GRASPMAP_SOURCE_DIR"]
CYLINDER = os.path.join(SRC, "meshes", "cylinder_study.obj")
MUG = os.path.join(SRC, "meshes", "025_mug.ply")
HAND = os.path.join(SRC, "config", "hands", "dlr_hit_ii.yaml")
HEAVY = ("libpcl_", "libassimp", "libnlopt", "liboctomap", "libtbb", "libqhull", "libvtk", "libfcl")


def cli_json(*args):
    r = subprocess.run([BIN, *args, "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_import_graspmap_loads_no_heavy_library_until_a_model_is_loaded():
    code = ("import graspmap, sys\n"
            "def heavy(): return sorted({l.split('/')[-1] for l in open('/proc/self/maps') if any(h in l for h in %r)})\n"
            "print(repr(('graspmap._models' in sys.modules, heavy())))\n"
            "graspmap.load_hand(%r)\n"
            "print(repr(('graspmap._models' in sys.modules, heavy())))\n" % (HEAVY, HAND))
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=os.environ)
    assert r.returncode == 0, r.stderr
    before, after = [eval(line) for line in r.stdout.splitlines()]
    assert before == (False, [])
    assert after[0] is True and after[1]  # the heavy libraries come with the first model


@pytest.mark.parametrize("path", [CYLINDER, MUG])
def test_object_matches_object_info(path):
    o = graspmap.load_object(path)
    info = cli_json("object", "info", path)
    assert o.kind == info["kind"] == "mesh"
    assert o.vertices.shape == (info["vertices"], 3) and o.faces.shape == (info["faces"], 3)
    assert o.faces.dtype == np.uint32 and int(o.faces.max()) == info["vertices"] - 1
    assert o.watertight == info["watertight"]
    assert o.volume == info["volume"] and o.surface_area == info["surface_area"]
    assert list(o.center_of_mass) == info["center_of_mass"]
    assert o.center_of_mass_method == info["center_of_mass_method"]
    assert list(o.bbox_min) == info["bbox_min"] and list(o.bbox_max) == info["bbox_max"]
    assert list(o.gravity) == info["gravity"]
    assert o.samples.shape == o.normals.shape == (info["samples"], 3)
    for k in ("radius", "h_top", "h_bottom"):
        assert o.cylinder[k] == info["cylinder"][k]
    assert o.torque_scale == info["torque_scale"]
    assert o.warnings == info["warnings"]
    assert not o.samples.flags.writeable
    np.testing.assert_allclose(np.linalg.norm(o.normals, axis=1), 1.0, atol=1e-12)
    # Every sample lies on the surface.
    assert max(abs(o.signed_distance(p)) for p in o.samples[::25]) < 1e-9


def test_cylinder_distances_are_the_closed_form():
    o = graspmap.load_object(CYLINDER)
    # The study cylinder is a 64-gon prism of circumradius 4 cm and height 12 cm centred at 0 (its
    # OBJ holds the vertices to 10 digits: 1e-9 m).
    apothem = 0.04 * np.cos(np.pi / 64)
    assert o.signed_distance([0, 0, 0]) == pytest.approx(-apothem, abs=1e-9)
    assert o.signed_distance([0, 0, 0.1]) == pytest.approx(0.04, abs=1e-9)
    assert o.inside([0, 0, 0.05]) and not o.inside([0, 0, 0.07]) and not o.inside([0.05, 0, 0])
    assert o.volume == pytest.approx(0.5 * 64 * 0.04 ** 2 * np.sin(2 * np.pi / 64) * 0.12, rel=1e-9)


def test_scale_spacing_and_gravity_reach_the_model():
    small = graspmap.load_object(CYLINDER, scale=0.5, spacing=0.006, gravity=[1, 0, 0])
    info = cli_json("object", "info", CYLINDER, "--scale", "0.5", "--spacing", "0.006", "--gravity", "1,0,0")
    assert small.volume == info["volume"] and small.samples.shape[0] == info["samples"]
    assert list(small.gravity) == [1.0, 0.0, 0.0] and small.cylinder["radius"] == info["cylinder"]["radius"]
    assert small.sample_spacing == 0.006


def test_point_cloud_has_no_mesh(tmp_path):
    o = graspmap.load_object(CYLINDER)
    ply = tmp_path / "cloud.ply"
    with open(ply, "w") as f:
        f.write("ply\nformat ascii 1.0\nelement vertex %d\nproperty double x\nproperty double y\nproperty double z\n"
                "property double nx\nproperty double ny\nproperty double nz\nend_header\n" % len(o.samples))
        for p, n in zip(o.samples, o.normals):
            f.write("%r %r %r %r %r %r\n" % (*p, *n))
    c = graspmap.load_object(str(ply), spacing=0.004)
    info = cli_json("object", "info", str(ply), "--spacing", "0.004")
    assert c.kind == info["kind"] == "point_cloud"
    assert c.vertices is None and c.faces is None and c.volume is None
    assert list(c.center_of_mass) == info["center_of_mass"] and c.samples.shape[0] == info["samples"]


def test_hand_matches_hand_info():
    h = graspmap.load_hand(HAND)
    info = cli_json("hand", "info", HAND)
    assert h.name == info["name"] and h.fingertip_radius == info["fingertip_radius"]
    assert h.reach() == info["reach"]
    assert [f.name for f in h.fingers] == [f["name"] for f in info["fingers"]]
    for f, fi in zip(h.fingers, info["fingers"]):
        assert f.dofs == fi["dofs"]
        assert f.joint_names == [j["name"] for j in fi["joints"]]
        assert f.actuated == [j["actuated"] for j in fi["joints"]]
        act = [j for j in fi["joints"] if j["actuated"]]
        assert list(f.lower) == [j["lower"] for j in act] and list(f.upper) == [j["upper"] for j in act]
        assert f.rest.shape == (f.dofs,)
        assert repr(f) == "<graspmap.Finger %s: %d actuated of %d joints>" % (fi["name"], fi["dofs"], len(fi["joints"]))
    assert repr(h) == "<graspmap.Hand %s: %d fingers>" % (info["name"], len(info["fingers"]))
    assert type(h).__module__ == type(h.fingers[0]).__module__ == "graspmap"


def test_urdf_hand_is_the_yaml_hand():
    urdf = os.path.join(SRC, "config", "hands", "dlr_hit_ii.urdf")
    for u in (graspmap.load_hand(urdf), graspmap.load_hand(urdf, urdf[:-5] + ".hand.yaml")):
        h = graspmap.load_hand(HAND)
        assert u.name == h.name and u.reach() == h.reach()
        for fu, fh in zip(u.fingers, h.fingers):
            assert fu.joint_names == fh.joint_names and list(fu.upper) == list(fh.upper)
            q = fh.lower + 0.3 * (fh.upper - fh.lower)
            assert list(u.fingertip(fu.name, q)) == list(h.fingertip(fh.name, q))


def test_fingertip_jacobian_is_the_derivative_of_fingertip():
    h = graspmap.load_hand(HAND)
    rng = np.random.default_rng(3)
    for f in h.fingers:
        q = f.lower + (f.upper - f.lower) * rng.uniform(0.2, 0.8, f.dofs)
        J = h.fingertip_jacobian(f.name, q)
        assert J.shape == (3, f.dofs)
        for k in range(f.dofs):
            dq = np.zeros(f.dofs)
            dq[k] = 1e-6
            fd = (h.fingertip(f.name, q + dq) - h.fingertip(f.name, q - dq)) / 2e-6
            np.testing.assert_allclose(J[:, k], fd, atol=1e-8)
        # The tip stays within the hand's reach bound.
        assert np.linalg.norm(h.fingertip(f.name, q)) <= h.reach() + 1e-12


def test_bad_files_and_arguments_raise_named_errors(tmp_path):
    with pytest.raises(FileNotFoundError) as e:
        graspmap.load_object(str(tmp_path / "none.ply"))
    assert e.value.filename == str(tmp_path / "none.ply")
    with pytest.raises(FileNotFoundError):
        graspmap.load_hand(str(tmp_path / "none.yaml"))
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    with pytest.raises(graspmap.InputError, match="bad.yaml"):
        graspmap.load_hand(str(bad))
    empty = tmp_path / "empty.obj"
    empty.write_text("# nothing\n")
    with pytest.raises(graspmap.InputError, match="empty.obj"):
        graspmap.load_object(str(empty))
    with pytest.raises(graspmap.InputError, match="spacing"):
        graspmap.load_object(CYLINDER, spacing=-1)
    with pytest.raises(graspmap.InputError, match="gravity"):
        graspmap.load_object(CYLINDER, gravity=[0, 0, 0])
    h = graspmap.load_hand(HAND)
    with pytest.raises(graspmap.InputError, match="not a finger of hand dlr_hit_ii"):
        h.fingertip("pinky", [0, 0, 0])
    with pytest.raises(graspmap.InputError, match="2 values, finger thumb has 3"):
        h.fingertip("thumb", [0, 0])
    with pytest.raises(graspmap.InputError, match="not finite"):
        h.fingertip("thumb", [0, float("nan"), 0])
