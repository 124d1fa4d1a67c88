"""The Python package as pip installs it (pyproject.toml, python/backend/graspmap_backend.py): into
fresh virtual environments (--system-site-packages, for Debian's numpy), offline (--no-index), once by
`pip install <source>` and once from a wheel of `python3 -m build --wheel`, then imported outside the
source tree without PYTHONPATH and checked against the CLI, the project version and the wheel's own
RECORD. Run by ctest (Python.PipInstall) with GRASPMAP_BIN, GRASPMAP_SOURCE_DIR, GRASPMAP_PYTHON (the
module's interpreter) and GRASPMAP_WHEEL_BUILD_DIR (the project's build directory: the backend
reuses it, so nothing is recompiled)."""
import base64
import csv
import hashlib
import importlib.util
import io
import json
import os
import re
import subprocess
import sys
import sysconfig
import tarfile
import zipfile

import pytest

BIN = os.environ["GRASPMAP_BIN"]
SRC = os.environ["GRASPMAP_SOURCE_DIR"]
PY = os.environ.get("GRASPMAP_PYTHON", "/usr/bin/python3")
BUILD = os.environ["GRASPMAP_WHEEL_BUILD_DIR"]
MAP = os.path.join(SRC, "maps", "cylinder_study.gmap")
HAND = os.path.join(SRC, "config", "hands", "dlr_hit_ii.yaml")

# Run in each environment, outside the source tree: what the installed package reports, as JSON.
PROBE = r"""
import base64, hashlib, importlib.metadata as md, json, os, sys
import numpy as np
import graspmap
out = {"file": graspmap.__file__, "sys_path": sys.path, "version": md.version("graspmap"),
       "module_version": graspmap.__version__}
dist = md.distribution("graspmap")
out["files"] = sorted(str(f) for f in dist.files)
out["bad_hashes"] = []
for f in dist.files:
    if f.hash is None:
        continue
    data = f.locate().read_bytes()
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    if f.hash.mode != "sha256" or digest != f.hash.value or len(data) != f.size:
        out["bad_hashes"].append(str(f))
m = graspmap.Map(sys.argv[1])
out.update(poses=len(m), sigma=m.sigma, grid=list(m.grid), repr=repr(m), object_repr=repr(m.object))
lo, hi = m.origin, m.origin + m.sigma * np.array(m.grid)
points = np.random.default_rng(3).uniform(lo, hi, size=(100, 3))
out["batched"] = m.nearest_valid(points).tolist()
out["single"] = [list(m.nearest_valid(p)) for p in points]
corrupt = os.path.join(os.getcwd(), "corrupt.gmap")
with open(sys.argv[1], "rb") as f:
    data = bytearray(f.read())
data[len(data) // 2] ^= 0xFF
with open(corrupt, "wb") as f:
    f.write(data)
for path in (corrupt, os.path.join(os.getcwd(), "missing.gmap")):
    try:
        graspmap.Map(path)
        out.setdefault("errors", []).append(None)
    except Exception as e:
        out.setdefault("errors", []).append([type(e).__module__, type(e).__qualname__, str(e)])
out["lazy"] = "graspmap._models" not in sys.modules
out["hand"] = graspmap.load_hand(sys.argv[2]).name
print(json.dumps(out))
"""


