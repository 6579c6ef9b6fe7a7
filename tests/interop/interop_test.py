#!/usr/bin/env python3
"""A third-party DDS client against a real `ctab serve`, answer by answer.

Starts `ctab serve --table TABLE` on configs/dds-loopback.xml (loopback
only) on a domain whose discovery ports are free, runs CLIENT (cyclone_client
or fastdds_client, built from a copy of schemas/ctab_dds.idl; its DDS
configuration from CYCLONEDDS_URI or FASTRTPS_DEFAULT_PROFILES_FILE) with N
seeded queries, and compares every reply with `ctab query` on the same table:

  free -> status 0, pairs 0      collision a-b ... -> status 1, the pairs' bits
  outside ... -> status -1       invalid (NaN) -> status -2

Every reply must name the table that answered (version 0: a --table file,
hash: its content hash). With --status the client also reads
ctab/server_status, which must show this server's table and its layout
(robot names, workspaces, pairs as `ctab info` prints them) and count exactly
the queries sent, and the replies with a negative status.

Exit 0 on agreement, 1 with the first differences otherwise.
"""
import argparse
import fcntl
import math
import os
import random
import re
import signal
import socket
import subprocess
import sys
import tempfile

STATUS = {"free": 0, "collision": 1, "outside": -1, "invalid": -2}


def table_info(ctab, table):
    """cell, robot names and workspaces, pair names in table order, content hash."""
    text = subprocess.run([ctab, "info", table], check=True, capture_output=True, text=True,
                          timeout=60).stdout
    cell = re.search(r"^cell:\s+(\S+)$", text, re.M).group(1)
    content_hash = int(re.search(r"^content hash:\s+([0-9a-f]{16})$", text, re.M).group(1), 16)
    num = r"(-?[0-9.e+-]+)"
    robots = [(m.group(1), [float(m.group(k)) for k in range(2, 8)]) for m in re.finditer(
        r"^\s+\d+ (\S+)\s+workspace x \[" + num + ", " + num + r"\] y \[" + num + ", " + num +
        r"\] z \[" + num + ", " + num + r"\]", text, re.M)]
    pairs = re.findall(r"^\s+pair \d+: (\S+)\s", text, re.M)
    if not robots or not pairs:
        sys.exit(f"cannot read robots and pairs from `ctab info {table}`:\n{text}")
    return cell, robots, pairs, content_hash


def make_queries(robots, count, seed):
    """count query lines: mostly inside every workspace, some robot outside, a few NaN."""
    rng = random.Random(seed)
    lines = []
    for i in range(count):
        values = []
        for _, ws in robots:
            for axis in range(3):
                lo, hi = ws[2 * axis], ws[2 * axis + 1]
                values.append(lo + (hi - lo) * rng.uniform(0.001, 0.999))
        kind = i % 20
        if kind == 7:  # one coordinate of one robot well outside its box
            r, axis = rng.randrange(len(robots)), rng.randrange(3)
            lo, hi = robots[r][1][2 * axis], robots[r][1][2 * axis + 1]
            values[3 * r + axis] = hi + 0.05 if rng.random() < 0.5 else lo - 0.05
        elif kind == 13 and i % 100 == 13:
            values[rng.randrange(len(values))] = math.nan
        lines.append(" ".join(repr(v) for v in values))
    return lines


def expected_answers(ctab, table, queries_path, pairs):
    """`ctab query`'s answers as (status, pairs mask)."""
    out = subprocess.run([ctab, "query", table, "--input", queries_path], check=True,
                         capture_output=True, text=True, timeout=120).stdout.splitlines()
    answers = []
    for line in out:
        words = line.split()
        status = STATUS[words[0]]
        mask = 0
        if status == 1:
            for name in words[1:]:
                mask |= 1 << pairs.index(name)
        answers.append((status, mask))
    return answers


def free_domain(first, last):
    """(domain id, lock) for a domain in [first, last] that no other interop
    run holds (an exclusive lock on a file named after it, kept open for the
    whole run) and whose discovery and data ports of participant indices 0..3
    nobody holds on 127.0.0.1 (no other server, whatever its tag); the search
    starts at a place this process picks."""
    span = last - first + 1
    start = os.getpid() % span
    for k in range(span):
        d = first + (start + k) % span
        lock = open(os.path.join(tempfile.gettempdir(), f"ctab_interop_domain_{d}.lock"), "w")
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            for port in [7400 + 250 * d + 10 + p for p in range(8)]:
                with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
                    s.bind(("127.0.0.1", port))
            return d, lock
        except OSError:
            lock.close()
    sys.exit(f"no free DDS domain in {first}..{last}")


def read_status(path):
    """The client's "key value" lines; "workspace R ..." as "workspace R"."""
    status = {}
    with open(path) as f:
        for line in f:
            key, _, value = line.rstrip("\n").partition(" ")
            if key == "workspace":
                r, _, value = value.partition(" ")
                key = f"workspace {r}"
            status[key] = value
    return status


