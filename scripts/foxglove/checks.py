"""What the Foxglove checkers share: each check prints ok/FAIL with what it checked; `finish`
exits 1 when one failed."""
import sys

FAILURES = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        FAILURES.append(what)


def finish():
    if FAILURES:
        print(f"{len(FAILURES)} check(s) failed")
        sys.exit(1)
    print("all checks passed")
