"""Option handling shared by the style checks (scripts/check_format.py, scripts/check_function_size.py)."""
import pathlib
import sys


def early_exit(argv, doc, script, flags):
    """The exit code when argv asks for --help (the script's docstring, 0) or holds an option other
    than `flags` (a one-line error, 2); None when the check should run."""
    if any(a in ("-h", "--help") for a in argv):
        print(doc.strip())
        return 0
    unknown = [a for a in argv if a.startswith("-") and a not in flags]
    if unknown:
        print(f"{pathlib.Path(script).name}: unknown option {unknown[0]} (see --help)", file=sys.stderr)
        return 2
    return None
