#!/usr/bin/env bash
# Soak test of zonotrace-server (issue 15, "Soak").
#
# What it checks, and why: a long run of mixed good and bad traffic must not change the server. It
# starts its own zonotrace-server on 127.0.0.1 (loopback only, a free port picked by the server) with a
# small --max-message-bytes so oversized requests are cheap, and drives it for DURATION seconds
# (default 600) with 16 concurrent streams in parallel, bounded processes that stop by themselves:
#   valid      ghz, c=8: every tests/cases/*.json as a request, round robin        -> OK
#   invalid    ghz, c=2: degree 0, a NaN point, a missing patch, points not triples -> INVALID_ARGUMENT
#   oversized  ghz, c=2: a request above --max-message-bytes                         -> RESOURCE_EXHAUSTED
#   deadline   ghz, c=2: the valid mix with a 1 ms deadline                 -> DEADLINE_EXCEEDED or OK
#   cancel     Python grpc client, 2 threads: a valid request cancelled by the client after 2-40 ms
#              -> CANCELLED (or OK when the answer came first)
# valid and invalid are closed loops (each stream waits for its answer); the open-loop kinds are paced:
# oversized 100 req/s, deadline 20 req/s, cancel about 8 req/s. FLOOD=1 drops the pacing (every stream
# as fast as it can). FLOOD=1 failed before 8866714: requests whose client had given up (1 ms deadline,
# cancel) kept their --max-queue slot until a worker popped them, so valid requests got
# RESOURCE_EXHAUSTED "server busy"; now it passes (see bench/README.md, "Soak").
# Every 10 s it samples the server's RSS (/proc/PID/status VmRSS) and open fds (/proc/PID/fd) into
# rss_fds.csv. At the end: per-kind status counts, p50/p99 latency per window (WINDOW s, default 60,
# 10 for runs under 300 s) and a plot (RSS, fds, p99 over time) to PLOT (default bench/soak.png).
# It fails (exit 1) if
#   - any status appears that the table above does not expect for its kind (or a kind sent nothing),
#   - RSS grows: median of the last third of the samples under load > median of the first third
#     + max(RSS_SLACK_MIB (default 32) MiB, RSS_SLACK_PCT (default 10) %),
#   - open fds grow: max of the last third > max of the first third + FD_SLACK (default 4), and the
#     count after the load is above the count before it,
#   - the server dies, stops answering health checks, or does not exit 0 on SIGTERM.
#
#   server/bench/soak.sh [DURATION_SECONDS >= 40]  (env: BUILD=build, THREADS=2, WINDOW, PLOT, OUT_DIR,
#                                                   RSS_SLACK_MIB, RSS_SLACK_PCT, FD_SLACK, FLOOD=0)
# Needs ghz and grpcurl ($HOME/go/bin, see scripts/setup), clients/python/.venv (grpcio) and Debian's
# python3-matplotlib for the plot (without it the plot is skipped with a warning, the checks still run).
set -euo pipefail
cd "$(dirname "$0")/../.."
DURATION=${1:-600}
BUILD=${BUILD:-build}
THREADS=${THREADS:-2}
if [ -z "${WINDOW:-}" ]; then if [ "$DURATION" -ge 300 ]; then WINDOW=60; else WINDOW=10; fi; fi
PLOT=${PLOT:-bench/soak.png}
FLOOD=${FLOOD:-0}
MAX_MSG=65536                      # the server's --max-message-bytes in this run
GHZ=${ZT_GHZ:-$HOME/go/bin/ghz}
GRPCURL=${ZT_GRPCURL:-$HOME/go/bin/grpcurl}
PYVENV=clients/python/.venv/bin/python
for t in "$GHZ" "$GRPCURL" "$PYVENV" "$BUILD/zonotrace-server"; do
  [ -x "$t" ] || { echo "soak: $t missing (run scripts/setup)" >&2; exit 1; }
done
OUT=${OUT_DIR:-$(mktemp -d /tmp/zt-soak.XXXXXX)}
mkdir -p "$OUT"
echo "soak: duration=${DURATION}s window=${WINDOW}s threads=$THREADS out=$OUT commit=$(git rev-parse --short HEAD 2>/dev/null || echo '?')"

