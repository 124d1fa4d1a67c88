#!/usr/bin/env python3
"""Function-size check (ctest Style.FunctionSize): no function body in lib/ or apps/ .cpp files is
longer than LIMIT lines, except the functions listed in scripts/function_size_allowlist.txt (debt).

A body's length is (line of its closing brace) - (line of its opening brace), the count clang-tidy's
readability-function-size LineThreshold uses. Lambdas and local classes count towards the function
they are written in. Functions defined inside a class body in a .cpp file are checked too.

The allowlist ratchets: an allowlisted function may not grow beyond its recorded length, and an
entry whose function is gone or back under the limit is an error, so the list only shrinks.

  scripts/check_function_size.py [ROOT]        check (exit 1 on a violation)
  scripts/check_function_size.py --list [ROOT] print every function over the limit
"""
import pathlib
import re
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import style_options  # noqa: E402

LIMIT = 150
DIRS = ("lib", "apps")
ALLOWLIST = "scripts/function_size_allowlist.txt"

KEYWORDS_BEFORE_PAREN = {"if", "for", "while", "switch", "catch", "return", "sizeof", "alignof", "decltype",
                         "noexcept", "alignas", "static_assert", "__attribute__", "requires"}


def strip(text):
    """Blanks comments, string and character literals and preprocessor lines, keeping newlines."""
    out = []
    i, n = 0, len(text)
    line_start = True
    while i < n:
        c = text[i]
        if line_start and c in " \t":
            out.append(c)
            i += 1
            continue
        if line_start and c == "#":  # preprocessor line, with its continuations
            while i < n and text[i] != "\n":
                if text[i] == "\\" and i + 1 < n and text[i + 1] == "\n":
                    out.append(" \n")
                    i += 2
                    continue
                out.append(" ")
                i += 1
            continue
        line_start = False
        if text.startswith("//", i):
            while i < n and text[i] != "\n":
                out.append(" ")
                i += 1
            continue
        if text.startswith("/*", i):
            end = text.find("*/", i + 2)
            end = n if end < 0 else end + 2
            out.append("".join(ch if ch == "\n" else " " for ch in text[i:end]))
            i = end
            continue
        m = re.match(r'R"([^(\s]*)\(', text[i:i + 20]) if c == "R" and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")) else None
        if m:
            close = ")" + m.group(1) + '"'
            end = text.find(close, i + len(m.group(0)))
            end = n if end < 0 else end + len(close)
            out.append('""' + "".join(ch if ch == "\n" else " " for ch in text[i + 2:end]))
            i = end
            continue
        if c in "\"'":
            if c == "'" and i > 0 and text[i - 1].isalnum():  # digit separator 1'000
                out.append(" ")
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + " " * (j - i - 1) + c)
            i = j + 1
            continue
        if c == "\n":
            line_start = True
        out.append(c)
        i += 1
    return "".join(out)


def matching_paren_start(header, close):
    """Index of the '(' matching the ')' at `close`."""
    depth = 0
    for k in range(close, -1, -1):
        if header[k] == ")":
            depth += 1
        elif header[k] == "(":
            depth -= 1
            if depth == 0:
                return k
    return -1


NAME_BEFORE = re.compile(r"((?:[A-Za-z_]\w*\s*(?:<[^(){};]*>)?\s*::\s*)*~?(?:operator\s*[^\s(]+|operator\s*\(\s*\)|[A-Za-z_]\w*))\s*$")
TRAILER = re.compile(r"^\s*(?:const|noexcept(?:\s*\([^)]*\))?|override|final|mutable|&&?|->\s*[^{};=]+|\s)*$")


def function_name(header):
    """The function whose body opens after `header` (text since the last ; { or }), or None when the
    brace opens something else (namespace, class, enum, initializer, ...)."""
    h = " ".join(header.split())
    if not h or re.match(r"^(namespace|extern\s+\"|enum|class|struct|union)\b", h.replace("template", "", 1).strip()):
        if "(" not in h or re.match(r"^(namespace|extern|enum)\b", h):
            return None
    if re.search(r"(^|[^=!<>])=\s*$", h) or h.endswith(",") or h.endswith("return"):
        return None  # initializer
    # Constructor initializer list: `X::X(args) : a_(x), b_(y)` -> the ')' before the ':'.
    close = h.rfind(")")
    if close < 0:
        return None
    trailer = h[close + 1:]
    if not TRAILER.match(trailer):
        return None
    while True:
        open_ = matching_paren_start(h, close)
        if open_ < 0:
            return None
        before = h[:open_]
        m = NAME_BEFORE.search(before)
        if m and m.group(1).split("::")[-1].strip() not in KEYWORDS_BEFORE_PAREN:
            rest = before[:m.start()].rstrip()
            if rest.endswith(":") and not rest.endswith("::") and rest.rstrip(":").rstrip().endswith(")"):
                # a member initializer: walk back to the constructor's parameter list
                close = rest.rstrip(":").rstrip().rfind(")")
                continue
            if rest.endswith(",") and ":" in rest:
                cut = rest.rfind(")")
                if cut >= 0:
                    close = cut
                    # skip further initializers until the one preceded by ':'
                    continue
            if re.search(r"\b(if|for|while|switch)\s*$", rest):
                return None
            name = re.sub(r"\s+", "", m.group(1))
            return name
        if before.rstrip().endswith("]"):  # lambda at namespace scope: `auto f = [..](..) {`
            m = re.search(r"([A-Za-z_]\w*)\s*=\s*\[[^\]]*\]\s*$", before)
            return m.group(1) if m else "<lambda>"
        return None