def layout_failures(s, robots, pairs):
    """What the status sample's table layout gets wrong against `ctab info`."""
    out = []
    names = [name for name, _ in robots]
    if s.get("robots", "").split() != names:
        out.append(f"status robots {s.get('robots')!r}, table {names}")
    if s.get("pairs", "").split() != pairs:
        out.append(f"status pairs {s.get('pairs')!r}, table {pairs}")
    for r, (name, ws) in enumerate(robots):
        got = [float(v) for v in s.get(f"workspace {r}", "").split()]
        # ctab info prints 6 significant digits.
        if len(got) != 6 or any(abs(g - w) > 1e-5 * max(1.0, abs(w)) for g, w in zip(got, ws)):
            out.append(f"status workspace of {name} {got}, table {ws}")
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--client", required=True, help="the client binary")
    ap.add_argument("--ctab", required=True, help="this build's ctab")
    ap.add_argument("--table", required=True)
    ap.add_argument("--config", required=True, help="the server's: configs/dds-loopback.xml")
    ap.add_argument("--client-config",
                    help="the Cyclone client's CYCLONEDDS_URI file (default: --config)")
    ap.add_argument("--fastdds-profile", help="Fast DDS XML profile (fastdds_client)")
    ap.add_argument("--tag", action="store_true",
                    help="give server and client a discovery tag of their own (Cyclone only)")
    ap.add_argument("--status", action="store_true", help="also read ctab/server_status")
    ap.add_argument("--queries", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=20261223)
    ap.add_argument("--domains", default="220-232", help="range to pick a free domain from")
    args = ap.parse_args()

    cell, robots, pairs, content_hash = table_info(args.ctab, args.table)
    work = tempfile.mkdtemp(prefix="ctab_interop_")
    queries_path = os.path.join(work, "queries.txt")
    with open(queries_path, "w") as f:
        f.write("\n".join(make_queries(robots, args.queries, args.seed)) + "\n")
    expected = expected_answers(args.ctab, args.table, queries_path, pairs)
    if len(expected) != args.queries:
        sys.exit(f"ctab query answered {len(expected)} of {args.queries} queries")
    kinds = {s: sum(1 for e in expected if e[0] == s) for s in STATUS.values()}
    print(f"{cell}: {len(robots)} robots, {len(pairs)} pairs; expected answers by status: {kinds}")

    env = dict(os.environ)
    env["CYCLONEDDS_URI"] = "file://" + os.path.abspath(args.client_config or args.config)
    if args.tag:
        env["CTAB_DDS_TAG"] = f"ctab-interop-{os.getpid()}"
    else:
        env.pop("CTAB_DDS_TAG", None)  # a Fast DDS participant carries no tag
    if args.fastdds_profile:
        env["FASTRTPS_DEFAULT_PROFILES_FILE"] = os.path.abspath(args.fastdds_profile)
    first, last = (int(x) for x in args.domains.split("-"))
    domain, domain_lock = free_domain(first, last)  # held until exit

    server_log = os.path.join(work, "serve.log")
    out_path = os.path.join(work, "answers.txt")
    status_path = os.path.join(work, "status.txt")
    failures = []
    with open(server_log, "w") as log:
        server = subprocess.Popen(
            [args.ctab, "serve", "--cell", cell, "--table", args.table, "--domain", str(domain),
             "--config", args.config], stdout=log, stderr=subprocess.STDOUT, env=env)
    try:
        cmd = [args.client, "--domain", str(domain), "--cell", cell, "--robots",
               str(len(robots)), "--queries", queries_path, "--out", out_path]
        if args.status:
            cmd += ["--status-out", status_path]
        print(f"domain {domain}: " + " ".join(cmd), flush=True)
        client = subprocess.run(cmd, env=env, timeout=180, capture_output=True, text=True)
        sys.stdout.write(client.stderr)
        if client.returncode != 0:
            failures.append(f"client exited {client.returncode}")
        if server.poll() is not None:
            failures.append(f"ctab serve exited {server.returncode} during the run")
    finally:
        if server.poll() is None:
            server.send_signal(signal.SIGTERM)
            try:
                server.wait(timeout=20)
            except subprocess.TimeoutExpired:
                server.kill()
                server.wait()

    got = []
    if os.path.exists(out_path):
        with open(out_path) as f:
            for line in f:
                status, mask, version, table_hash = line.split()
                got.append((int(status), int(mask, 16), int(version), int(table_hash, 16)))
    if len(got) != len(expected):
        failures.append(f"{len(got)} replies for {len(expected)} queries")
    differ = [i for i, (e, g) in enumerate(zip(expected, got)) if (g[0], g[1]) != e]
    for i in differ[:10]:
        failures.append(f"query {i + 1}: ctab query says {expected[i]}, "
                        f"the server replied (status, pairs) {got[i][:2]}")
    if differ:
        failures.append(f"{len(differ)} of {len(got)} replies differ from ctab query")
    wrong_table = [i for i, g in enumerate(got) if g[2] != 0 or g[3] != content_hash]
    if wrong_table:
        i = wrong_table[0]
        failures.append(f"{len(wrong_table)} replies name another table, first query {i + 1}: "
                        f"version {got[i][2]} hash {got[i][3]:016x}, table {content_hash:016x}")

    if args.status and os.path.exists(status_path):
        s = read_status(status_path)
        errors = sum(1 for g in got if g[0] < 0)
        checks = {"cell": cell, "has_table": "1", "live_version": "0",
                  "live_hash": f"{content_hash:x}", "queries": str(len(got)),
                  "query_errors": str(errors), "queries_refused": "0"}
        for key, want in checks.items():
            if s.get(key) != want:
                failures.append(f"status {key} = {s.get(key)!r}, expected {want!r}")
        failures += layout_failures(s, robots, pairs)
        print("status: " + ", ".join(f"{k} {s.get(k)}" for k in checks) +
              f"; robots {s.get('robots')}, pairs {s.get('pairs')}")
    elif args.status:
        failures.append("the client wrote no status sample")

    if failures:
        with open(server_log) as f:
            sys.stdout.write("--- ctab serve log ---\n" + f.read()[-4000:])
        print("FAIL: " + "\n      ".join(failures))
        print(f"(files in {work})")
        return 1
    print(f"OK: {len(got)} replies equal ctab query's answers")
    for name in os.listdir(work):
        os.remove(os.path.join(work, name))
    os.rmdir(work)
    return 0


if __name__ == "__main__":
    sys.exit(main())
