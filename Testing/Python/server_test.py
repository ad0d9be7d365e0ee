#!/usr/bin/python3
"""Client-server test: the plugin in a `pvserver` of 2 MPI ranks, driven by a
pvpython client (server_client_script.py) through Connect().

    /usr/bin/python3 server_test.py --mpirun mpirun --pvserver pvserver --pvpython pvpython
        --plugin TWCPlugin.so --twc bin/twc --examples Data --work WORKDIR [--deadline 240]

The wave example (2562 points, 120 steps) is encoded with --pieces 4 (and a
fine copy, --max-error 1e-6, with the same 4 pieces). The server is started as
`mpirun -np 2 pvserver --server-port=0 --force-offscreen-rendering`: port 0
lets the system choose a free port, which the server prints ("Accepting
connection(s): HOST:PORT") and the client is given. Connecting a plain socket
to probe the port is avoided: the server takes it for a client and logs a
failed handshake. The server is always stopped (try/finally, SIGTERM and
SIGINT turned into an exit that runs it, and `timeout` around mpirun in case
this driver is killed outright), and the test checks that none of its
processes remain.

Checks: 2 ranks that both hold points; the reader's 120 steps and 4 pieces;
at 3 steps every cell once and the points between the input's 2562 and the 4
pieces' stored points; Temporal Error of pairings distributed alike (the same
file twice: 0; forward -> inverse against the reader: float32 rounding, KG
below 1e-4 % and no point off by 1e-6; against the fine copy: twc compare's
KG within 2 %, the cut's points counting twice);
the writer's file (format 4.0, one piece per rank, 2 bpvf within 1 %) read
back on the server against the data it was written from: the writer's KG
error; `twc compare` of it against the original; Temporal Error against the
original .pvd, which the server reads on rank 0 alone, fails in words on both
ranks and leaves the session working; no other error messages.
"""
import argparse
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

SERVER_NAMES = ("pvserver", "mpirun", "orterun", "prterun", "orted", "timeout")


def process_name(pid):
    try:
        with open("/proc/%d/comm" % pid) as f:
            return f.read().strip()
    except OSError:
        return None


def descendants(root):
    """Every process below root (by parent pid, from /proc)."""
    children = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open("/proc/%s/stat" % entry) as f:
                    stat = f.read()
            except OSError:
                continue
            parent = int(stat[stat.rindex(")") + 2:].split()[1])
            children.setdefault(parent, []).append(int(entry))
    found, todo = [], [root]
    while todo:
        for child in children.get(todo.pop(), []):
            found.append(child)
            todo.append(child)
    return found


class Server:
    """mpirun -np 2 pvserver, its output in a file, stopped for sure."""

    def __init__(self, command, log_path):
        self.log_path = log_path
        self.log = open(log_path, "w")
        # Its own session, so that a signal to the test's group does not
        # reach it before stop() runs; stop() ends it by pid.
        self.process = subprocess.Popen(command, stdout=self.log, stderr=subprocess.STDOUT,
                                        stdin=subprocess.DEVNULL, start_new_session=True)
        self.pids = set()  # the processes below it, seen while it ran

    def output(self):
        with open(self.log_path, errors="replace") as f:
            return f.read()

    def remember(self):
        self.pids.update(descendants(self.process.pid))

    def wait_listening(self, seconds):
        """The port the server accepts connections on, or None."""
        end = time.time() + seconds
        while time.time() < end:
            self.remember()
            found = re.search(r"Accepting connection\(s\): \S+:(\d+)", self.output())
            if found:
                return int(found.group(1))
            if self.process.poll() is not None:
                return None
            time.sleep(0.2)
        return None

    def alive(self):
        return sorted(p for p in self.pids | {self.process.pid}
                      if process_name(p) in SERVER_NAMES)

    def stop(self, grace=15):
        """Lets it exit (it does when the client disconnects), else SIGTERM
        (mpirun passes it to the ranks), else SIGKILL each process by pid.
        Returns the processes still there at the end (none, normally)."""
        if self.process.poll() is None:
            self.remember()
        try:
            self.process.wait(grace)
        except subprocess.TimeoutExpired:
            self.remember()
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(grace)
            except subprocess.TimeoutExpired:
                pass
        end = time.time() + grace
        while self.alive() and time.time() < end:
            time.sleep(0.2)  # the ranks end shortly after mpirun
        for pid in self.alive():
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass
        if self.process.poll() is None:
            self.process.wait(5)
        end = time.time() + 5
        while self.alive() and time.time() < end:
            time.sleep(0.1)
        self.log.close()
        return self.alive()


