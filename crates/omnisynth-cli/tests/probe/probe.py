"""Issue 28's probe, repeated: the reproducers an independent probe of the
CLI, Python and C found, each checked as the issue states it. Run by
run.sh (which builds what it needs); prints one line per check and exits 1
if any fails. Nothing is skipped: a check that cannot run fails.

usage: probe.py --bin OMNISYNTH --libc LIBOMNISYNTH_C.so
"""

import argparse
import ctypes
import math
import os
import shlex
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import textwrap
import time
import traceback

RESULTS = []


def check(name):
    """Record the decorated check's outcome (an exception or a False return fails it)."""

    def run(f):
        try:
            note = f()
            ok = note is not False
            detail = note if isinstance(note, str) else ""
        except Exception as e:  # noqa: BLE001 - every failure is a finding
            ok, detail = False, "".join(traceback.format_exception_only(type(e), e)).strip()
        RESULTS.append((ok, name, detail))
        print(f"{'PASS' if ok else 'FAIL'}  {name}{'  (' + detail + ')' if detail else ''}", flush=True)
        return f

    return run


def sh(cmd, **kw):
    """Run a shell command line; (status, stdout, stderr)."""
    p = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=300, **kw)
    return p.returncode, p.stdout, p.stderr


def one_error_line(err):
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), f"stderr {err!r}"
    return lines[0]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--libc", required=True)
    args = ap.parse_args()
    B = shlex.quote(os.path.abspath(args.bin))
    work = tempfile.mkdtemp(prefix="omnisynth-probe-")
    os.chdir(work)
    small = "--extent 2 --xy-cells 4 --theta-cells 6 --quiet"
    build = f"{B} build {small} --backend cpu"

    import numpy as np
    import omnisynth

    # 1. --out replaces whatever node is at the path.
    @check("1. build --out FIFO is refused and the FIFO kept")
    def _():
        os.mkfifo("f.omt")
        rc, _, err = sh(f"{build} --out f.omt")
        line = one_error_line(err)
        assert rc == 1 and "named pipe" in line, line
        assert stat.S_ISFIFO(os.lstat("f.omt").st_mode)

    @check("1. build --out SYMLINK is refused; link and target kept")
    def _():
        with open("target.omt", "wb") as f:
            f.write(b"keep")
        os.symlink("target.omt", "l.omt")
        rc, _, err = sh(f"{build} --out l.omt")
        assert rc == 1 and "symbolic link" in one_error_line(err), err
        assert os.path.islink("l.omt") and open("target.omt", "rb").read() == b"keep"

    @check("1. build --out mode-444 file is refused and keeps its mode; a 640 file is replaced and keeps 640")
    def _():
        with open("ro.omt", "wb") as f:
            f.write(b"old")
        os.chmod("ro.omt", 0o444)
        rc, _, err = sh(f"{build} --out ro.omt")
        assert rc == 1 and "read-only (mode 0444)" in one_error_line(err), err
        assert stat.S_IMODE(os.stat("ro.omt").st_mode) == 0o444 and open("ro.omt", "rb").read() == b"old"
        with open("rw.omt", "wb") as f:
            f.write(b"old")
        os.chmod("rw.omt", 0o640)
        rc, _, err = sh(f"{build} --out rw.omt")
        assert rc == 0 and err == "", err
        assert stat.S_IMODE(os.stat("rw.omt").st_mode) == 0o640

    @check("1. build --out DEVICE NODE is refused and the node kept")
    def _():
        if os.geteuid() == 0:
            # A copy of /dev/full's node: as root the old build replaced /dev/full itself.
            target = "full.omt"
            subprocess.run(["mknod", target, "c", "1", "7"], check=True)
        else:
            target = "/dev/full"  # without root nothing can replace it: safe to aim at
        rc, _, err = sh(f"{build} --out {target}")
        assert rc == 1 and "character device" in one_error_line(err), err
        assert stat.S_ISCHR(os.lstat(target).st_mode)
        return f"{target}"

    @check("1. build --out DIRECTORY and merge --out FIFO are refused")
    def _():
        os.mkdir("d.omt")
        rc, _, err = sh(f"{build} --out d.omt")
        assert rc == 1 and "directory" in one_error_line(err), err
        os.mkfifo("mf.omt")
        rc, _, err = sh(f"{build} --out m.omt && {B} merge m.omt --out mf.omt")
        assert rc == 1 and "named pipe" in one_error_line(err), err
        assert stat.S_ISFIFO(os.lstat("mf.omt").st_mode)

    # 2. A killed build leaves its full-size temporary file behind.
    @check("2. a SIGKILLed writer's .F.omt.<pid>.0.tmp is removed by the next build")
    def _():
        os.mkdir("stale")
        p = subprocess.Popen(
            ["sh", "-c", "head -c 1000000 /dev/zero > .k.omt.$$.0.tmp && echo ready && exec sleep 60"],
            cwd="stale",
            stdout=subprocess.PIPE,
            text=True,
        )
        assert p.stdout.readline().strip() == "ready"
        p.send_signal(signal.SIGKILL)
        p.wait()
        stale = f"stale/.k.omt.{p.pid}.0.tmp"
        assert os.path.exists(stale)
        rc, _, err = sh(f"{build} --out stale/k.omt")
        assert rc == 0, err
        assert not os.path.exists(stale), "still there"
        assert sorted(os.listdir("stale")) == ["k.omt"], os.listdir("stale")

    # 3. --quiet GPU builds print error: lines.
    @check("3. env -u XDG_RUNTIME_DIR build --quiet (gpu, auto) prints nothing and succeeds")
    def _():
        adapter = omnisynth.gpu_adapter()
        assert adapter is not None, "no GPU adapter: install mesa-vulkan-drivers (lavapipe)"
        for backend in ["gpu", "auto"]:
            rc, out, err = sh(f"env -u XDG_RUNTIME_DIR {B} build {small} --backend {backend} --out q.omt")
            assert rc == 0 and err == "" and out == "", f"{backend}: rc {rc}, stderr {err!r}"
        return adapter

    # 4. Output lost with exit 0.
    @check("4. solve 3 1 0.5 >&- and solve --batch F >&- exit non-zero with one error line")
    def _():
        with open("g.csv", "w") as f:
            f.write("1,2,0.5\n3,1,0.5\n")
        for cmd in [f"{B} solve 3 1 0.5 >&-", f"{B} solve --batch g.csv >&-", f"{B} lookup 1 1 0.5 >&-"]:
            rc, _, err = sh(cmd)
            assert rc == 1 and "standard output is closed" in one_error_line(err), f"{cmd}: {rc} {err!r}"
        rc, _, err = sh(f"{B} solve 3 1 0.5 >/dev/null")
        assert rc == 0 and err == "", err

    @check("4. a closed pipe (| head) stays quiet and non-zero")
    def _():
        with open("many.csv", "w") as f:
            f.write("1,2,0.5\n" * 20000)
        rc, out, err = sh(f"{B} solve --batch many.csv | head -1; exit ${{PIPESTATUS[0]}}")
        assert rc == 1 and err == "" and out.count("\n") == 1, f"{rc} {err!r}"

    # 5. lower_bound answers where cost refuses.
    @check("5. Python: Table.embedded().lower_bound((2e6, 0, 0)) raises as cost does")
    def _():
        t = omnisynth.Table.embedded()
        msgs = []
        for f in [t.cost, t.lower_bound, t.solve]:
            try:
                f((2e6, 0.0, 0.0))
                raise AssertionError(f"{f.__name__} answered")
            except ValueError as e:
                msgs.append(str(e))
        assert len(set(msgs)) == 1, msgs
        return msgs[0]

    lib = ctypes.CDLL(os.path.abspath(args.libc))

    class Pose(ctypes.Structure):
        _fields_ = [("x", ctypes.c_double), ("y", ctypes.c_double), ("theta", ctypes.c_double)]

    lib.omnisynth_table_embedded.restype = ctypes.c_void_p
    lib.omnisynth_last_error.restype = ctypes.c_char_p
    lib.omnisynth_trajectory_family.restype = ctypes.c_char_p
    lib.omnisynth_trajectory_family.argtypes = [ctypes.c_void_p]
    lib.omnisynth_trajectory_free.argtypes = [ctypes.c_void_p]
    lib.omnisynth_solve.argtypes = [Pose, Pose, ctypes.POINTER(ctypes.c_void_p)]
    for name in ["omnisynth_table_cost", "omnisynth_table_lower_bound"]:
        getattr(lib, name).argtypes = [
            ctypes.c_void_p,
            ctypes.POINTER(Pose),
            ctypes.POINTER(Pose),
            ctypes.c_size_t,
            ctypes.POINTER(ctypes.c_double),
        ]

    @check("5. C: omnisynth_table_lower_bound beyond 1e6 fails as omnisynth_table_cost does")
    def _():
        t = lib.omnisynth_table_embedded()
        g = Pose(2e6, 0.0, 0.0)
        out = ctypes.c_double(0.0)
        got = []
        for name in ["omnisynth_table_cost", "omnisynth_table_lower_bound"]:
            rc = getattr(lib, name)(t, None, ctypes.byref(g), 1, ctypes.byref(out))
            got.append((rc, lib.omnisynth_last_error().decode(), math.isnan(out.value)))
        too_far = 3  # OMNISYNTH_ERR_TOO_FAR
        assert got[0] == got[1] and got[0][0] == too_far and got[0][2], got
        return got[1][1]

    @check("5. CLI: lookup 2e6 0 0 --bound refuses")
    def _():
        rc, _, err = sh(f"{B} lookup 2e6 0 0 --bound")
        assert rc == 1 and "exceeds the solver's limit" in one_error_line(err), err

    # 6. One motion, two names.
    @check('6. the identity is "spin" in the CLI (JSON and text), Python and C')
    def _():
        rc, out, err = sh(f"{B} solve 0 0 0 --json")
        assert rc == 0 and '"family":"spin"' in out, out
        rc, out, err = sh(f"{B} solve 0 0 0")
        assert rc == 0 and "family     spin" in out, out
        assert omnisynth.solve((0.0, 0.0, 0.0)).family == "spin"
        traj = ctypes.c_void_p()
        assert lib.omnisynth_solve(Pose(0, 0, 0), Pose(0, 0, 0), ctypes.byref(traj)) == 0
        family = lib.omnisynth_trajectory_family(traj).decode()
        lib.omnisynth_trajectory_free(traj)
        assert family == "spin", family

    # 7. Messages.
    @check("7. lookup 1 1 0.5 --rim-speed 1e-300 prints a short cost")
    def _():
        rc, out, err = sh(f"{B} lookup 1 1 0.5 --wheel-distance 1 --rim-speed 1e-300")
        assert rc == 0, err
        cost = [l for l in out.splitlines() if l.startswith("cost")]
        assert cost and len(cost[0]) < 40 and max(map(len, out.splitlines())) < 120, out
        return cost[0]

    @check("7. errors with 1e300 are short")
    def _():
        worst = 0
        for cmd in [
            f"{B} solve 1 1 0.5 --wheel-distance 1e300 --rim-speed 1e-300",
            f"{B} solve 1e300 0 0",
            f"{B} lookup 1 1 0.5 --wheel-distance -1e300 --rim-speed 1",
            f"{B} build --out x.omt --extent 2 --xy-cells 4 --inner 1e300/4/6",
            f"{B} build --out x.omt --extent -1e300",
        ]:
            rc, _, err = sh(cmd)
            line = one_error_line(err)
            assert rc == 1 and len(line) < 200 and "1e300" in line, f"{cmd}: {len(line)} bytes"
            worst = max(worst, len(line))
        return f"longest {worst} bytes"

    @check("7. a header that does not decode is said in words")
    def _():
        rc, _, err = sh(f"{build} --out h.omt")
        assert rc == 0, err
        with open("h.omt", "rb") as f:
            b = bytearray(f.read())
        hlen = int.from_bytes(b[16:24], "little")
        at = b.index(b"omnisynth", 32, 32 + hlen)
        b[at] = 0xFF
        b[24:32] = xxh64(bytes(b[32 : 32 + hlen])).to_bytes(8, "little")
        with open("utf8.omt", "wb") as f:
            f.write(b)
        rc, _, err = sh(f"{B} info utf8.omt")
        line = one_error_line(err)
        assert rc == 1 and "not valid UTF-8" in line and "{" not in line, line
        return line.split(": ", 2)[-1]

    @check('7. "distance 1000000.0001 exceeds the limit of 1000000" does not read as equal')
    def _():
        rc, _, err = sh(f"{B} solve 1000000.0001 0 0")
        line = one_error_line(err)
        assert "distance 1000000.0001 exceeds the solver's limit of 1000000 " in line, line

    @check("7. Python refuses strings as poses")
    def _():
        for bad in [("1", "2", "3"), ["1", 2.0, 3.0], np.array(["1", "2", "3"])]:
            try:
                omnisynth.solve(bad)
                raise AssertionError(f"{bad!r} accepted")
            except TypeError as e:
                assert "not text" in str(e), e

    @check("1. Python build_table to a FIFO raises TableError and keeps it")
    def _():
        os.mkfifo("py.omt")
        try:
            omnisynth.build_table("py.omt", 2.0, 4, 6, backend="cpu", progress=False)
            raise AssertionError("accepted")
        except omnisynth.TableError as e:
            assert "named pipe" in str(e), e
        assert stat.S_ISFIFO(os.lstat("py.omt").st_mode)

    # 8. Python batches cannot be interrupted.
    @check("8. SIGINT 0.5 s into a long solve_batch raises KeyboardInterrupt within 0.1 s")
    def _():
        script = textwrap.dedent(
            """
            import time, numpy as np, omnisynth
            rng = np.random.default_rng(28)
            def goals(n):
                return np.column_stack([rng.uniform(-20, 20, n), rng.uniform(-20, 20, n), rng.uniform(-3, 3, n)])
            t0 = time.monotonic(); omnisynth.solve_batch(goals(64), times=True)
            n = max(1000, int(6.0 / ((time.monotonic() - t0) / 64)))
            g = goals(n)
            print("ready", flush=True)
            t0 = time.monotonic()
            try:
                omnisynth.solve_batch(g, times=True)
                print("finished", time.monotonic() - t0, flush=True)
            except KeyboardInterrupt:
                print("interrupted", time.monotonic(), flush=True)
            """
        )
        p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            assert p.stdout.readline().strip() == "ready", p.stderr.read()
            time.sleep(0.5)
            sent = time.monotonic()
            p.send_signal(signal.SIGINT)
            out, err = p.communicate(timeout=60)
        finally:
            p.kill()
        words = out.split()
        assert words[:1] == ["interrupted"], f"{out} {err}"
        latency = float(words[1]) - sent
        assert 0 <= latency < 0.1, f"{latency:.3f} s"
        return f"KeyboardInterrupt {latency * 1000:.1f} ms after SIGINT"

    failed = [n for ok, n, _ in RESULTS if not ok]
    if failed:
        print(f"\nprobe: {len(RESULTS) - len(failed)} passed, {len(failed)} failed (scratch kept: {work})")
        return 1
    os.chdir("/")
    shutil.rmtree(work)
    print(f"\nprobe: {len(RESULTS)} passed, 0 failed")
    return 0


