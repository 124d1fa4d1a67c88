#!/usr/bin/env python3
"""Format check (ctest Style.Format): every line of the project's C++ files that changed since the
baseline commit named in .ci/format-baseline is formatted as clang-format (.clang-format) wants it.

Lines untouched since the baseline are not checked, so no file has to be reformatted as a whole;
files created after the baseline (also untracked ones) are checked entirely. The working tree is
compared with the baseline, so uncommitted edits count. The baseline does not move: moving it
forward would exempt the lines changed since, and is a reviewed act like regenerating golden data.

  scripts/check_format.py [ROOT]          check (exit 1 on a misformatted line)
  scripts/check_format.py --fix [ROOT]    reformat those lines in place

Exit 77 (ctest: skipped) when the check cannot run: no git checkout, the baseline commit is not in
the history (a shallow clone: fetch more history), or no clang-format (CLANG_FORMAT=path overrides).
"""
import difflib
import os
import pathlib
import re
import shutil
import subprocess
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import style_options  # noqa: E402

DIRS = ("include", "lib", "apps", "tests", "bench", "python")
EXTS = (".cpp", ".hpp", ".h", ".cc")
SKIP = 77


def git(root, *args):
    return subprocess.run(["git", "-C", str(root), *args], check=True, capture_output=True, text=True).stdout


def baseline(root):
    for raw in (root / ".ci" / "format-baseline").read_text().splitlines():
        line = raw.split("#", 1)[0].strip()
        if line:
            return line
    sys.exit(".ci/format-baseline names no commit")


def changed_lines(root, base):
    """{path: [(first, last), ...] or None (whole file)} of the C++ files changed since `base`."""
    specs = [f"{d}/**/*{e}" for d in DIRS for e in EXTS] + [f"{d}/*{e}" for d in DIRS for e in EXTS]
    pathspec = [f":(glob){s}" for s in specs]
    out = git(root, "diff", "-U0", "--no-color", "--no-ext-diff", "-M", "--diff-filter=AMR", base, "--", *pathspec)
    ranges = {}
    path = None
    for line in out.splitlines():
        if line.startswith("+++ "):
            path = line[6:] if line.startswith("+++ b/") else None
            if path is not None:
                ranges.setdefault(path, [])
        elif line.startswith("@@") and path is not None:
            m = re.match(r"@@ -\S+ \+(\d+)(?:,(\d+))? @@", line)
            first, count = int(m.group(1)), int(m.group(2) or 1)
            if count > 0:
                ranges[path].append((first, first + count - 1))
    for path in git(root, "ls-files", "--others", "--exclude-standard", "--", *pathspec).splitlines():
        ranges[path] = None
    return {p: r for p, r in ranges.items() if r is None or r}


def main(argv):
    code = style_options.early_exit(argv, __doc__, __file__, ("--fix",))
    if code is not None:
        return code
    fix = "--fix" in argv
    args = [a for a in argv if a != "--fix"]
    root = pathlib.Path(args[0] if args else pathlib.Path(__file__).resolve().parent.parent).resolve()
    clang_format = shutil.which(os.environ.get("CLANG_FORMAT") or "clang-format")
    if not clang_format:
        print("format check skipped: no clang-format (install clang-format, or set CLANG_FORMAT)")
        return SKIP
    try:
        git(root, "rev-parse", "--git-dir")
    except (subprocess.CalledProcessError, FileNotFoundError):
        print(f"format check skipped: {root} is not a git checkout")
        return SKIP
    base = baseline(root)
    try:
        git(root, "cat-file", "-e", base + "^{commit}")
    except subprocess.CalledProcessError:
        print(f"format check skipped: the baseline commit {base} (.ci/format-baseline) is not in this "
              "clone's history (shallow clone? git fetch --unshallow)")
        return SKIP
    bad = 0
    files = changed_lines(root, base)
    for path, ranges in sorted(files.items()):
        source = (root / path).read_text(encoding="utf-8")
        cmd = [clang_format, "--style=file", f"--assume-filename={root / path}"]
        if ranges is not None:
            cmd += [f"--lines={a}:{b}" for a, b in ranges]
        formatted = subprocess.run(cmd, input=source, check=True, capture_output=True, text=True).stdout
        if formatted == source:
            continue
        bad += 1
        if fix:
            (root / path).write_text(formatted, encoding="utf-8")
            print(f"reformatted the changed lines of {path}")
            continue
        sys.stdout.writelines(difflib.unified_diff(source.splitlines(True), formatted.splitlines(True),
                                                   f"{path} (as it is)", f"{path} (clang-format)", n=1))
    if fix:
        print(f"format: reformatted the changed lines of {bad} of {len(files)} C++ file(s) since {base[:12]}")
        return 0
    if bad:
        print(f"format check: {bad} file(s) with lines changed since {base[:12]} that clang-format would "
              f"change (above); fix them with scripts/check_format.py --fix")
        return 1
    print(f"format OK: the changed lines of {len(files)} C++ file(s) since {base[:12]} (.ci/format-baseline)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
