"""graspmap view in a real browser: headless Chromium (WebGL through SwiftShader) opens the page from
file://, and what the page reports (its DOM after the first frame) is compared with the map's own
numbers from an independent path (`graspmap info --json`, the poses CSV of `graspmap export`). A
screenshot is decoded and checked for drawn content, and saved for docs/viewer.md.
Run by ctest (Python.Viewer) with GRASPMAP_BIN, GRASPMAP_SOURCE_DIR and GRASPMAP_SHOT_DIR set;
skips with a message where Chromium is not installed (scripts/setup.sh installs it)."""
import colorsys
import csv
import html.parser
import json
import os
import shutil
import struct
import subprocess
import zlib
from collections import defaultdict

import numpy as np
import pytest

BIN = os.environ["GRASPMAP_BIN"]
SRC = os.environ["GRASPMAP_SOURCE_DIR"]
SHOT_DIR = os.environ.get("GRASPMAP_SHOT_DIR", "")
MAP = os.path.join(SRC, "maps", "cylinder_study.gmap")
MESH = os.path.join(SRC, "meshes", "cylinder_study.obj")
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
WIDTH, HEIGHT = 1280, 800

needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="chromium is not installed (apt-get install chromium; scripts/setup.sh installs it)")


def run(*args):
    return subprocess.run([BIN, *args], capture_output=True, text=True)


def chromium(tmp_path, url, *extra):
    """Headless Chromium on `url`; returns its stdout (the DOM with --dump-dom)."""
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
           "--user-data-dir=" + str(tmp_path / "chromium-profile"), "--window-size=%d,%d" % (WIDTH, HEIGHT),
           "--hide-scrollbars", "--virtual-time-budget=30000", *extra, url]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stderr[-2000:]
    return r.stdout


class Dom(html.parser.HTMLParser):
    """The attributes of elements with an id, and of every table row with data-pose."""

    def __init__(self, text):
        super().__init__()
        self.by_id, self.rows, self.body_attrs = {}, [], {}
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "body":
            self.body_attrs = a
        if "id" in a:
            self.by_id[a["id"]] = a
        if tag == "tr" and "data-pose" in a:
            self.rows.append(a)


def page_dom(tmp_path, page, query=""):
    return Dom(chromium(tmp_path, "file://" + str(page / "index.html") + query, "--dump-dom"))


@pytest.fixture(scope="module")
def oracle(tmp_path_factory):
    """The map's numbers from the CLI: info --json and the poses CSV, per voxel."""
    d = tmp_path_factory.mktemp("oracle")
    poses = str(d / "poses.csv")
    r = run("export", MAP, "--poses-csv", poses)
    assert r.returncode == 0, r.stderr
    info = json.loads(run("info", MAP, "--json").stdout)
    with open(poses) as f:
        rows = list(csv.DictReader(f))
    by_voxel = defaultdict(list)
    for n, row in enumerate(rows):
        by_voxel[(int(row["i"]), int(row["j"]), int(row["k"]))].append((n, float(np.float32(row["epsilon"]))))
    return info, rows, by_voxel


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    """The page of the study cylinder's map with its mesh and one replayed approach."""
    d = tmp_path_factory.mktemp("view")
    replay = d / "replay"
    r = run("replay", "--map", MAP, "--script", os.path.join(SRC, "config", "replay", "side_approach.yaml"),
            "-o", str(replay), "--json")
    assert r.returncode == 0, r.stderr
    out = d / "page"
    r = run("view", MAP, "--object", MESH, "--trajectory", str(replay), "-o", str(out), "--json")
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout)
    with open(replay / "trajectory.csv") as f:
        steps = sum(1 for _ in f) - 1
    return out, summary, steps


def test_view_json_summary_names_every_file(page, oracle):
    out, summary, _ = page
    info = oracle[0]
    assert summary["valid_voxels"] == info["valid_voxels"]
    assert summary["poses"] == info["poses"]
    assert summary["mesh"] is True and summary["trajectories"] == 1
    assert sorted(summary["files"]) == sorted(os.listdir(out))
    assert summary["index"] == str(out / "index.html")


