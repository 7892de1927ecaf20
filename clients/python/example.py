#!/usr/bin/env python3
"""Sends a zonotrace case file to zonotrace-server and saves the intersection as glTF.

    .venv/bin/python example.py tests/cases/steinmetz-cylinders.json -o steinmetz.gltf \
        [--server 127.0.0.1:50051] [--format gltf|glb|vtp|json] [--surfaces] [--result-json r.json]

The case format is tests/cases/FORMAT.md. The stubs come from ZT_PY_GEN (or ./gen), generated on the
fly with generate_stubs.py when missing. Exit status: 0 on success, 1 on an RPC error (the message names
the field and the gRPC code; see proto/zonotrace/v1/intersector.proto for the codes).
"""
import argparse
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
GEN = os.environ.get("ZT_PY_GEN") or os.path.join(HERE, "gen")
if not os.path.exists(os.path.join(GEN, "zonotrace", "v1", "intersector_pb2.py")):
    sys.path.insert(0, HERE)
    from generate_stubs import generate

    generate(GEN)
sys.path.insert(0, GEN)

import grpc  # noqa: E402
from grpc_health.v1 import health_pb2, health_pb2_grpc  # noqa: E402
from zonotrace.v1 import intersector_pb2 as pb  # noqa: E402
from zonotrace.v1 import intersector_pb2_grpc as pb_grpc  # noqa: E402

FORMATS = {"gltf": pb.OUTPUT_FORMAT_GLTF, "glb": pb.OUTPUT_FORMAT_GLB, "vtp": pb.OUTPUT_FORMAT_VTP,
           "json": pb.OUTPUT_FORMAT_JSON}


def patch_message(p: dict) -> pb.Patch:
    """A case-file PATCH {"degree": [p, q], "points": [[x,y,z], ...], "weights": [...]} as a Patch."""
    return pb.Patch(degree_u=p["degree"][0], degree_v=p["degree"][1],
                    points=[x for point in p["points"] for x in point], weights=p.get("weights", []))


def pairs(flat, n):
    return [list(flat[i:i + n]) for i in range(0, len(flat), n)]


def result_json(r: pb.Result) -> dict:
    """The Result message in the JSON result format of tests/cases/FORMAT.md."""
    return {
        "status": r.status,
        "curves": [{"closed": c.closed, "tangential": c.tangential, "points": pairs(c.points, 3),
                    "uv_a": pairs(c.uv_a, 2), "st_b": pairs(c.st_b, 2), "ends": list(c.ends)} for c in r.curves],
        "isolated_points": [{"point": list(p.point), "uv_a": list(p.uv_a), "st_b": list(p.st_b)}
                            for p in r.isolated_points],
        "overlaps": [{"uv_a": pairs(o.uv_a, 2), "st_b": pairs(o.st_b, 2)} for o in r.overlaps],
        "stats": {"box_pairs_tested": r.stats.box_pairs_tested, "box_pairs_pruned": r.stats.box_pairs_pruned,
                  "leaves": r.stats.leaves, "seconds": r.stats.seconds},
    }


def bad_request_fields(error: grpc.RpcError):
    """The google.rpc.BadRequest field paths in an error's status details (grpc-status-details-bin)."""
    from google.rpc import error_details_pb2, status_pb2

    for key, value in (error.trailing_metadata() or ()):
        if key == "grpc-status-details-bin":
            status = status_pb2.Status.FromString(value)
            for detail in status.details:
                bad = error_details_pb2.BadRequest()
                if detail.Unpack(bad):
                    yield from (v.field for v in bad.field_violations)


def open_channel(args, options):
    """A plaintext channel, or a TLS one (server verified with --tls-ca; client certificate if given)."""
    if not args.tls_ca:
        return grpc.insecure_channel(args.server, options=options)

    def read(path):
        with open(path, "rb") as f:
            return f.read()

    credentials = grpc.ssl_channel_credentials(
        root_certificates=read(args.tls_ca),
        private_key=read(args.tls_key) if args.tls_key else None,
        certificate_chain=read(args.tls_cert) if args.tls_cert else None)
    return grpc.secure_channel(args.server, credentials, options=options)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("case", help="case file (tests/cases/*.json)")
    ap.add_argument("-o", "--out", help="output file (default: <case name>.<format>)")
    ap.add_argument("--server", default="127.0.0.1:50051")
    ap.add_argument("--format", choices=sorted(FORMATS), default="gltf")
    ap.add_argument("--surfaces", action="store_true", help="include the tessellated patches")
    ap.add_argument("--result-json", help="also save the result (FORMAT.md JSON) here")
    ap.add_argument("--check-health", action="store_true", help="print the health status first")
    ap.add_argument("--timeout", type=float, default=60.0, help="deadline in seconds")
    ap.add_argument("--tls-ca", help="PEM CA certificate(s) to verify a TLS server (turns TLS on)")
    ap.add_argument("--tls-cert", help="PEM client certificate, for a server with --tls-client-ca (mutual TLS)")
    ap.add_argument("--tls-key", help="PEM private key of --tls-cert")
    ap.add_argument("--token-file", help="file holding the server's bearer token (--auth-token-file)")
    args = ap.parse_args()
    if bool(args.tls_cert) != bool(args.tls_key) or (args.tls_cert and not args.tls_ca):
        ap.error("--tls-cert and --tls-key go together, and need --tls-ca")

    with open(args.case) as f:
        case = json.load(f)
    request = pb.IntersectRequest(
        a=patch_message(case["a"]), b=patch_message(case["b"]), request_id=case.get("name", "python"),
        options=pb.IntersectOptions(tolerance=case.get("tolerance", 0.0), formats=[FORMATS[args.format]],
                                    with_surfaces=args.surfaces))
    options = [("grpc.max_receive_message_length", -1), ("grpc.max_send_message_length", -1)]
    metadata = []
    if args.token_file:
        with open(args.token_file) as f:
            metadata.append(("authorization", "Bearer " + f.read().strip()))
    with open_channel(args, options) as channel:
        if args.check_health:
            h = health_pb2_grpc.HealthStub(channel).Check(
                health_pb2.HealthCheckRequest(service="zonotrace.v1.Intersector"), timeout=10)
            print("health:", health_pb2.HealthCheckResponse.ServingStatus.Name(h.status))
        try:
            response = pb_grpc.IntersectorStub(channel).Intersect(request, timeout=args.timeout, metadata=metadata)
        except grpc.RpcError as e:
            print(f"error: {e.code().name}: {e.details()}", file=sys.stderr)
            for field in bad_request_fields(e):
                print(f"  bad field: {field}", file=sys.stderr)
            return 1
    r = response.result
    out = args.out or f"{case.get('name', 'result')}.{args.format}"
    with open(out, "wb") as f:
        f.write(response.files[0].data)
    if args.result_json:
        with open(args.result_json, "w") as f:
            json.dump(result_json(r), f)
    print(f"{response.request_id}: {r.status}, {len(r.curves)} curves "
          f"({sum(c.closed for c in r.curves)} closed), {len(r.isolated_points)} isolated points, "
          f"{len(r.overlaps)} overlaps, {r.stats.seconds * 1000:.1f} ms in the engine -> {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