def xxh64(data):
    """XXH64 with seed 0 (the table format's checksum), for the probe's own corrupt header."""
    M = (1 << 64) - 1
    P1, P2, P3, P4, P5 = (
        0x9E3779B185EBCA87,
        0xC2B2AE3D27D4EB4F,
        0x165667B19E3779F9,
        0x85EBCA77C2B2AE63,
        0x27D4EB2F165667C5,
    )
    rotl = lambda v, r: ((v << r) | (v >> (64 - r))) & M  # noqa: E731

    def rnd(acc, x):
        return (rotl((acc + x * P2) & M, 31) * P1) & M

    n, i = len(data), 0
    if n >= 32:
        v = [(P1 + P2) & M, P2, 0, (-P1) & M]
        while i + 32 <= n:
            for k in range(4):
                v[k] = rnd(v[k], int.from_bytes(data[i + 8 * k : i + 8 * k + 8], "little"))
            i += 32
        h = (rotl(v[0], 1) + rotl(v[1], 7) + rotl(v[2], 12) + rotl(v[3], 18)) & M
        for k in range(4):
            h = (((h ^ rnd(0, v[k])) * P1) + P4) & M
    else:
        h = P5
    h = (h + n) & M
    while i + 8 <= n:
        h = (rotl(h ^ rnd(0, int.from_bytes(data[i : i + 8], "little")), 27) * P1 + P4) & M
        i += 8
    if i + 4 <= n:
        h = (rotl(h ^ ((int.from_bytes(data[i : i + 4], "little") * P1) & M), 23) * P2 + P3) & M
        i += 4
    while i < n:
        h = (rotl(h ^ ((data[i] * P5) & M), 11) * P1) & M
        i += 1
    h ^= h >> 33
    h = (h * P2) & M
    h ^= h >> 29
    h = (h * P3) & M
    h ^= h >> 32
    return h


if __name__ == "__main__":
    assert xxh64(b"abc") == 0x44BC2CF5AD770999, "xxh64 self-test"
    sys.exit(main())
