"""The docs name files and functions that exist: every `path/like/this` in backticks in README.md and docs/*.md
is a file or folder of the repository, every `file.cpp` some file's name (or a stem of one: `solver/scene/scene_keys` for its .hpp/.cpp, also
relative to solver/, sweep/ or analysis/ as docs/solver.md writes them), and every `name()` in backticks is
defined or used somewhere in the code. Placeholders (DIR, OUT, PREFIX, ...), output paths and benchmark names
are not repository paths and are skipped. Run: /usr/bin/python3 tests/python/test_docs_names.py [REPO]"""
import os
import re
import subprocess
import sys

ROOTS = ("", "solver/", "sweep/", "analysis/")
CODE_SUFFIXES = (".cpp", ".hpp", ".inc", ".py", ".yaml", ".txt", ".sh", ".cmake", ".toml", ".cff")
# Tokens that name something made at run time or stand for a user's choice, not a file in the repository.
NOT_A_PATH = re.compile(r"(DIR|OUT|DB|PREFIX|NAME|CASE|X\b|\*|<|^out/|^an/|^a/|^b/|^\./|^BM_|^lib/|^build/|/p$|/2$)")
# A bare file name (`scene_keys.cpp`): some file of the repository has it.
BARE_FILE = re.compile(r"[\w\-]+\.(cpp|hpp|inc|py|sh|cmake)")
PATH = re.compile(r"[\w.\-]+(/[\w.\-]+)+/?")
CALL = re.compile(r"([A-Za-z_][\w:]*)\(\)")


def repo_files(root):
    out = subprocess.run(["git", "ls-files"], cwd=root, capture_output=True, text=True, check=True).stdout
    return out.split()


def path_exists(token, files, file_set):
    stem = token.rstrip("/")
    for prefix in ROOTS:
        p = prefix + stem
        if p in file_set or any(f.startswith(p + "/") or f.startswith(p + ".") for f in files):
            return True
    return False


def problems(root):
    files = repo_files(root)
    file_set = set(files)
    code = "\n".join(open(os.path.join(root, f), errors="ignore").read() for f in files if f.endswith(CODE_SUFFIXES))
    docs = ["README.md"] + sorted(f for f in files if f.startswith("docs/") and f.endswith(".md"))
    bad = []
    for d in docs:
        text = open(os.path.join(root, d)).read()
        for m in re.finditer(r"`([^`\n]+)`", text):
            token = m.group(1).strip()
            line = text.count("\n", 0, m.start()) + 1
            if PATH.fullmatch(token) and not token.startswith(("http", "/")) and not NOT_A_PATH.search(token):
                if not path_exists(token, files, file_set):
                    bad.append(f"{d}:{line}: `{token}` is not a file or folder of the repository")
            if BARE_FILE.fullmatch(token) and not any(os.path.basename(f) == token for f in files):
                bad.append(f"{d}:{line}: `{token}` is no file of the repository")
            call = CALL.fullmatch(token)
            if call:
                name = call.group(1).split("::")[-1]
                if not re.search(r"\b" + re.escape(name) + r"\b", code):
                    bad.append(f"{d}:{line}: `{token}` is not in the code")
    return bad


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
    root = os.path.abspath(root)
    if not os.path.exists(os.path.join(root, ".git")):  # a folder, or a file in a git worktree
        print("not a git checkout: skipped")
        return 77
    bad = problems(root)
    for b in bad:
        print(b)
    print(f"{len(bad)} stale name(s) in the docs")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
