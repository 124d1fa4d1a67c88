#!/usr/bin/env python3
"""Commit-message check (run by .ci/run): every commit after the baseline named in
.ci/commit-baseline has a subject of at most 72 characters that says what changed, and, when it
has a body (the why and the figures), a blank line between subject and body.

  scripts/check_commits.py [ROOT]     check (exit 1 naming each offending commit)

Merge commits are not checked. In a shallow clone that lacks the baseline, every commit the clone
has is checked (they all come after it). Exit 2 without a git checkout or a readable baseline.
"""
import pathlib
import subprocess
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import style_options  # noqa: E402

MAX_SUBJECT = 72


def git(root, *args, check=True):
    return subprocess.run(["git", "-C", str(root), *args], check=check, capture_output=True, text=True)


def baseline(root):
    path = root / ".ci" / "commit-baseline"
    try:
        text = path.read_text()
    except OSError as e:
        sys.exit(f"check_commits.py: error: {path}: {e.strerror}")
    for raw in text.splitlines():
        line = raw.split("#", 1)[0].strip()
        if line:
            return line
    sys.exit(f"check_commits.py: error: {path} names no commit")


def problems(message):
    """What is wrong with one commit message (empty when nothing)."""
    lines = message.rstrip("\n").split("\n")
    subject = lines[0]
    out = []
    if not subject.strip():
        out.append("empty subject")
    if len(subject) > MAX_SUBJECT:
        out.append(f"subject of {len(subject)} characters (at most {MAX_SUBJECT})")
    if len(lines) > 1 and lines[1].strip():
        out.append("no blank line between the subject and the body")
    if subject.rstrip().endswith("."):
        out.append("subject ends with a full stop")
    return out


def main(argv):
    code = style_options.early_exit(argv, __doc__, __file__, ())
    if code is not None:
        return code
    root = pathlib.Path(argv[0] if argv else ".").resolve()
    if git(root, "rev-parse", "--git-dir", check=False).returncode != 0:
        print(f"check_commits.py: error: {root} is not a git checkout", file=sys.stderr)
        return 2
    base = baseline(root)
    have_base = git(root, "cat-file", "-e", base + "^{commit}", check=False).returncode == 0
    if not have_base and git(root, "rev-parse", "--is-shallow-repository").stdout.strip() != "true":
        print(f"check_commits.py: error: the baseline {base} is not in the history", file=sys.stderr)
        return 2
    revs = [base + "..HEAD"] if have_base else ["HEAD"]
    log = git(root, "log", "--no-merges", "--format=%H%x00%B%x01", *revs).stdout
    bad = 0
    checked = 0
    for entry in log.split("\x01"):
        entry = entry.strip("\n")
        if not entry:
            continue
        sha, message = entry.split("\x00", 1)
        checked += 1
        for p in problems(message):
            bad += 1
            print(f"{sha[:12]} {message.splitlines()[0][:60]!r}: {p}")
    print(f"check_commits.py: {checked} commit(s) after {base[:12]} checked, {bad} problem(s)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