INIT_BRACE = re.compile(r"\)\s*:\s*[^{};]*[\w>]\s*$")  # `X::X(a) : b_` before `{a}`: a member's braced initializer


def functions(text):
    """Yields (name, first line, body lines) of every function body outside other function bodies."""
    s = strip(text)
    line_of = []
    line = 1
    for ch in s:
        line_of.append(line)
        if ch == "\n":
            line += 1
    stack = []  # per open brace: ("fn", name, pos), ("in", ...) inside a body, ("init", ...), ("scope", ...)
    header_start = 0
    for k, ch in enumerate(s):
        if ch == "{":
            outer = stack[-1][0] if stack else "scope"
            if outer in ("fn", "in"):
                stack.append(("in", None, k))
            elif outer == "init" or INIT_BRACE.search(" ".join(s[header_start:k].split())):
                stack.append(("init", None, k))
                continue  # the constructor's header goes on after the initializer
            else:
                name = function_name(s[header_start:k])
                stack.append(("fn" if name else "scope", name, k))
            header_start = k + 1
        elif ch == "}":
            if not stack:
                header_start = k + 1
                continue
            kind, name, start = stack.pop()
            if kind == "init":
                continue
            if kind == "fn":
                yield name, line_of[start], line_of[k] - line_of[start]
            header_start = k + 1
        elif ch == ";" and (not stack or stack[-1][0] == "scope"):
            header_start = k + 1


def scan(root):
    found = []
    for d in DIRS:
        for path in sorted((root / d).rglob("*.cpp")):
            rel = path.relative_to(root).as_posix()
            for name, first, lines in functions(path.read_text(encoding="utf-8", errors="replace")):
                found.append((rel, name, first, lines))
    return found


def read_allowlist(root):
    entries = {}
    for n, raw in enumerate((root / ALLOWLIST).read_text().splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        parts = line.split()
        if len(parts) != 3 or not parts[2].isdigit():
            sys.exit(f"{ALLOWLIST}:{n}: expected 'path function lines', got '{raw}'")
        entries[(parts[0], parts[1])] = int(parts[2])
    return entries


def main(argv):
    code = style_options.early_exit(argv, __doc__, __file__, ("--list",))
    if code is not None:
        return code
    args = [a for a in argv if a != "--list"]
    root = pathlib.Path(args[0] if args else pathlib.Path(__file__).resolve().parent.parent)
    found = scan(root)
    longest = {}
    for rel, name, first, lines in found:
        key = (rel, name)
        if key not in longest or lines > longest[key][1]:
            longest[key] = (first, lines)
    if "--list" in argv:
        for (rel, name), (first, lines) in sorted(longest.items(), key=lambda kv: -kv[1][1]):
            if lines > LIMIT:
                print(f"{rel} {name} {lines}  # line {first}")
        return 0
    allow = read_allowlist(root)
    errors = []
    for (rel, name), (first, lines) in sorted(longest.items()):
        if lines <= LIMIT:
            continue
        cap = allow.get((rel, name))
        if cap is None:
            errors.append(f"{rel}:{first}: {name} has a {lines}-line body, over the limit of {LIMIT} lines: "
                          f"split it (the allowlist {ALLOWLIST} is for today's debt only)")
        elif lines > cap:
            errors.append(f"{rel}:{first}: {name} grew to {lines} lines, over its allowlisted {cap} "
                          f"({ALLOWLIST}): allowlisted functions may shrink, not grow")
    for (rel, name), cap in sorted(allow.items()):
        now = longest.get((rel, name))
        if now is None:
            errors.append(f"{ALLOWLIST}: {rel} {name} is not found any more: remove the entry")
        elif now[1] <= LIMIT:
            errors.append(f"{ALLOWLIST}: {rel} {name} is down to {now[1]} lines, within the limit: remove the entry")
        elif now[1] < cap:
            errors.append(f"{ALLOWLIST}: {rel} {name} is down to {now[1]} lines: lower its entry from {cap}")
    for e in errors:
        print(e)
    checked = len(found)
    if errors:
        print(f"function size: {len(errors)} problem(s) in {checked} functions")
        return 1
    print(f"function size OK: {checked} functions in {', '.join(DIRS)}; "
          f"{len(allow)} allowlisted over {LIMIT} lines")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