@needs_chromium
def test_page_draws_and_reports_the_maps_counts(page, oracle, tmp_path):
    out, _, steps = page
    info = oracle[0]
    dom = page_dom(tmp_path, out, "?section=none")
    status = dom.by_id["status"]
    assert "data-error" not in status, status.get("data-error")
    assert status["data-ready"] == "1"
    assert int(status["data-voxels"]) == info["valid_voxels"]
    assert int(status["data-shown"]) == info["valid_voxels"]
    assert int(status["data-poses"]) == info["poses"]
    assert int(status["data-drawn"]) > 0.02 * WIDTH * HEIGHT  # WebGL drew the scene
    zones = chromium(tmp_path, "file://" + str(out / "index.html"), "--dump-dom")
    assert "trajectory.csv (%d steps" % steps in zones


@needs_chromium
def test_threshold_and_section_hide_exactly_the_voxels_they_name(page, oracle, tmp_path):
    out, _, _ = page
    _, rows, by_voxel = oracle
    best = {v: max(e for _, e in ps) for v, ps in by_voxel.items()}
    median = float(np.median(list(best.values())))
    status = page_dom(tmp_path, out, "?section=none&threshold=%r" % median).by_id["status"]
    thr = float(status["data-threshold"])
    assert abs(thr - median) <= 0.002 * max(best.values())  # the slider's step is 1/1000 of the range
    assert int(status["data-shown"]) == sum(1 for e in best.values() if e >= thr)
    # The default section hides the voxels whose centre has y below a plane near the centre of mass.
    status = page_dom(tmp_path, out).by_id["status"]
    axis, at = status["data-section"].split(":")
    assert axis == "y"
    info = oracle[0]
    origin, sigma = info["origin"], info["sigma"]
    ys = [origin[1] + sigma * (j + 0.5) for (_, j, _) in best]
    lo = sum(1 for y in ys if y >= float(at) + 1e-9)
    hi = sum(1 for y in ys if y >= float(at) - 1e-9)
    assert lo <= int(status["data-shown"]) <= hi
    assert 0 < int(status["data-shown"]) < len(best)


@needs_chromium
def test_selected_voxel_lists_its_poses_with_their_epsilon(page, oracle, tmp_path):
    out, _, _ = page
    _, rows, by_voxel = oracle
    voxel = max(by_voxel, key=lambda v: (len(by_voxel[v]), v))
    dom = page_dom(tmp_path, out, "?voxel=%d,%d,%d" % voxel)
    sel = dom.by_id["selection"]
    assert sel["data-voxel"] == "%d,%d,%d" % voxel
    assert int(sel["data-poses"]) == len(by_voxel[voxel])
    assert [int(r["data-pose"]) for r in dom.rows] == [n for n, _ in by_voxel[voxel]]
    for r, (_, eps) in zip(dom.rows, by_voxel[voxel]):
        assert float(r["data-epsilon"]) == pytest.approx(eps, rel=1e-7)
    best = max(by_voxel[voxel], key=lambda p: p[1])[0]
    assert int(sel["data-pose"]) == best  # the voxel's best pose is shown with its contacts


@needs_chromium
def test_pose_parameter_selects_the_poses_voxel(page, oracle, tmp_path):
    out, _, _ = page
    _, rows, _ = oracle
    n = len(rows) // 3
    sel = page_dom(tmp_path, out, "?pose=%d" % n).by_id["selection"]
    assert sel["data-pose"] == str(n)
    assert sel["data-voxel"] == "%s,%s,%s" % (rows[n]["i"], rows[n]["j"], rows[n]["k"])


