"""What the Python test scripts share: the repository root and an ok/FAIL tally."""
import os

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


class Checks:
    """check(ok, what) prints one line per check; exit_code() is 1 after any failure."""

    def __init__(self):
        self.fails = 0

    def __call__(self, ok, what):
        print(("ok: " if ok else "FAIL: ") + what)
        self.fails += 0 if ok else 1

    def exit_code(self):
        print(f"{self.fails} failure(s)")
        return 1 if self.fails else 0
