"""PEP 517 build backend of the graspmap Python package (pyproject.toml; docs/python.md).

No dependency beyond the standard library (pip and `python -m build` need no index): it runs the
project's CMake with Ninja to build the two extension modules (graspmap._graspmap and
graspmap._models) for the interpreter running it, then writes the wheel itself: the package files of
python/graspmap plus graspmap-<version>.dist-info/{METADATA, WHEEL, top_level.txt, RECORD}.

The version and summary are CMake's project(VERSION, DESCRIPTION) in CMakeLists.txt (one source of
truth); the name, requirements and readme come from pyproject.toml's [project] table.

Config settings (pip install -C key=value, python -m build -C key=value):
  build-dir   the CMake build directory (default: $GRASPMAP_WHEEL_BUILD_DIR, else
              <source>/build-wheel). An existing configured directory is reused as it is (it must
              have been configured for the same interpreter); an empty or missing one is configured
              (Release, Ninja, no tests, no benchmarks). ccache is used when present (CMakeLists.txt).
  jobs        parallel build jobs (default: CMake's, $CMAKE_BUILD_PARALLEL_LEVEL).
"""
import base64
import gzip
import hashlib
import io
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import tarfile
import time
import tomllib
import zipfile

NAME = "graspmap"
PACKAGE_FILES = ("__init__.py", "_graspmap.pyi", "_models.pyi", "py.typed")
EXTENSIONS = ("_graspmap", "_models")
TARGETS = ("graspmap_python", "graspmap_python_models")


class BuildError(RuntimeError):
    """A build that cannot produce a correct wheel (the message says why)."""


def _root():
    return os.path.abspath(os.getcwd())  # PEP 517: the hooks run in the source tree's root


def _log(msg):
    print("graspmap backend: " + msg, file=sys.stderr, flush=True)


def _cmake_project(root):
    """(version, description) of CMakeLists.txt's project(graspmap VERSION x.y.z ... DESCRIPTION "...")."""
    with open(os.path.join(root, "CMakeLists.txt"), encoding="utf-8") as f:
        m = re.search(r"\bproject\(\s*graspmap\s+VERSION\s+([0-9]+(?:\.[0-9]+)*)([^)]*)\)", f.read())
    if not m:
        raise BuildError("CMakeLists.txt: no project(graspmap VERSION x.y.z)")
    d = re.search(r'DESCRIPTION\s+"([^"]*)"', m.group(2))
    return m.group(1), " ".join(d.group(1).split()) if d else None


def _version(root):
    return _cmake_project(root)[0]


def _project(root):
    with open(os.path.join(root, "pyproject.toml"), "rb") as f:
        project = tomllib.load(f).get("project", {})
    if project.get("name") != NAME or not {"version", "description"} <= set(project.get("dynamic", [])):
        raise BuildError("pyproject.toml: [project] must have name = \"graspmap\" and dynamic = [\"version\", "
                         "\"description\"] (CMakeLists.txt's project() holds them)")
    return project


def _metadata(root):
    project = _project(root)
    version, description = _cmake_project(root)
    lines = ["Metadata-Version: 2.1", "Name: " + NAME, "Version: " + version]
    if description:
        lines.append("Summary: " + description)
    if "requires-python" in project:
        lines.append("Requires-Python: " + project["requires-python"])
    lines += ["Requires-Dist: " + d for d in project.get("dependencies", [])]
    lines += ["Project-URL: %s, %s" % kv for kv in project.get("urls", {}).items()]
    body = ""
    if "readme" in project:
        lines.append("Description-Content-Type: text/markdown")
        with open(os.path.join(root, project["readme"]), encoding="utf-8") as f:
            body = "\n" + f.read()
    return ("\n".join(lines) + "\n" + body).encode("utf-8")


def _tag():
    """cp311-cp311-linux_x86_64 for CPython 3.11 on x86-64 Linux (the running interpreter)."""
    if sys.implementation.name != "cpython":
        raise BuildError("the extension modules are built for CPython, not " + sys.implementation.name)
    py = "cp%d%d" % sys.version_info[:2]
    abi = py + ("d" if hasattr(sys, "gettotalrefcount") else "")
    plat = sysconfig.get_platform().replace("-", "_").replace(".", "_")
    return "%s-%s-%s" % (py, abi, plat)


def _dist_info(root):
    return "%s-%s.dist-info" % (NAME, _version(root))


