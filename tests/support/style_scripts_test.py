#!/usr/bin/env python3
"""ctest Style.ScriptsAnswerHelpAndRefuseUnknownOptions: the style checks print their usage for
--help (exit 0) and refuse an unknown option with a one-line message (exit 2) before doing any work."""
import pathlib
import subprocess
import sys

root = pathlib.Path(sys.argv[1])
failures = []
for script, first_line in (("check_format.py", "Format check (ctest Style.Format)"),
                           ("check_function_size.py", "Function-size check (ctest Style.FunctionSize)"),
                           ("check_commits.py", "Commit-message check (run by .ci/run)")):
    path = root / "scripts" / script
    helped = subprocess.run([sys.executable, str(path), "--help"], capture_output=True, text=True)
    if helped.returncode != 0 or not helped.stdout.startswith(first_line):
        failures.append(f"{script} --help: exit {helped.returncode}, stdout starts {helped.stdout[:60]!r}")
    bad = subprocess.run([sys.executable, str(path), "--bogus", str(root)], capture_output=True, text=True)
    expected = f"{script}: unknown option --bogus (see --help)"
    if bad.returncode != 2 or bad.stderr.strip() != expected or bad.stdout:
        failures.append(f"{script} --bogus: exit {bad.returncode}, stderr {bad.stderr.strip()!r}, stdout {bad.stdout!r}")
for f in failures:
    print(f)
sys.exit(1 if failures else 0)
