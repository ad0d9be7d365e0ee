# SPDX-License-Identifier: BSD-3-Clause
"""What the command-line tests share: `twc` run with its output shown and its
exit code checked, and the failure every check raises."""
import argparse
import json
import os
import shutil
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


def main(cases, shared=True, fresh=False):
    """Runs the case named on the command line: `CASE --twc PATH --examples DIR
    [--shared DIR] --work DIR`. Returns 0, 1 (with the failure on standard
    error) or SKIP. With `fresh`, the case's work folder starts empty."""
    p = argparse.ArgumentParser()
    p.add_argument("case", choices=sorted(cases))
    p.add_argument("--twc", required=True)
    p.add_argument("--examples", required=True)
    if shared:
        p.add_argument("--shared", required=True)
    p.add_argument("--work", required=True)
    a = p.parse_args()
    a.work = os.path.join(os.path.abspath(a.work), a.case)
    if fresh:
        shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work, exist_ok=True)
    try:
        return cases[a.case](Cli(os.path.abspath(a.twc), a.work), a)
    except Failure as e:
        print(f"FAIL: {e}", file=sys.stderr)
        return 1
