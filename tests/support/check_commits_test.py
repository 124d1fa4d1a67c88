#!/usr/bin/env python3
"""ctest Style.CommitCheckJudgesMessages: scripts/check_commits.py refuses the messages it must
(long subjects, no blank line before the body, a full stop, an empty subject) and passes good ones;
in a throw-away repository it names the offending commit after the baseline and exits 1."""
import os
import pathlib
import subprocess
import sys
import tempfile

root = pathlib.Path(sys.argv[1])
sys.path.insert(0, str(root / "scripts"))
import check_commits  # noqa: E402

failures = []
cases = [
    ("generate/reach: drop cells that meet no workspace voxel\n\nWhy, and the figures.\n", []),
    ("docs: one line\n", []),
    ("x" * 72 + "\n", []),
    ("x" * 73 + "\n", ["subject of 73 characters (at most 72)"]),
    ("subject\nbody without a blank line\n", ["no blank line between the subject and the body"]),
    ("Fix the thing.\n", ["subject ends with a full stop"]),
    ("\n\nbody\n", ["empty subject"]),
]
for message, expected in cases:
    got = check_commits.problems(message)
    if got != expected:
        failures.append(f"{message[:40]!r}: {got} != {expected}")

with tempfile.TemporaryDirectory() as d:
    env = dict(os.environ, GIT_AUTHOR_NAME="t", GIT_AUTHOR_EMAIL="t@t", GIT_COMMITTER_NAME="t",
               GIT_COMMITTER_EMAIL="t@t")

    def git(*args):
        return subprocess.run(["git", "-C", d, *args], check=True, capture_output=True, text=True, env=env).stdout

    git("init", "-q")
    git("commit", "-q", "--allow-empty", "-m", "A paragraph subject before the baseline, " * 4)
    base = git("rev-parse", "HEAD").strip()
    (pathlib.Path(d) / ".ci").mkdir()
    (pathlib.Path(d) / ".ci" / "commit-baseline").write_text(f"# baseline\n{base}\n")
    git("commit", "-q", "--allow-empty", "-m", "core: a good subject\n\nThe body.")
    run = subprocess.run([sys.executable, str(root / "scripts" / "check_commits.py"), d], capture_output=True, text=True)
    if run.returncode != 0 or "1 commit(s)" not in run.stdout:
        failures.append(f"good history: exit {run.returncode}, {run.stdout!r}")
    git("commit", "-q", "--allow-empty", "-m", "y" * 80)
    bad = git("rev-parse", "HEAD").strip()
    run = subprocess.run([sys.executable, str(root / "scripts" / "check_commits.py"), d], capture_output=True, text=True)
    if run.returncode != 1 or bad[:12] not in run.stdout or "80 characters" not in run.stdout:
        failures.append(f"bad history: exit {run.returncode}, {run.stdout!r}")

for f in failures:
    print(f)
sys.exit(1 if failures else 0)