@needs_chromium
def test_page_reports_what_it_cannot_show(page, tmp_path):
    out, _, _ = page
    status = page_dom(tmp_path, out, "?voxel=999,0,0").by_id["status"]
    assert "is not a valid voxel of this map" in status["data-error"]
    broken = tmp_path / "broken"
    shutil.copytree(out, broken)
    os.remove(broken / "data.js")
    status = page_dom(tmp_path, broken).by_id["status"]
    assert status["data-error"] == "data.js did not load"


HOSTILE = "<img src=x onerror=document.body.dataset.%s=1>"


@needs_chromium
def test_names_from_files_are_text_not_markup(tmp_path):
    """Maps and meshes are shared between labs: a hand name, a finger name, an object file name (the
    map's provenance object.file) and a trajectory's file name, each an HTML element with a script in
    it, must show as text and run nothing, also in the selected voxel's table and pose detail."""
    hand = open(os.path.join(SRC, "config", "hands", "dlr_hit_ii.yaml")).read()
    hand = hand.replace("name: dlr_hit_ii", 'name: "%s"' % (HOSTILE % "pwnedHand"), 1)
    hand = hand.replace("- name: thumb", '- name: "%s"' % (HOSTILE % "pwnedFinger"), 1)
    (tmp_path / "hand.yaml").write_text(hand)
    (tmp_path / "gen.yaml").write_text('sigma: 0.03\norientations: 24\nfingers: ["%s", index, middle]\n'
                                       % (HOSTILE % "pwnedFinger"))
    obj = tmp_path / ((HOSTILE % "pwnedObject") + ".obj")
    shutil.copyfile(os.path.join(SRC, "meshes", "box_60mm.obj"), obj)
    gmap = tmp_path / "hostile.gmap"
    r = run("generate", "--object", str(obj), "--hand", str(tmp_path / "hand.yaml"), "--config",
            str(tmp_path / "gen.yaml"), "-q", "-o", str(gmap))
    assert r.returncode == 0, r.stderr
    replay = tmp_path / "replay"
    r = run("replay", "--map", str(gmap), "--script", os.path.join(SRC, "config", "replay", "side_approach.yaml"),
            "-o", str(replay), "-q")
    assert r.returncode == 0, r.stderr
    trajectory = tmp_path / ((HOSTILE % "pwnedTrajectory") + ".csv")  # the page names a trajectory by its file
    shutil.copyfile(replay / "trajectory.csv", trajectory)
    out = tmp_path / "page"
    r = run("view", str(gmap), "--object", str(obj), "--trajectory", str(trajectory), "-o", str(out), "-q")
    assert r.returncode == 0, r.stderr
    info = json.loads(run("info", str(gmap), "--json").stdout)
    assert info["poses"] > 0
    text = chromium(tmp_path, "file://" + str(out / "index.html") + "?pose=0", "--dump-dom")
    dom = Dom(text)
    assert dom.by_id["status"].get("data-ready") == "1", dom.by_id["status"]
    assert dom.by_id["selection"]["data-pose"] == "0"  # the table and the pose detail with the finger names
    body = dom.body_attrs
    assert not any(k.startswith("data-pwned") for k in body), body  # dataset.pwnedHand is data-pwned-hand
    for name in ("pwnedHand", "pwnedFinger", "pwnedObject", "pwnedTrajectory"):
        assert "&lt;img src=x onerror=document.body.dataset.%s=1&gt;" % name in text, name + " not shown as text"
    assert "<img" not in text


