#!/usr/bin/python3
"""README examples generated from the binary, so they cannot go stale.

A block in README.md (or any Markdown file given) of the form

    <!-- example: roa --medium soybean_oil -->
    ```text
    ... the command's output ...
    ```

holds the stdout of `roasweep roa --medium soybean_oil` verbatim. `--update` reruns every
command and rewrites the blocks; `--check` (the ctest test) reruns them and fails on any
difference, except the wall-time lines (a measurement), which only need to be present.

    scripts/readme_examples.py --binary build/release/sweeps/roasweep --update README.md
    scripts/readme_examples.py --binary build/release/sweeps/roasweep --check README.md
"""
import argparse
import re
import shlex
import subprocess
import sys

BLOCK = re.compile(r"(<!-- example: (?P<cmd>.+?) -->\n```text\n)(?P<body>.*?)(```)", re.S)
VOLATILE = re.compile(r"wall time|wall_time_s")


def run(binary, cmd, cwd):
    p = subprocess.run([binary] + shlex.split(cmd), capture_output=True, text=True, cwd=cwd)
    if p.returncode not in (0, 1):
        raise SystemExit(f"example '{cmd}' exited {p.returncode}: {p.stderr.strip()}")
    return p.stdout


def stable(text):
    return ["<wall time>" if VOLATILE.search(l) else l for l in text.splitlines()]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", required=True)
    ap.add_argument("--cwd", default=".", help="directory the commands run in (the source tree)")
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--update", action="store_true")
    mode.add_argument("--check", action="store_true")
    ap.add_argument("files", nargs="+")
    a = ap.parse_args()
    failed = 0
    for path in a.files:
        text = open(path, encoding="utf-8").read()
        found = 0

        def replace(m):
            nonlocal failed, found
            found += 1
            out = run(a.binary, m.group("cmd"), a.cwd)
            if a.check and stable(out) != stable(m.group("body")):
                failed += 1
                print(f"{path}: example '{m.group('cmd')}' is stale; now it prints:\n{out}", file=sys.stderr)
            return m.group(1) + out + m.group(4)

        new = BLOCK.sub(replace, text)
        if a.update and new != text:
            open(path, "w", encoding="utf-8").write(new)
        print(f"{path}: {found} examples {'checked' if a.check else 'updated'}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
