# SPDX-License-Identifier: BSD-3-Clause
"""What the command-line tests share: `twc` run with its output shown and its
exit code checked, and the failure every check raises."""
import json
import os
import subprocess
import sys

SKIP = 77


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


class Cli:
    def __init__(self, twc, work):
        self.twc = twc
        self.work = work

    def run(self, *args, expect=0, says=None):
        """Runs `twc args`; fails unless it exits `expect` (and, with `says`,
        standard error holds those words, in any case)."""
        p = subprocess.run([self.twc, *args], capture_output=True, text=True, timeout=600)
        print("$ twc", " ".join(args), f"-> exit {p.returncode}")
        print(p.stdout, end="")
        print(p.stderr, end="", file=sys.stderr)
        check(p.returncode == expect,
              f"'twc {' '.join(args)}' exited {p.returncode}, expected {expect}: {p.stderr.strip()}")
        if says:
            check(says.lower() in p.stderr.lower(), f"expected '{says}' in: {p.stderr.strip()}")
        return p

    def json(self, *args):
        return json.loads(self.run(*args, "--json").stdout)

    def path(self, *names):
        return os.path.join(self.work, *names)