def clean_env():
    """No PYTHONPATH (the package must come from the environment), no pip configuration, no wheel
    cache in the user's home."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "PIP_"))}
    env.update(PIP_DISABLE_PIP_VERSION_CHECK="1", PIP_NO_CACHE_DIR="1")
    return env


def run(cmd, cwd, check=True):
    r = subprocess.run(cmd, cwd=cwd, env=clean_env(), capture_output=True, text=True)
    if check:
        assert r.returncode == 0, "%s\n%s\n%s" % (" ".join(map(str, cmd)), r.stdout[-3000:], r.stderr[-3000:])
    return r


def project_version():
    with open(os.path.join(SRC, "CMakeLists.txt")) as f:
        return re.search(r"project\(graspmap VERSION ([0-9.]+)", f.read()).group(1)


def make_venv(path):
    have = subprocess.run([PY, "-c", "import ensurepip, venv"], capture_output=True).returncode == 0
    if not have:
        pytest.skip("python3-venv is not installed (scripts/setup.sh installs it): no virtual environment")
    run([PY, "-m", "venv", "--system-site-packages", str(path)], cwd=str(path.parent))
    return str(path / "bin" / "python")


def probe(python, venv, tmp_path):
    work = tmp_path / "probe"
    work.mkdir(exist_ok=True)
    out = json.loads(run([python, "-c", PROBE, MAP, HAND], cwd=str(work)).stdout)
    assert out["file"].startswith(str(venv) + os.sep), out["file"]
    assert not any(p.startswith((SRC, BUILD)) for p in out["sys_path"] if p)
    return out


@pytest.fixture(scope="module")
def cli():
    r = subprocess.run([BIN, "info", MAP, "--json"], capture_output=True, text=True, check=True)
    version = subprocess.run([BIN, "--version"], capture_output=True, text=True, check=True).stdout.strip()
    hand = json.loads(subprocess.run([BIN, "hand", "info", HAND, "--json"], capture_output=True, text=True,
                                     check=True).stdout)
    return json.loads(r.stdout), version, hand["name"]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    """A wheel of `python3 -m build --wheel` (the backend reusing the build directory)."""
    if subprocess.run([PY, "-c", "import build"], capture_output=True).returncode != 0:
        pytest.skip("python3-build is not installed (scripts/setup.sh installs it)")
    out = tmp_path_factory.mktemp("dist")
    run([PY, "-m", "build", "--wheel", "--outdir", str(out), "-C", "build-dir=" + BUILD, SRC], cwd=str(out))
    wheels = sorted(out.glob("*.whl"))
    assert len(wheels) == 1, wheels
    return wheels[0]


def check_installed(out, cli):
    info, cli_version, hand = cli
    version = project_version()
    assert out["version"] == out["module_version"] == cli_version == version
    assert out["poses"] == info["poses"] and out["sigma"] == info["sigma"] and out["grid"] == info["grid"]
    assert out["repr"] == "graspmap.Map(%r, poses=%d, grid=(%d, %d, %d), sigma=%r, valid_voxels=%d)" % (
        MAP, info["poses"], *info["grid"], info["sigma"], info["valid_voxels"])
    assert out["object_repr"].startswith("graspmap.ObjectRecord(center_of_mass=(")
    assert out["batched"] == out["single"] and len(out["batched"]) == 100
    assert out["bad_hashes"] == []
    suffix = sysconfig.get_config_var("EXT_SUFFIX")
    info_dir = "graspmap-%s.dist-info" % version
    for f in ("graspmap/__init__.py", "graspmap/_graspmap" + suffix, "graspmap/_models" + suffix,
              "graspmap/_graspmap.pyi", "graspmap/_models.pyi", "graspmap/py.typed", info_dir + "/METADATA",
              info_dir + "/WHEEL", info_dir + "/RECORD", info_dir + "/top_level.txt"):
        assert f in out["files"], f
    corrupt, missing = out["errors"]
    assert corrupt[:2] == ["graspmap", "InputError"] and corrupt[2].split(": ")[0].endswith(os.sep + "corrupt.gmap")
    assert missing[:2] == ["builtins", "FileNotFoundError"] and "missing.gmap" in missing[2]
    assert out["lazy"] and out["hand"] == hand  # the heavy module is imported on first use, and works


def test_pip_install_of_the_source_tree(tmp_path, cli):
    venv = tmp_path / "venv"
    python = make_venv(venv)
    r = run([python, "-m", "pip", "install", "--no-index", "--config-settings", "build-dir=" + BUILD, SRC],
            cwd=str(tmp_path))
    assert "Successfully installed graspmap-" + project_version() in r.stdout
    check_installed(probe(python, venv, tmp_path), cli)


def test_wheel_from_build_installs(tmp_path, cli, wheel):
    venv = tmp_path / "venv"
    python = make_venv(venv)
    run([python, "-m", "pip", "install", "--no-index", str(wheel)], cwd=str(tmp_path))
    check_installed(probe(python, venv, tmp_path), cli)


def expected_tag():
    py = "cp%d%d" % sys.version_info[:2]
    return "%s-%s-%s" % (py, py, sysconfig.get_platform().replace("-", "_").replace(".", "_"))


def test_wheel_contents_tag_and_record(wheel):
    """The name and WHEEL tag are the interpreter's; every member is in RECORD with its sha256 and size;
    METADATA holds the project's version and numpy."""
    version = project_version()
    assert wheel.name == "graspmap-%s-%s.whl" % (version, expected_tag())
    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
        info = "graspmap-%s.dist-info/" % version
        rows = list(csv.reader(io.StringIO(z.read(info + "RECORD").decode())))
        assert sorted(r[0] for r in rows) == sorted(names)
        for name, digest, size in rows:
            if name == info + "RECORD":
                assert digest == size == ""
                continue
            data = z.read(name)
            assert digest == "sha256=" + base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
            assert int(size) == len(data)
        wheel_meta = z.read(info + "WHEEL").decode()
        assert "Tag: %s\n" % expected_tag() in wheel_meta and "Root-Is-Purelib: false\n" in wheel_meta
        meta = z.read(info + "METADATA").decode()
        assert "\nVersion: %s\n" % version in meta and "\nRequires-Dist: numpy\n" in meta
        assert all(n.startswith(("graspmap/", info)) for n in names)