def _wheel_file(tag):
    return ("Wheel-Version: 1.0\nGenerator: graspmap_backend\nRoot-Is-Purelib: false\nTag: %s\n" % tag).encode()


def _cache_value(cache, key):
    with open(cache, encoding="utf-8", errors="replace") as f:
        for line in f:
            if line.startswith(key + ":"):
                return line.split("=", 1)[1].strip()
    return None


def _build_dir(root, settings):
    d = settings.get("build-dir") or os.environ.get("GRASPMAP_WHEEL_BUILD_DIR") or os.path.join(root, "build-wheel")
    return os.path.abspath(os.path.join(root, d))


def _configure(root, build, python):
    """Checks a configured build directory (same interpreter, same source, the module on), or
    configures a new one (also one whose earlier configure did not finish)."""
    cache = os.path.join(build, "CMakeCache.txt")
    if os.path.exists(cache):
        configured = _cache_value(cache, "Python3_EXECUTABLE")
        if not configured or os.path.realpath(configured) != os.path.realpath(python):
            raise BuildError("%s is configured for the interpreter %s, not %s (the running one): choose another "
                             "build-dir" % (build, configured, python))
        source = _cache_value(cache, "CMAKE_HOME_DIRECTORY")
        if source and os.path.realpath(source) != os.path.realpath(root):
            raise BuildError("%s is the build directory of %s, not of %s: choose another build-dir" %
                             (build, source, root))
        if _cache_value(cache, "GRASPMAP_BUILD_PYTHON") not in ("ON", "TRUE", "1"):
            raise BuildError(build + " is configured with GRASPMAP_BUILD_PYTHON=OFF")
        if os.path.exists(os.path.join(build, "build.ninja")) or os.path.exists(os.path.join(build, "Makefile")):
            _log("reusing the build directory " + build)
            return
    _log("configuring " + build)
    cmd = ["cmake", "-S", root, "-B", build, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
           "-DPython3_EXECUTABLE=" + python, "-DGRASPMAP_BUILD_PYTHON=ON", "-DBUILD_TESTING=OFF",
           "-DGRASPMAP_BUILD_BENCHMARKS=OFF"]
    _run(cmd)


def _stderr_fd():
    """CMake's output goes to stderr: a hook's stdout stays the frontend's (and the callers')."""
    try:
        return sys.stderr.fileno()
    except (AttributeError, OSError, ValueError):
        return None


def _run(cmd):
    try:
        subprocess.run(cmd, check=True, stdout=_stderr_fd())
    except FileNotFoundError as e:
        raise BuildError("%s not found (scripts/setup.sh installs cmake and ninja-build)" % cmd[0]) from e
    except subprocess.CalledProcessError as e:
        raise BuildError("`%s` failed with exit status %d" % (" ".join(cmd), e.returncode)) from e


def _build_extensions(root, settings):
    """Builds the two modules; returns {name in the wheel: path of the file}."""
    unknown = sorted(set(settings) - {"build-dir", "jobs"})
    if unknown:
        raise BuildError("unknown config setting %r (known: build-dir, jobs)" % unknown[0])
    jobs = settings.get("jobs")
    if jobs is not None and not (str(jobs).isdigit() and int(jobs) > 0):
        raise BuildError("jobs = %r: not a positive integer" % jobs)
    python = os.path.realpath(sys.executable)  # a venv's interpreter is its base's: same ABI
    build = _build_dir(root, settings)
    _configure(root, build, python)
    cmd = ["cmake", "--build", build, "--target", *TARGETS]
    if jobs is not None:
        cmd += ["--parallel", str(int(jobs))]
    _run(cmd)
    suffix = sysconfig.get_config_var("EXT_SUFFIX")
    files = {}
    for ext in EXTENSIONS:
        path = os.path.join(build, "python", NAME, ext + suffix)
        if not os.path.isfile(path):
            raise BuildError("%s was not built (the build directory's interpreter has another ABI than %s?)" %
                             (path, suffix))
        files["%s/%s%s" % (NAME, ext, suffix)] = path
    for f in PACKAGE_FILES:
        files["%s/%s" % (NAME, f)] = os.path.join(root, "python", NAME, f)
    return files


def _zip_time():
    """SOURCE_DATE_EPOCH when set, else 1980-01-01: the same inputs give the same wheel bytes."""
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    if epoch:
        return time.gmtime(max(int(epoch), 315532800))[:6]
    return (1980, 1, 1, 0, 0, 0)


