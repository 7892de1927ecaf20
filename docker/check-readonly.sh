#!/usr/bin/env bash
# Checks that zonotrace-server runs as an unprivileged user on a read-only root file system, the way
# docker/k8s/zonotrace-server.yaml runs it (uid/gid 10001, readOnlyRootFilesystem, no capabilities,
# no privilege escalation), and that it writes no file at all: it needs no writable directory (no
# emptyDir in the manifest), its only output is stdout/stderr.
#
# With a working Docker daemon (`docker info`): builds docker/Dockerfile and runs the image with
# --read-only --user 10001:10001 --cap-drop ALL --security-opt no-new-privileges, published on
# 127.0.0.1 only, then asks it for health and an intersection with every output format (grpcurl).
# Without one (a client-only docker, as in this dev container) and as root: runs the built binary in a
# private mount namespace where every mount is remounted read-only, as uid/gid 10001 with no
# capabilities and no_new_privs (setpriv), with HOME and the working directory read-only, under
# strace -f; the same calls, a SIGTERM (exit 0 expected), then the trace must show no file opened for
# writing, created, renamed, removed or truncated, and no EROFS/EACCES anywhere.
#   docker/check-readonly.sh [BUILD_DIR]     (default build; env ZT_GRPCURL)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
GRPCURL=${ZT_GRPCURL:-$HOME/go/bin/grpcurl}
[ -x "$GRPCURL" ] || { echo "check-readonly: grpcurl missing (scripts/setup)" >&2; exit 1; }
WORK=$(mktemp -d /tmp/zt-readonly.XXXXXX)
chmod 755 "$WORK"
SERVER_PID=
SPID=
cleanup() { for p in "$SPID" "$SERVER_PID"; do [ -n "$p" ] && kill "$p" 2>/dev/null || true; done; }
trap cleanup EXIT

# One request with every output format, surfaces and parameter planes (the most the writers do).
/usr/bin/python3 - tests/cases/steinmetz-cylinders.json >"$WORK/request.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
def patch(p):
    return {"degree_u": p["degree"][0], "degree_v": p["degree"][1],
            "points": [x for q in p["points"] for x in q], "weights": p.get("weights", [])}
print(json.dumps({"a": patch(c["a"]), "b": patch(c["b"]), "request_id": "readonly-check",
                  "options": {"tolerance": c["tolerance"], "with_surfaces": True, "with_parameter_planes": True,
                              "formats": ["OUTPUT_FORMAT_GLTF", "OUTPUT_FORMAT_GLB", "OUTPUT_FORMAT_VTP",
                                          "OUTPUT_FORMAT_JSON"]}}))
PY

calls() {  # address: health, reflection, GetInfo, a full Intersect, a bad request
  local addr=$1 out
  out=$("$GRPCURL" -plaintext -max-time 10 -d '{"service":"zonotrace.v1.Intersector"}' "$addr" grpc.health.v1.Health/Check)
  grep -q '"SERVING"' <<<"$out" || { echo "check-readonly: health: $out" >&2; return 1; }
  out=$("$GRPCURL" -plaintext -max-time 10 "$addr" list); grep -q zonotrace.v1.Intersector <<<"$out"
  "$GRPCURL" -plaintext -max-time 10 "$addr" zonotrace.v1.Intersector/GetInfo >/dev/null
  out=$("$GRPCURL" -plaintext -max-time 60 -d @ "$addr" zonotrace.v1.Intersector/Intersect <"$WORK/request.json")
  for f in GLTF GLB VTP JSON; do
    grep -q "\"format\": *\"OUTPUT_FORMAT_$f\"" <<<"$out" || { echo "check-readonly: no $f file in the answer" >&2; return 1; }
  done
  if "$GRPCURL" -plaintext -max-time 10 -d '{"a":{"degree_u":0}}' "$addr" zonotrace.v1.Intersector/Intersect \
       >/dev/null 2>"$WORK/bad.err"; then echo "check-readonly: a bad request passed" >&2; return 1; fi
  grep -q InvalidArgument "$WORK/bad.err"
  echo "check-readonly: health SERVING, reflection, GetInfo, Intersect (gltf, glb, vtp, json), INVALID_ARGUMENT: ok"
}

if docker info >/dev/null 2>&1; then
  echo "check-readonly: docker daemon available: building and running the image read-only"
  docker build -q -f docker/Dockerfile -t zonotrace-server:readonly-check . >/dev/null
  CID=$(docker run -d --rm --read-only --user 10001:10001 --cap-drop ALL --security-opt no-new-privileges \
        -p 127.0.0.1::50051 zonotrace-server:readonly-check)
  trap 'docker rm -f "$CID" >/dev/null 2>&1 || true' EXIT
  ADDR=$(docker port "$CID" 50051/tcp | head -1)
  for _ in $(seq 50); do "$GRPCURL" -plaintext -max-time 1 "$ADDR" list >/dev/null 2>&1 && break; sleep 0.2; done
  calls "$ADDR"
  docker stop -t 15 "$CID" >/dev/null
  echo "check-readonly: PASS (docker, read-only root, uid 10001)"
  exit 0