def backend(*code, cwd=SRC):
    """Runs a snippet with the backend imported (cwd: the source root, as PEP 517 says)."""
    prelude = "import sys; sys.path.insert(0, %r); import graspmap_backend as b\n" % os.path.join(SRC, "python",
                                                                                             "backend")
    env = dict(clean_env(), PYTHONDONTWRITEBYTECODE="1")  # no __pycache__ in the source tree
    return subprocess.run([PY, "-c", prelude + "\n".join(code)], cwd=cwd, env=env, capture_output=True, text=True)


def test_wheel_is_deterministic(tmp_path, wheel):
    """A second build from the same build directory gives the same bytes (fixed zip times and order)."""
    r = backend("print(b.build_wheel(%r, {'build-dir': %r}))" % (str(tmp_path), BUILD))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / r.stdout.strip()).read_bytes() == wheel.read_bytes()


def test_build_dir_of_another_interpreter_is_refused(tmp_path):
    """A build directory configured for another Python: one error naming both, no wheel written."""
    build = tmp_path / "other"
    build.mkdir()
    (build / "CMakeCache.txt").write_text("Python3_EXECUTABLE:FILEPATH=/opt/other/bin/python3\n"
                                          "GRASPMAP_BUILD_PYTHON:BOOL=ON\n")
    out = tmp_path / "out"
    r = backend("b.build_wheel(%r, {'build-dir': %r})" % (str(out), str(build)))
    assert r.returncode != 0
    assert "BuildError: %s is configured for the interpreter /opt/other/bin/python3" % build in r.stderr
    assert not out.exists() or not any(out.iterdir())


def test_bad_config_settings_are_refused(tmp_path):
    """A misspelt setting, a bad job count, another source tree's build directory: one error each."""
    out = tmp_path / "out"
    for settings, message in [({"build_dir": BUILD}, "unknown config setting 'build_dir' (known: build-dir, jobs)"),
                              ({"build-dir": BUILD, "jobs": "two"}, "jobs = 'two': not a positive integer")]:
        r = backend("b.build_wheel(%r, %r)" % (str(out), settings))
        assert r.returncode != 0 and "BuildError: " + message in r.stderr, r.stderr
    other = tmp_path / "src"
    other.mkdir()
    for f in ("CMakeLists.txt", "pyproject.toml"):
        (other / f).write_bytes(open(os.path.join(SRC, f), "rb").read())
    r = backend("b.build_wheel(%r, {'build-dir': %r})" % (str(out), BUILD), cwd=str(other))
    assert r.returncode != 0
    assert "BuildError: %s is the build directory of %s, not of %s" % (BUILD, SRC, other) in r.stderr, r.stderr
    assert not out.exists() or not any(out.iterdir())


def test_sdist_holds_the_source_files(tmp_path):
    """build_sdist: graspmap-<version>/ + PKG-INFO + git's file list (tracked and untracked, not
    ignored), so that the wheel can be built from it; no build directory."""
    r = backend("print(b.build_sdist(%r))" % str(tmp_path))
    assert r.returncode == 0, r.stderr
    version = project_version()
    assert r.stdout.strip() == "graspmap-%s.tar.gz" % version
    with tarfile.open(tmp_path / r.stdout.strip()) as t:
        names = t.getnames()
        pkg_info = t.extractfile("graspmap-%s/PKG-INFO" % version).read().decode()
    base = "graspmap-%s/" % version
    assert all(n.startswith(base) for n in names)
    git = subprocess.run(["git", "-C", SRC, "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                         capture_output=True)
    if git.returncode != 0:
        pytest.skip("the source tree is not a git checkout: no file list to compare")
    expected = {n for n in git.stdout.decode().split("\0") if n and os.path.isfile(os.path.join(SRC, n))}
    assert {n[len(base):] for n in names} == expected | {"PKG-INFO"}
    for f in ("pyproject.toml", "CMakeLists.txt", "python/backend/graspmap_backend.py", "python/graspmap/py.typed"):
        assert f in expected
    assert not any(n[len(base):].startswith("build") for n in names)
    assert "\nVersion: %s\n" % version in pkg_info