def _record_line(name, data):
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return "%s,sha256=%s,%d" % (name, digest, len(data))


def _write_wheel(path, entries, dist_info):
    """entries: (name in the wheel, bytes, executable) in order; dist_info/RECORD is appended."""
    record_name = dist_info + "/RECORD"
    record = [_record_line(n, d) for n, d, _ in entries] + [record_name + ",,"]
    entries = entries + [(record_name, ("\n".join(record) + "\n").encode(), False)]
    tmp = path + ".part"
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data, executable in entries:
            info = zipfile.ZipInfo(name, date_time=_zip_time())
            info.external_attr = (0o100755 if executable else 0o100644) << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, data)
    os.replace(tmp, path)


# ---- PEP 517 hooks ------------------------------------------------------------------------------

def get_requires_for_build_wheel(config_settings=None):
    return []


def get_requires_for_build_sdist(config_settings=None):
    return []


def prepare_metadata_for_build_wheel(metadata_directory, config_settings=None):
    root = _root()
    d = os.path.join(metadata_directory, _dist_info(root))
    os.makedirs(d, exist_ok=True)
    for name, data in (("METADATA", _metadata(root)), ("WHEEL", _wheel_file(_tag())),
                       ("top_level.txt", (NAME + "\n").encode())):
        with open(os.path.join(d, name), "wb") as f:
            f.write(data)
    return os.path.basename(d)


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    root = _root()
    settings = dict(config_settings or {})
    tag = _tag()
    files = _build_extensions(root, settings)
    entries = []
    for name in sorted(files):
        with open(files[name], "rb") as f:
            entries.append((name, f.read(), name.endswith(".so")))
    info = _dist_info(root)
    entries += [(info + "/METADATA", _metadata(root), False), (info + "/WHEEL", _wheel_file(tag), False),
                (info + "/top_level.txt", (NAME + "\n").encode(), False)]
    wheel = "%s-%s-%s.whl" % (NAME, _version(root), tag)
    os.makedirs(wheel_directory, exist_ok=True)
    _write_wheel(os.path.join(wheel_directory, wheel), entries, info)
    _log("wrote " + os.path.join(wheel_directory, wheel))
    return wheel


def _source_files(root):
    """The files of the source distribution: git's tracked and untracked-but-not-ignored files, or
    (an unpacked sdist, no git) every file but build directories."""
    if shutil.which("git") and subprocess.run(["git", "-C", root, "rev-parse"], capture_output=True).returncode == 0:
        out = subprocess.run(["git", "-C", root, "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                             check=True, capture_output=True).stdout
        names = [n.decode() for n in out.split(b"\0") if n]
        return sorted(n for n in names if os.path.isfile(os.path.join(root, n)))
    names = []
    for d, dirs, files in os.walk(root):
        rel = os.path.relpath(d, root)
        dirs[:] = [x for x in dirs if not (rel == "." and (x.startswith("build") or x == ".git"))]
        names += [os.path.normpath(os.path.join(rel, f)) for f in files if not (rel == "." and f == "PKG-INFO")]
    return sorted(names)


def build_sdist(sdist_directory, config_settings=None):
    root = _root()
    base = "%s-%s" % (NAME, _version(root))
    mtime = max(int(os.environ.get("SOURCE_DATE_EPOCH") or 0), 315532800)  # at least 1980-01-01, as the wheel
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w", format=tarfile.PAX_FORMAT) as tar:
        def add(name, data, mode=0o644):
            info = tarfile.TarInfo(base + "/" + name)
            info.size, info.mtime, info.mode = len(data), mtime, mode
            tar.addfile(info, io.BytesIO(data))
        add("PKG-INFO", _metadata(root))
        for name in _source_files(root):
            path = os.path.join(root, name)
            with open(path, "rb") as f:
                add(name, f.read(), 0o755 if os.access(path, os.X_OK) else 0o644)
    sdist = base + ".tar.gz"
    os.makedirs(sdist_directory, exist_ok=True)
    with open(os.path.join(sdist_directory, sdist), "wb") as f:
        with gzip.GzipFile(fileobj=f, mode="wb", mtime=0, filename="") as gz:
            gz.write(buf.getvalue())
    _log("wrote " + os.path.join(sdist_directory, sdist))
    return sdist