fi

WHY=$(docker info 2>&1 || true); WHY=$(grep -m1 -i 'cannot connect\|error\|not found' <<<"$WHY" || true)
echo "check-readonly: no usable docker daemon (${WHY:-docker missing})"
echo "check-readonly: running $BUILD/zonotrace-server as uid 10001 on a read-only mount namespace instead"
[ "$(id -u)" -eq 0 ] || { echo "check-readonly: needs root (unshare -m, setpriv) without docker" >&2; exit 1; }
for t in unshare setpriv strace; do command -v "$t" >/dev/null || { echo "check-readonly: $t missing" >&2; exit 1; }; done
mkdir -p "$WORK/bin" "$WORK/home"
cp "$BUILD/zonotrace-server" "$WORK/bin/"          # a copy: the build dir may be rebuilt meanwhile
chmod 555 "$WORK/home" "$WORK/bin"
# Mounts to turn read-only: every one except the kernel's pseudo file systems.
# (and those already read-only). unshare -m makes the namespace's mounts private: nothing leaks out.
RO_MOUNTS=$(awk '$3 !~ /^(proc|sysfs|cgroup|cgroup2|devpts|mqueue|devtmpfs)$/ && $4 !~ /^ro(,|$)/ {print $2}' \
            /proc/self/mounts | sort -u)
: >"$WORK/server.out"
# strace's log and the server's stdout/stderr are opened here, before the mounts turn read-only.
strace -f -qq -o "$WORK/strace.log" \
  -e trace=open,openat,openat2,creat,mkdir,mkdirat,rename,renameat,renameat2,unlink,unlinkat,rmdir,truncate,ftruncate,link,linkat,symlink,symlinkat,mknod,mknodat,chmod,fchmodat,chown,fchownat,execve \
  unshare -m sh -c '
    for m in '"$(echo $RO_MOUNTS)"'; do mount -o remount,bind,ro "$m" 2>/dev/null || true; done
    touch /zt-readonly-probe 2>/dev/null && { echo "root is writable" >&2; exit 3; }
    cd "$1" && export HOME="$1" TMPDIR=/nonexistent
    exec setpriv --reuid=10001 --regid=10001 --clear-groups --no-new-privs --inh-caps=-all --bounding-set=-all \
      "$2" --listen 127.0.0.1:0 --threads 2' sh "$WORK/home" "$WORK/bin/zonotrace-server" \
  >"$WORK/server.out" 2>"$WORK/server.log" &
SERVER_PID=$!
for _ in $(seq 200); do grep -q "listening on" "$WORK/server.out" && break; sleep 0.05; done
ADDR=$(sed -n 's/.*listening on //p' "$WORK/server.out")
[ -n "$ADDR" ] || { echo "check-readonly: server did not start:"; cat "$WORK/server.log"; exit 1; } >&2
SPID=$(pgrep -f -n "^$WORK/bin/zonotrace-server") || { echo "check-readonly: no server process" >&2; exit 1; }
echo "check-readonly: server at $ADDR, pid $SPID: $(awk '/^(Uid|Gid|CapEff|NoNewPrivs)/{printf "%s %s  ", $1, $2}' /proc/$SPID/status)"
awk '/^Uid/{exit $2 != 10001}' "/proc/$SPID/status" || { echo "check-readonly: not uid 10001" >&2; exit 1; }
calls "$ADDR"
# SIGTERM to the server itself (SERVER_PID is strace, which exits with the server's status).
kill -TERM "$SPID"; RC=0; wait "$SERVER_PID" || RC=$?; SERVER_PID=; SPID=
[ "$RC" -eq 0 ] || { echo "check-readonly: server exit status $RC after SIGTERM" >&2; cat "$WORK/server.log" >&2; exit 1; }
# The server's part of the trace starts at its execve; look there for anything that writes a file.
awk -v bin="$WORK/bin/zonotrace-server" 'index($0, "execve(\"" bin "\"") {on = 1} on' "$WORK/strace.log" >"$WORK/server.trace"
[ -s "$WORK/server.trace" ] || { echo "check-readonly: no server execve in the trace" >&2; exit 1; }
WRITES=$(grep -E 'O_WRONLY|O_RDWR|O_CREAT|O_TRUNC|creat\(|mkdir|rename|unlink|rmdir|truncate\(|link\(|linkat|symlink|mknod|chmod|chown|EROFS|EACCES' \
         "$WORK/server.trace" | grep -v -E '"/dev/(null|urandom|random|tty)"' || true)
echo "check-readonly: $(wc -l <"$WORK/server.trace") file-related syscalls traced after the server's execve"
if [ -n "$WRITES" ]; then
  echo "check-readonly: FAIL: the server tried to write:" >&2; echo "$WRITES" | head -20 >&2; exit 1
fi
echo "check-readonly: PASS (uid 10001, read-only mounts, HOME and cwd read-only: no file written)"
[ -n "${KEEP:-}" ] || rm -rf "$WORK"   # KEEP=1 keeps the trace
