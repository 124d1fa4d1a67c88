"""graspmap.physics_labels / Map.physics (python/graspmap_physics.cpp): a map's physics results as
numpy arrays, compared with the physics command's own CSV of the same run (an independent writer),
and the refusals: results of another map, a friction value the results do not hold."""
import csv
import os
import subprocess

import numpy as np
import pytest

import graspmap

BIN = os.environ["GRASPMAP_BIN"]
SRC = os.environ["GRASPMAP_SOURCE_DIR"]
MAP = os.path.join(SRC, "maps", "cylinder_study.gmap")
POSES = [17, 835, 4957]


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    d = tmp_path_factory.mktemp("physics")
    res, out = d / "r.gphys", d / "r.csv"
    r = subprocess.run([BIN, "physics", MAP, "--object", os.path.join(SRC, "meshes", "cylinder_study.obj"), "--hand",
                        os.path.join(SRC, "config", "hands", "dlr_hit_ii.yaml"), "--poses", ",".join(map(str, POSES)),
                        "--mu", "0.3,0.5", "--robustness", "--robustness-trials", "2", "-o", str(res), "--csv",
                        str(out), "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    with open(out) as f:
        rows = list(csv.DictReader(f))
    return res, rows


def test_labels_equal_the_csv_of_the_same_run(results):
    res, rows = results
    m = graspmap.Map(MAP)
    for mu in (0.3, 0.5):
        labels = m.physics(res, mu=mu)
        assert labels["mu"] == mu and labels["mu_values"] == [0.3, 0.5] and labels["checked"] == 3
        passed = labels["passed"]
        assert passed.shape == (len(m),) and passed.dtype == np.int8
        assert (passed == -1).sum() == len(m) - 3
        for row in (x for x in rows if float(x["mu"]) == mu):
            p = int(row["pose"])
            assert passed[p] == int(row["pass"])
            assert labels["failure"][p] == int(row["failure"])
            assert labels["robustness_trials"][p] == 2
            assert labels["robustness"][p] == pytest.approx(float(row["robustness"]), abs=1e-6)
            worst = max(float(row["displacement" + d + "_m"]) for d in ("+x", "-x", "+y", "-y", "+z", "-z"))
            assert labels["worst_displacement"][p] == pytest.approx(worst, rel=1e-5)
        assert np.isnan(labels["worst_displacement"][18]) and labels["robustness"][18] == -1
        assert not labels["passed"].flags.writeable
    assert graspmap.physics_labels(MAP, res)["mu"] == 0.3  # default: the first set
    assert labels["failure_names"][0] == "none" and labels["settings"]["physics.robustness_trials"] == "2"


def test_results_of_another_map_or_friction_are_refused(results):
    res, _ = results
    with pytest.raises(graspmap.InputError, match="physics results of another map"):
        graspmap.physics_labels(os.path.join(SRC, "maps", "box_60mm_coarse.gmap"), res)
    with pytest.raises(graspmap.InputError, match="holds results for mu 0.3, 0.5 only"):
        graspmap.physics_labels(MAP, res, mu=0.8)
    with pytest.raises(graspmap.InputError):
        graspmap.physics_labels(MAP, os.path.join(SRC, "README.md"))  # not a results file