def exit_on_signal(signum, frame):
    raise SystemExit("server_test.py: signal %d, stopping the server" % signum)


def twc_json(twc, *arguments):
    run = subprocess.run([twc, *arguments, "--json"], capture_output=True, text=True)
    return run.returncode, (json.loads(run.stdout) if run.returncode == 0 else None), run.stderr.strip()


def error_lines(text):
    """VTK's error lines, without their colour codes."""
    return [re.sub(r"\x1b\[[0-9;]*m", "", l).strip() for l in text.splitlines() if " ERR| " in l]


def main():
    parser = argparse.ArgumentParser()
    for option in ("--mpirun", "--pvserver", "--pvpython", "--plugin", "--twc", "--examples", "--work"):
        parser.add_argument(option, required=True)
    parser.add_argument("--deadline", type=int, default=240,
                        help="seconds the server may live at most (below ctest's TIMEOUT)")
    args = parser.parse_args()
    for signum in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
        signal.signal(signum, exit_on_signal)
    started = time.time()
    os.makedirs(args.work, exist_ok=True)
    pvd = os.path.abspath(os.path.join(args.examples, "wave.pvd"))
    pieced = os.path.join(os.path.abspath(args.work), "wave_pieces4.twc")
    fine = os.path.join(os.path.abspath(args.work), "wave_pieces4_fine.twc")
    saved = os.path.join(os.path.abspath(args.work), "wave_saved_by_server.twc")
    for stale in (pieced, fine, saved):
        if os.path.exists(stale):
            os.remove(stale)

    encoded = subprocess.run([args.twc, "encode", pvd, "-o", pieced, "--rate", "2", "--pieces", "4"],
                             check=True, capture_output=True, text=True).stdout
    stored = int(encoded.split("pieces    4, each coded on its own: ")[1].split()[0])
    subprocess.run([args.twc, "encode", pvd, "-o", fine, "--max-error", "1e-6", "--pieces", "4"],
                   check=True, capture_output=True, text=True)
    pieced_info = subprocess.run([args.twc, "info", pieced], check=True, capture_output=True,
                                 text=True).stdout
    _, pieced_stats, _ = twc_json(args.twc, "compare", pvd, pieced)
    _, fine_stats, _ = twc_json(args.twc, "compare", pvd, fine)

    failures = []

    def check(condition, message):
        print(("ok      " if condition else "FAILED  ") + message, flush=True)
        if not condition:
            failures.append(message)

    def note(message):
        print("note    " + message, flush=True)

    check("(format 4.0)" in pieced_info, "twc info: the encoded file is one of pieces (format 4.0)")
    note("twc compare wave.pvd %s: KG %.6f %%, %d points; %d points stored in the 4 pieces; "
         "the fine copy: KG %.2e %%, max error %.2e"
         % (os.path.basename(pieced), pieced_stats["kg_error_percent"], pieced_stats["points"], stored,
            fine_stats["kg_error_percent"], fine_stats["max_error"]))

    timeout = shutil.which("timeout")
    command = ([timeout, "-k", "10", str(args.deadline)] if timeout else []) + [
        args.mpirun, "--allow-run-as-root", "--oversubscribe", "-np", "2", args.pvserver,
        "--server-port=0", "--force-offscreen-rendering"]
    server_log = os.path.join(args.work, "server_output.txt")
    client_log = os.path.join(args.work, "client_output.txt")
    client_output, client_code, result, leftover = "", None, None, None
    server = Server(command, server_log)
    try:
        port = server.wait_listening(60)
        check(port is not None, "pvserver on 2 ranks listens (port %s, %.1f s after the start)"
              % (port, time.time() - started))
        if port is not None:
            script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "server_client_script.py")
            client = [args.pvpython, "--force-offscreen-rendering", script, "--port", str(port),
                      "--plugin", os.path.abspath(args.plugin), "--pieced", pieced, "--fine", fine,
                      "--original", pvd, "--saved", saved]
            client_start = time.time()
            try:
                run = subprocess.run(client, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     text=True, timeout=max(30, args.deadline - 30))
                client_output, client_code = run.stdout, run.returncode
            except subprocess.TimeoutExpired as e:
                client_output = e.stdout.decode(errors="replace") if isinstance(e.stdout, bytes) else (e.stdout or "")
                client_code = "timeout"
            note("client ran %.1f s" % (time.time() - client_start))
            with open(client_log, "w") as f:
                f.write(client_output)
            lines = [l for l in client_output.splitlines() if l.startswith("RESULT ")]
            if len(lines) == 1:
                result = json.loads(lines[0][len("RESULT "):])
            check(client_code == 0 and result is not None,
                  "the client ran (exit code %s, %d result lines)" % (client_code, len(lines)))
    finally:
        leftover = server.stop()
    server_output = server.output()
    check(not leftover, "the server stopped, none of its processes left"
          + ("" if not leftover else ": %s" % leftover))
    if result is None:
        print("--- client output (%s)\n%s\n--- server output (%s)\n%s"
              % (client_log, client_output[-20000:], server_log, server_output[-20000:]))
        print("FAILED: no result from the client")
        return 1
    printable = {k: v for k, v in result.items() if k != "steps"}
    print("RESULT", json.dumps(printable))
    for step in result["steps"]:
        print("step", json.dumps(step))

    # The session: 2 ranks, the plugin's proxies on the server.
    check(result["connected"] and result["data_partitions"] == 2,
          "Connect(): the server has %d data partitions (ranks)" % result["data_partitions"])
    check(len(result["proxies"]) == 4, "LoadPlugin(remote=True): %s" % ", ".join(result["proxies"]))
    check(result["reader"] == "TWCReader" and result["time_steps"] == 120,
          "OpenDataFile on the server: %s, %d time steps" % (result["reader"], result["time_steps"]))
    check(result["file_pieces"] == 4, "Pieces In File: %s" % result["file_pieces"])

    # Three time steps: every cell once, the points of both ranks' shares.
    for step in result["steps"]:
        check(step["cells"] == 5120 and 2562 < step["points"] < stored
              and step["process_id_range"] == [0, 1],
              "step %d (t = %g): %d cells, %d points over the ranks (between 2562 and %d), "
              "process ids %s" % (step["index"], step["time"], step["cells"], step["points"], stored,
                                  step["process_id_range"]))
    bounds = [tuple(round(b, 9) for b in step["bounds"]) for step in result["steps"]]
    check(len(set(bounds)) == len(bounds), "the 3 steps have different bounds (the data moves)")

    # Temporal Error on distributed data, inputs distributed alike.
    def kg(name):
        return result[name]["fetched"]

    def consistent(name):  # the global value on every rank
        r = result[name]["range_over_ranks"]
        return r is not None and kg(name) is not None and abs(r[0] - r[1]) <= 1e-12 * max(1, abs(r[1]))

    check(kg("kg_same_file_twice") == 0 and consistent("kg_same_file_twice"),
          "Temporal Error of the file against itself opened twice: KG %s %%" % kg("kg_same_file_twice"))
    # The lifting steps are exact in real numbers, but the points are float32:
    # the inverse's output is rounded to float32 (a serial run gives the same
    # size, KG 7.3e-6 % and 4.8e-7 on this file), so not 0 within 1e-9.
    value, largest = kg("kg_forward_inverse"), result["kg_forward_inverse"]["max_error"]
    check(value is not None and value < 1e-4 and largest < 1e-6 and consistent("kg_forward_inverse"),
          "forward -> inverse Temporal Wavelet Transform against the reader: KG %s %% (< 1e-4), "
          "max error %s (< 1e-6: a few float32 ulps of coordinates below 2)" % (value, largest))
    value = kg("kg_against_fine")
    ratio = value / pieced_stats["kg_error_percent"] if value is not None else float("nan")
    check(value is not None and consistent("kg_against_fine") and abs(ratio - 1) < 0.02,
          "against the fine copy of the same pieces: KG %s %%, %.4f times twc compare's %.6f %% "
          "(within 2 %%: the %d points of the shares, the cut's counted twice, against twc "
          "compare's 2562)" % (value, ratio, pieced_stats["kg_error_percent"], result["steps"][0]["points"]))

    # The original as the reference cannot be paired on 2 ranks (all its
    # points on rank 0, the .twc's on both): an error in words, no KGError.
    note("the original .pvd on the server: %d points, process ids %s"
         % (result["original_points"], result["original_process_id_range"]))
    before, _, rest = client_output.partition("PHASE mismatched-reference")
    inside, _, after = rest.partition("PHASE end")
    said = [re.sub(r"\x1b\[[0-9;]*m", "", l).strip() for l in inside.splitlines()
            if "Cannot compare the sequences" in l]
    check(kg("kg_against_original") is None and result["original_process_id_range"] == [0, 0]
          and any("different numbers of points" in l for l in said),
          "Temporal Error against the original .pvd (on rank 0 only): no KGError, the client is "
          "told: %s" % (said[0] if said else "nothing"))
    server_errors = error_lines(server_output)
    for rank, words in ((0, "different numbers of points or time steps (2562 and "),
                        (1, "has no points")):
        line = [l for l in server_errors if "pvserver.%d" % rank in l and "Cannot compare" in l]
        check(len(line) == 1 and words in line[0],
              "rank %d says: %s" % (rank, line[0].split("ERR| ")[1] if line else "nothing"))
    check(result["points_after_failure"] == result["steps"][-1]["points"],
          "the session still answers after that error (%d points)" % result["points_after_failure"])
    note("twc compare's KG against the original (%.6f %%) is not measured on the server: "
         "Temporal Error pairs the points each rank holds, and the server's PVD reader holds "
         "them all on rank 0; the fine copy, distributed as the pieced file, stands in for it"
         % pieced_stats["kg_error_percent"])

    # The writer on both ranks: one file.
    writer = result["writer"]
    note("the writer on the server (CreateWriter, UpdatePipeline): %.2f s, %s" % (result["write_seconds"], json.dumps(writer)))
    check(os.path.isfile(saved), "the saved file exists (%d bytes)"
          % (os.path.getsize(saved) if os.path.isfile(saved) else 0))
    if os.path.isfile(saved):
        saved_info = subprocess.run([args.twc, "info", saved], capture_output=True, text=True).stdout
        check("(format 4.0)" in saved_info and writer["WrittenPieces"] == 2
              and result["saved_file_pieces"] == 2 and writer["FileBytes"] == os.path.getsize(saved),
              "one file of one piece per rank (format 4.0, %s pieces, %d bytes)"
              % (writer["WrittenPieces"], writer["FileBytes"]))
        check(abs(writer["BitsPerVertexPerFrame"] / 2 - 1) < 0.01,
              "rate %.4f bpvf within 1 %% of 2" % writer["BitsPerVertexPerFrame"])
        check(result["saved_time_steps"] == 120 and result["saved_process_id_range"] == [0, 1]
              and result["saved_points"] == result["steps"][0]["points"],
              "read back on the server: 120 steps, %d points on ranks %s"
              % (result["saved_points"], result["saved_process_id_range"]))
        back = kg("kg_saved_against_reader")
        check(back is not None and abs(back / writer["WrittenKGError"] - 1) < 1e-6,
              "Temporal Error of the saved file against the data it was written from: KG %s %% = "
              "the writer's %s %%" % (back, writer["WrittenKGError"]))
        code, stats, words = twc_json(args.twc, "compare", pvd, saved)
        if code == 0:
            check(stats["points"] == 2562, "twc compare wave.pvd SAVED: %d points, KG %.6f %%"
                  % (stats["points"], stats["kg_error_percent"]))
        else:
            # The reader's shares carry no global ids, so the writer stores
            # its 2 pieces one after the other (it warns so): the points on the
            # cut come twice and the file does not merge into the 2562.
            warned = "the points carry no global ids" in client_output + server_output
            expected = "different numbers of points (2562 and %d)" % result["steps"][0]["points"]
            check(warned and expected in words,
                  "twc compare wave.pvd SAVED refuses it in words (%s); the writer warned that "
                  "the points carry no global ids: %s" % (words, warned))

    # No other error message, on the client or on either rank.
    others = error_lines(before + after)
    check(not others, "no other error on the client" + ("" if not others else ": " + others[0]))
    # (the 2 expected ones, one a rank, each followed by the executive's line)
    failed = [l for l in server_errors if "Algorithm vtkTemporalErrorFilter" in l]
    others = [l for l in server_errors
              if "Cannot compare the sequences" not in l and "Algorithm vtkTemporalErrorFilter" not in l]
    check(not others and len(failed) <= 2,
          "no other error on the server" + ("" if not others else ": " + others[0]))
    note("the whole test: %.1f s" % (time.time() - started))
    if failures:
        print("%d check(s) failed; logs: %s, %s" % (len(failures), client_log, server_log))
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