PIDS=()
cleanup() {
  for p in "${PIDS[@]}" "${SAMPLER_PID:-}" "${SERVER_PID:-}"; do [ -n "$p" ] && kill "$p" 2>/dev/null || true; done
}
trap cleanup EXIT

# --- request data (ghz JSON arrays, sent round robin) -------------------------------------------------
/usr/bin/python3 - "$OUT" "$MAX_MSG" tests/cases/*.json <<'PY'
import json, sys
out, max_msg, files = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
def patch(p):
    return {"degree_u": p["degree"][0], "degree_v": p["degree"][1],
            "points": [x for q in p["points"] for x in q], "weights": p.get("weights", [])}
valid = []
for f in files:
    c = json.load(open(f))
    valid.append({"a": patch(c["a"]), "b": patch(c["b"]), "options": {"tolerance": c["tolerance"]},
                  "request_id": "soak-" + c["name"]})
base = valid[0]
def variant(rid, edit):
    r = json.loads(json.dumps(base)); r["request_id"] = rid; edit(r); return r
invalid = [
    variant("bad-degree-0", lambda r: r["b"].update(degree_v=0)),
    variant("nan-point", lambda r: r["a"]["points"].__setitem__(4, "NaN")),   # proto3 JSON: "NaN"
    variant("missing-patch", lambda r: r.pop("b")),
    variant("points-not-triples", lambda r: r["b"]["points"].pop()),
]
# Oversized: about 2x the server's cap in packed doubles (8 bytes each); refused by the transport.
big = variant("oversized", lambda r: r["a"].update(points=[0.5] * (2 * max_msg // 8)))
json.dump(valid, open(f"{out}/valid.json", "w"))
json.dump(invalid, open(f"{out}/invalid.json", "w"))
json.dump([big], open(f"{out}/oversized.json", "w"))
# The heaviest cases for the canceller, so that most cancels land while the engine is working.
heavy = [r for r in valid if any(k in r["request_id"] for k in ("egg-crate", "cylinder-plane", "steinmetz"))]
json.dump(heavy or valid, open(f"{out}/cancel.json", "w"))
PY

# --- server (loopback only) ------------------------------------------------------------------------
"$BUILD/zonotrace-server" --listen 127.0.0.1:0 --threads "$THREADS" --max-message-bytes "$MAX_MSG" \
  >"$OUT/server.out" 2>"$OUT/server.log" &
SERVER_PID=$!
for _ in $(seq 200); do grep -q "listening on" "$OUT/server.out" 2>/dev/null && break; sleep 0.05; done
ADDR=$(sed -n 's/.*listening on //p' "$OUT/server.out")
[[ "$ADDR" =~ ^127\.0\.0\.1:[0-9]+$ ]] || { echo "soak: server did not start on 127.0.0.1 ($ADDR)" >&2; exit 1; }
echo "soak: server pid $SERVER_PID at $ADDR"

# --- sampler: t (s since start), RSS KiB, open fds, every 10 s --------------------------------------
T0=$(date +%s)
echo "t_s,rss_kib,fds" >"$OUT/rss_fds.csv"
(while kill -0 "$SERVER_PID" 2>/dev/null; do
   rss=$(awk '/^VmRSS/{print $2}' "/proc/$SERVER_PID/status" 2>/dev/null) || break
   fds=$(ls "/proc/$SERVER_PID/fd" 2>/dev/null | wc -l)
   echo "$(( $(date +%s) - T0 )),$rss,$fds" >>"$OUT/rss_fds.csv"
   sleep 10
 done) &
SAMPLER_PID=$!

# --- load: parallel, each bounded by its own duration and by timeout(1) -----------------------------
BOUND=$((DURATION + 120))
ghz_run() {  # kind concurrency timeout data-file rps (0: no limit)
  local rps=$5; [ "$FLOOD" = 1 ] && rps=0
  timeout "$BOUND" "$GHZ" --insecure --call zonotrace.v1.Intersector.Intersect -D "$OUT/$4" -c "$2" --rps "$rps" \
    -z "${DURATION}s" --duration-stop ignore --timeout "$3" --connections 1 -O json -o "$OUT/ghz-$1.json" "$ADDR" \
    2>"$OUT/$1.err"
}
ghz_run valid 8 60s valid.json 0 & PIDS+=($!)
ghz_run invalid 2 10s invalid.json 0 & PIDS+=($!)
ghz_run oversized 2 10s oversized.json 100 & PIDS+=($!)
ghz_run deadline 2 1ms valid.json 20 & PIDS+=($!)
CANCEL_PAUSE=0.2; [ "$FLOOD" = 1 ] && CANCEL_PAUSE=0
timeout "$BOUND" "$PYVENV" - "$ADDR" "$DURATION" "$OUT" "$CANCEL_PAUSE" <<'PY' 2>"$OUT/cancel.err" & PIDS+=($!)
# Client cancels: 2 threads, each sends a heavy valid request, cancels it after 2-40 ms, pauses.
import json, os, random, sys, threading, time
sys.path.insert(0, os.path.join(os.getcwd(), "clients", "python"))
addr, duration, out, pause = sys.argv[1], float(sys.argv[2]), sys.argv[3], float(sys.argv[4])
gen = os.path.join(out, "pygen")
from generate_stubs import generate
generate(gen)
sys.path.insert(0, gen)
import grpc
from google.protobuf import json_format
from zonotrace.v1 import intersector_pb2 as pb, intersector_pb2_grpc as pb_grpc
reqs = [json_format.ParseDict(r, pb.IntersectRequest()) for r in json.load(open(os.path.join(out, "cancel.json")))]
channel = grpc.insecure_channel(addr)
stub = pb_grpc.IntersectorStub(channel)
end = time.monotonic() + duration
counts, details, lock = {}, [], threading.Lock()
def worker(seed):
    rng = random.Random(seed)
    i = seed
    while time.monotonic() < end:
        t = time.time()
        fut = stub.Intersect.future(reqs[i % len(reqs)], timeout=60)
        i += 1
        time.sleep(rng.uniform(0.002, 0.040))
        if fut.cancel():
            code = "CANCELLED"
        else:
            try:
                fut.result(); code = "OK"
            except grpc.RpcError as e:
                code = e.code().name
        with lock:
            counts[code] = counts.get(code, 0) + 1
            details.append({"t": t, "latency_ms": (time.time() - t) * 1e3, "status": code})
        time.sleep(pause)
threads = [threading.Thread(target=worker, args=(k,)) for k in range(2)]
for th in threads: th.start()
for th in threads: th.join()
channel.close()
json.dump({"counts": counts, "details": details}, open(os.path.join(out, "cancel.json.result"), "w"))
PY

FAIL=0
for p in "${PIDS[@]}"; do wait "$p" || { echo "soak: a load process (pid $p) failed, see $OUT/*.err" >&2; FAIL=1; }; done
PIDS=()
END_T=$(( $(date +%s) - T0 ))

# --- after the load: still alive, healthy, then a clean SIGTERM --------------------------------------
if ! kill -0 "$SERVER_PID" 2>/dev/null; then echo "soak: FAIL: the server died" >&2; exit 1; fi
rss=$(awk '/^VmRSS/{print $2}' "/proc/$SERVER_PID/status"); fds=$(ls "/proc/$SERVER_PID/fd" | wc -l)
echo "$END_T,$rss,$fds" >>"$OUT/rss_fds.csv"
kill "$SAMPLER_PID" 2>/dev/null || true
HEALTH=$("$GRPCURL" -plaintext -max-time 5 -d '{"service":"zonotrace.v1.Intersector"}' "$ADDR" grpc.health.v1.Health/Check 2>&1 || true)
echo "$HEALTH" | grep -q SERVING || { echo "soak: FAIL: health after the load: $HEALTH" >&2; FAIL=1; }
kill -TERM "$SERVER_PID"
SERVER_RC=0; wait "$SERVER_PID" || SERVER_RC=$?
SERVER_PID=
[ "$SERVER_RC" -eq 0 ] || { echo "soak: FAIL: server exit status $SERVER_RC after SIGTERM" >&2; FAIL=1; }

# --- analysis + plot ---------------------------------------------------------------------------------
mkdir -p "$(dirname "$PLOT")"
/usr/bin/python3 - "$OUT" "$WINDOW" "$PLOT" "${RSS_SLACK_MIB:-32}" "${RSS_SLACK_PCT:-10}" "${FD_SLACK:-4}" <<'PY' || FAIL=1
import csv, datetime, json, os, re, statistics, sys
out, window, plot = sys.argv[1], int(sys.argv[2]), sys.argv[3]
rss_slack_mib, rss_slack_pct, fd_slack = float(sys.argv[4]), float(sys.argv[5]), int(sys.argv[6])
# ghz names codes in Go style; the expectations per kind (gRPC canonical names).
GO = {"OK": "OK", "Canceled": "CANCELLED", "Unknown": "UNKNOWN", "InvalidArgument": "INVALID_ARGUMENT",
      "DeadlineExceeded": "DEADLINE_EXCEEDED", "NotFound": "NOT_FOUND", "ResourceExhausted": "RESOURCE_EXHAUSTED",
      "FailedPrecondition": "FAILED_PRECONDITION", "Aborted": "ABORTED", "Unimplemented": "UNIMPLEMENTED",
      "Internal": "INTERNAL", "Unavailable": "UNAVAILABLE", "DataLoss": "DATA_LOSS", "Unauthenticated": "UNAUTHENTICATED"}
EXPECT = {"valid": {"OK"}, "invalid": {"INVALID_ARGUMENT"}, "oversized": {"RESOURCE_EXHAUSTED"},
          "deadline": {"DEADLINE_EXCEEDED", "OK"}, "cancel": {"CANCELLED", "OK"}}
fail = []
def ts(s):  # ghz timestamps: RFC 3339 with nanoseconds and a zone offset
    m = re.match(r"(.*T\d\d:\d\d:\d\d)(\.\d+)?(.*)", s)
    frac = (m.group(2) or ".0")[:7]
    zone = m.group(3).replace("Z", "+00:00")
    return datetime.datetime.fromisoformat(m.group(1) + frac + zone).timestamp()
samples = []   # (epoch s, latency ms, kind, status)
summary = {}
for kind in ("valid", "invalid", "oversized", "deadline"):
    r = json.load(open(f"{out}/ghz-{kind}.json"))
    counts = {GO.get(k, k): v for k, v in (r.get("statusCodeDistribution") or {}).items()}
    summary[kind] = counts
    for d in r.get("details") or []:
        samples.append((ts(d["timestamp"]), d["latency"] / 1e6, kind, GO.get(d["status"], d["status"])))
    errs = {}
    for d in r.get("details") or []:
        if d.get("error"): errs.setdefault(GO.get(d["status"], d["status"]), d["error"])
    summary[kind + "_example_errors"] = errs
c = json.load(open(f"{out}/cancel.json.result"))
summary["cancel"] = c["counts"]
for d in c["details"]:
    samples.append((d["t"], d["latency_ms"], "cancel", d["status"]))
print("soak: status counts per kind (expected):")
for kind, exp in EXPECT.items():
    counts = summary.get(kind, {})
    total = sum(counts.values())
    bad = {k: v for k, v in counts.items() if k not in exp}
    print(f"  {kind:9s} n={total:6d} {counts}  (expected {sorted(exp)})")
    if total == 0: fail.append(f"{kind}: no requests completed")
    if bad:
        fail.append(f"{kind}: unexpected {bad}; examples: {summary.get(kind + '_example_errors', {})}")
# Server-side cross-check: the status= of every logged request.
server_status = {}
for line in open(f"{out}/server.log"):
    m = re.search(r" status=(\S+)", line)
    if m: server_status[m.group(1)] = server_status.get(m.group(1), 0) + 1
print(f"soak: server log statuses: {server_status}")
# Latency per window (valid requests, the ones a client waits for; all kinds in the CSV).
t0 = min(s[0] for s in samples)
def pct(v, p):
    v = sorted(v); return v[min(len(v) - 1, int(round(p / 100 * (len(v) - 1))))]
rows = []
nwin = int(max(s[0] for s in samples) - t0) // window + 1
for w in range(nwin):
    lat = [s[1] for s in samples if s[2] == "valid" and s[3] == "OK" and w * window <= s[0] - t0 < (w + 1) * window]
    allk = [s for s in samples if w * window <= s[0] - t0 < (w + 1) * window]
    if lat:
        rows.append({"window": w, "start_s": w * window, "valid_ok": len(lat), "all_requests": len(allk),
                     "p50_ms": round(pct(lat, 50), 1), "p99_ms": round(pct(lat, 99), 1)})
with open(f"{out}/latency_windows.csv", "w", newline="") as f:
    wr = csv.DictWriter(f, fieldnames=list(rows[0].keys())); wr.writeheader(); wr.writerows(rows)
print(f"soak: valid-request latency per {window} s window (started in the window):")
for r in rows:
    print(f"  t={r['start_s']:4d}s  valid={r['valid_ok']:5d} all={r['all_requests']:6d}  p50={r['p50_ms']:8.1f} ms  p99={r['p99_ms']:8.1f} ms")
# The last window is partial (ghz stops starting calls at the deadline): compare full windows only.
full = rows[:-1] if len(rows) > 2 else rows
p99s = [r["p99_ms"] for r in full]
print(f"soak: p99 over full windows: min={min(p99s)} median={statistics.median(p99s)} max={max(p99s)} ms")
# RSS and fds.
res = [(int(a), int(b), int(c)) for a, b, c in (l.strip().split(",") for l in open(f"{out}/rss_fds.csv").readlines()[1:]) if b]
# The thirds are taken over the samples under load: not the idle one at t=0 nor the one after the load.
under = [r for r in res[1:-1]] or res
n = len(under)
third = max(1, n // 3)
first, last = under[:third], under[-third:]
rss_first = statistics.median(r[1] for r in first); rss_last = statistics.median(r[1] for r in last)
fd_first = max(r[2] for r in first); fd_last = max(r[2] for r in last)
bound = rss_first + max(rss_slack_mib * 1024, rss_first * rss_slack_pct / 100)
print(f"soak: RSS KiB: start={res[0][1]} median first third={rss_first:.0f} median last third={rss_last:.0f} "
      f"end={res[-1][1]} max={max(r[1] for r in res)} (bound {bound:.0f}); samples={n}")
print(f"soak: open fds: start={res[0][2]} max first third={fd_first} max last third={fd_last} end={res[-1][2]} "
      f"(bound {fd_first + fd_slack})")
if n < 3: fail.append(f"only {n} RSS samples")
if rss_last > bound: fail.append(f"RSS grew: {rss_first:.0f} -> {rss_last:.0f} KiB (bound {bound:.0f})")
if fd_last > fd_first + fd_slack: fail.append(f"open fds grew: {fd_first} -> {fd_last}")
if res[-1][2] > res[0][2]: fail.append(f"open fds after the load {res[-1][2]} > before it {res[0][2]}")
json.dump({"status": {k: summary[k] for k in EXPECT}, "server_log_status": server_status, "windows": rows,
           "rss_fds": res}, open(f"{out}/summary.json", "w"), indent=1)
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    ax[0].plot([r[0] for r in res], [r[1] / 1024 for r in res], "o-"); ax[0].set_ylabel("RSS (MiB)")
    ax[0].set_ylim(bottom=0)
    ax[1].plot([r[0] for r in res], [r[2] for r in res], "o-", color="tab:green"); ax[1].set_ylabel("open fds")
    ax[1].set_ylim(bottom=0)
    mid = [r["start_s"] + window / 2 for r in rows]
    ax[2].plot(mid, [r["p99_ms"] for r in rows], "o-", color="tab:red", label="p99")
    ax[2].plot(mid, [r["p50_ms"] for r in rows], "o-", color="tab:orange", label="p50")
    ax[2].set_ylabel("valid latency (ms)"); ax[2].set_xlabel("time since start (s)"); ax[2].legend()
    ax[2].set_ylim(bottom=0)
    fig.suptitle(f"zonotrace-server soak: {int(res[-1][0])} s, 16 streams (valid/invalid/oversized/1 ms/cancel)")
    fig.tight_layout(); fig.savefig(plot, dpi=90)
    print(f"soak: plot {plot}")
except ImportError:
    print("soak: warning: matplotlib missing (apt-get install python3-matplotlib), no plot", file=sys.stderr)
for f in fail: print(f"soak: FAIL: {f}", file=sys.stderr)
sys.exit(1 if fail else 0)
PY
[ "$FAIL" -eq 0 ] && echo "soak: PASS (details in $OUT)" || echo "soak: FAIL (details in $OUT)" >&2
exit "$FAIL"