def read_png(path):
    """8-bit RGB or RGBA, non-interlaced PNG -> (width, height, rows of pixel tuples)."""
    with open(path, "rb") as f:
        data = f.read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, width = 8, b"", None
    while pos < len(data):
        (length,), kind = struct.unpack(">I", data[pos:pos + 4]), data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, color, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and color in (2, 6) and interlace == 0
            channels = 3 if color == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw, stride = zlib.decompress(idat), width * channels
    prev, out = bytearray(stride), []
    for y in range(height):
        line = raw[y * (stride + 1):(y + 1) * (stride + 1)]
        ftype, cur = line[0], bytearray(line[1:])
        for x in range(stride):
            a = cur[x - channels] if x >= channels else 0
            b, c = prev[x], prev[x - channels] if x >= channels else 0
            if ftype == 1:
                cur[x] = (cur[x] + a) & 255
            elif ftype == 2:
                cur[x] = (cur[x] + b) & 255
            elif ftype == 3:
                cur[x] = (cur[x] + (a + b) // 2) & 255
            elif ftype == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                cur[x] = (cur[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        out.append(bytes(cur))
        prev = cur
    return width, height, channels, out


@needs_chromium
def test_screenshot_shows_voxels_object_and_selection(page, oracle, tmp_path):
    out, _, _ = page
    _, _, by_voxel = oracle
    voxel = max(by_voxel, key=lambda v: (len(by_voxel[v]), v))
    shot = tmp_path / "viewer.png"
    chromium(tmp_path, "file://" + str(out / "index.html") + "?voxel=%d,%d,%d" % voxel, "--screenshot=" + str(shot))
    width, height, channels, rows = read_png(shot)
    assert (width, height) == (WIDTH, HEIGHT)
    # The 3-D view (right of the 330-pixel panel): many pixels drawn, in many colours (the ramp).
    colours, drawn = set(), 0
    for row in rows[::4]:
        for x in range(340, width, 4):
            px = row[x * channels:x * channels + 3]
            if px != b"\xff\xff\xff":
                drawn += 1
                colours.add(bytes(v >> 4 for v in px))
    sampled = (len(rows[::4])) * len(range(340, width, 4))
    assert drawn > 0.05 * sampled
    assert len(colours) > 40
    if SHOT_DIR:
        shutil.copy(shot, os.path.join(SHOT_DIR, "viewer.png"))


@needs_chromium
def test_mug_coloured_by_region_size_shows_the_spread(tmp_path):
    """Fig. 1 of the paper: the mug's valid voxels coloured by s_ricr. From the poses CSV (an
    independent path) the best pose's s_ricr per voxel spreads (p90 at least 3x p10); in the
    screenshot the voxels' colours then span several hues of the ramp, not one shaded colour."""
    mug = os.path.join(SRC, "maps", "025_mug.gmap")
    poses = str(tmp_path / "poses.csv")
    r = run("export", mug, "--poses-csv", poses)
    assert r.returncode == 0, r.stderr
    best = defaultdict(int)
    with open(poses) as f:
        for row in csv.DictReader(f):
            s = sum(int(v) for k, v in row.items() if k.startswith("ricr_"))
            key = (row["i"], row["j"], row["k"])
            best[key] = max(best[key], s)
    values = np.sort(np.array(list(best.values())))
    p10, p90 = values[int(0.1 * (len(values) - 1))], values[int(0.9 * (len(values) - 1))]
    assert p90 >= 3 * p10, (p10, p90)
    out = tmp_path / "page"
    r = run("view", mug, "-o", str(out), "--json")
    assert r.returncode == 0, r.stderr
    shot = tmp_path / "mug_ricr.png"
    chromium(tmp_path, "file://" + str(out / "index.html") + "?color=ricr", "--screenshot=" + str(shot))
    width, height, channels, rows = read_png(shot)
    hues = defaultdict(int)
    saturated = 0
    for row in rows[::2]:
        for x in range(340, width, 2):
            px = row[x * channels:x * channels + 3]
            hi, lo = max(px), min(px)
            if hi < 40 or hi - lo < 0.4 * hi:
                continue  # background, grey, or too dark to have a hue
            saturated += 1
            h, _, _ = colorsys.rgb_to_hsv(px[0] / 255, px[1] / 255, px[2] / 255)
            hues[int(h * 12) % 12] += 1  # 30-degree buckets
    assert saturated > 5000
    populated = [b for b, n in hues.items() if n >= 0.01 * saturated]
    assert len(populated) >= 3, dict(hues)
    if SHOT_DIR:
        shutil.copy(shot, os.path.join(SHOT_DIR, "mug_ricr.png"))


def view_arrays(page_dir):
    """The header and typed arrays of the page's data.js, decoded here (an independent reader)."""
    import base64
    text = open(page_dir / "data.js").read()
    header_at = text.index('{"header": ') + len('{"header": ')
    header, end = json.JSONDecoder().raw_decode(text, header_at)
    data = text[text.index('"data": "', end) + len('"data": "'):]
    blob = base64.b64decode(data[:data.index('"')])
    kinds = {"f32": "<f4", "u32": "<u4", "i32": "<i4", "u8": "u1"}
    arrays = {a["name"]: np.frombuffer(blob, dtype=kinds[a["type"]], count=a["count"] * a["components"],
                                       offset=a["offset"]).reshape(a["count"], a["components"])
              for a in header["arrays"]}
    return header, arrays


@needs_chromium
def test_physics_labels_colour_the_voxels_and_label_the_poses(tmp_path, oracle):
    """`view --physics`: the holding fraction per voxel in data.js equals the one computed here from
    the physics CSV and the poses CSV; the page colours by it (?color=holds) and labels each pose row
    with its verdict."""
    _, rows, _ = oracle
    res, pcsv = str(tmp_path / "r.gphys"), str(tmp_path / "r.csv")
    r = run("physics", MAP, "--object", MESH, "--hand", os.path.join(SRC, "config", "hands", "dlr_hit_ii.yaml"),
            "--poses", "17,835,836,4957", "--robustness", "--robustness-trials", "2", "-o", res, "--csv", pcsv,
            "--json")
    assert r.returncode == 0, r.stderr
    with open(pcsv) as f:
        verdict = {int(x["pose"]): (int(x["pass"]), float(x["robustness"])) for x in csv.DictReader(f)}
    out = tmp_path / "page"
    r = run("view", MAP, "--physics", res, "-o", str(out), "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["physics"] == res
    header, arrays = view_arrays(out)
    assert header["physics"]["checked"] == 4 and header["physics"]["robustness_measured"] == 4
    assert header["physics"]["passed"] == sum(p for p, _ in verdict.values())
    # Expected per voxel: fraction of its checked poses that hold (voxel of a pose from the poses CSV).
    per_voxel = defaultdict(list)
    for pose, (passed, _) in verdict.items():
        row = rows[pose]
        per_voxel[(int(row["i"]), int(row["j"]), int(row["k"]))].append(passed)
    holds, ijk = arrays["voxel_holds"][:, 0], arrays["voxel_ijk"]
    for v in range(len(holds)):
        key = tuple(int(c) for c in ijk[v])
        expected = np.mean(per_voxel[key]) if key in per_voxel else -1.0
        assert holds[v] == pytest.approx(expected), key
    for pose, (passed, robust) in verdict.items():
        assert arrays["pose_holds"][pose, 0] == passed
        assert arrays["pose_robustness"][pose, 0] == pytest.approx(robust, abs=1e-6)
    assert (arrays["pose_holds"][:, 0] == -1).sum() == len(rows) - 4
    dom = page_dom(tmp_path, out, "?pose=835&color=holds")
    assert dom.by_id["status"].get("data-ready") == "1", dom.by_id["status"]
    assert dom.by_id["status"]["data-color"] == "holds"
    labelled = {int(row["data-pose"]): int(row["data-holds"]) for row in dom.rows}
    assert labelled[835] == verdict[835][0]
    assert all(v == -1 for p, v in labelled.items() if p not in verdict)
    # Results of another map are refused, nothing written.
    bad = run("view", os.path.join(SRC, "maps", "box_60mm_coarse.gmap"), "--physics", res, "-o",
              str(tmp_path / "bad"))
    assert bad.returncode == 2 and "physics results of another map" in bad.stderr
    assert not (tmp_path / "bad").exists()
