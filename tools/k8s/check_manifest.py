#!/usr/bin/env python3
"""Policy check of the zonotrace-server Kubernetes manifests (issue 15), run by tools/k8s/validate.

The schema check accepts a manifest without any security settings; this one asserts that they are
there, so a later edit cannot silently drop them:
  - pod and container: runAsNonRoot, runAsUser 10001, seccompProfile RuntimeDefault; container:
    readOnlyRootFilesystem, allowPrivilegeEscalation false, capabilities drop ALL (and no add), not
    privileged; no host namespaces, no hostPath; volumes, if any, only emptyDir, secret (TLS) or
    configMap; no service account token mounted;
  - resources: cpu and memory requests and limits, requests <= limits, cpu limit >= --threads;
  - startup (if any), readiness and liveness probes of type grpc on port 50051 (with --tls-cert: the
    plaintext --health-listen port, kubelet's grpc probes cannot speak TLS) for the service
    zonotrace.v1.Intersector;
  - terminationGracePeriodSeconds > --shutdown-grace (server default 10) + the preStop sleep;
  - a Service that selects the Deployment's pods and exposes 50051 to the grpc port.
    check_manifest.py FILE...          exit 0 when every rule holds, 1 with one line per broken rule
    check_manifest.py --self-test FILE  breaks each rule in a copy and asserts that the check notices
"""
import copy
import re
import sys

import yaml

SERVICE = "zonotrace.v1.Intersector"
PORT = 50051
UID = 10001


def cpu(q):
    q = str(q)
    return float(q[:-1]) / 1000 if q.endswith("m") else float(q)


def mem(q):
    m = re.fullmatch(r"([0-9.]+)([KMGTE]i?)?", str(q))
    if not m:
        raise ValueError(f"memory quantity {q!r}")
    unit = {None: 1, "K": 1e3, "M": 1e6, "G": 1e9, "T": 1e12, "E": 1e18,
            "Ki": 1024, "Mi": 1024**2, "Gi": 1024**3, "Ti": 1024**4, "Ei": 1024**6}[m.group(2)]
    return float(m.group(1)) * unit


def flag(args, name, default):
    """Value of --name=V or --name V in a container's args, else default."""
    for i, a in enumerate(args):
        if a == name and i + 1 < len(args):
            return args[i + 1]
        if a.startswith(name + "="):
            return a.split("=", 1)[1]
    return default


def check(docs):
    errors = []
    err = errors.append
    deployments = [d for d in docs if d and d.get("kind") == "Deployment"]
    services = [d for d in docs if d and d.get("kind") == "Service"]
    if not deployments:
        err("no Deployment")
    if not services:
        err("no Service")
    for dep in deployments:
        name = dep.get("metadata", {}).get("name", "?")
        pod = dep.get("spec", {}).get("template", {}).get("spec", {}) or {}
        labels = dep.get("spec", {}).get("template", {}).get("metadata", {}).get("labels", {}) or {}
        psc = pod.get("securityContext") or {}
        where = f"Deployment {name}"
        if psc.get("runAsNonRoot") is not True:
            err(f"{where}: pod securityContext.runAsNonRoot is not true")
        if psc.get("runAsUser") != UID:
            err(f"{where}: pod securityContext.runAsUser is not {UID}")
        if (psc.get("seccompProfile") or {}).get("type") != "RuntimeDefault":
            err(f"{where}: pod securityContext.seccompProfile.type is not RuntimeDefault")
        for k in ("hostNetwork", "hostPID", "hostIPC"):
            if pod.get(k):
                err(f"{where}: {k} is set")
        if pod.get("automountServiceAccountToken") is not False:
            err(f"{where}: automountServiceAccountToken is not false")
        for v in pod.get("volumes") or []:
            if set(v) - {"name", "emptyDir", "secret", "configMap"}:
                err(f"{where}: volume {v.get('name')} is not an emptyDir, secret or configMap")
        containers = pod.get("containers") or []
        if not containers:
            err(f"{where}: no containers")
        grace = pod.get("terminationGracePeriodSeconds", 30)
        for c in containers + (pod.get("initContainers") or []):
            cw = f"{where} container {c.get('name')}"
            sc = c.get("securityContext") or {}
            eff = lambda k: sc.get(k, psc.get(k))  # noqa: E731  (container overrides pod)
            if eff("runAsNonRoot") is not True:
                err(f"{cw}: runAsNonRoot is not true")
            if eff("runAsUser") != UID:
                err(f"{cw}: runAsUser is not {UID}")
            if (eff("seccompProfile") or {}).get("type") != "RuntimeDefault":
                err(f"{cw}: seccompProfile.type is not RuntimeDefault")
            if sc.get("readOnlyRootFilesystem") is not True:
                err(f"{cw}: readOnlyRootFilesystem is not true")
            if sc.get("allowPrivilegeEscalation") is not False:
                err(f"{cw}: allowPrivilegeEscalation is not false")
            if sc.get("privileged"):
                err(f"{cw}: privileged")
            caps = sc.get("capabilities") or {}
            if "ALL" not in (caps.get("drop") or []):
                err(f"{cw}: capabilities.drop does not contain ALL")
            if caps.get("add"):
                err(f"{cw}: capabilities.add is not empty")
            res = c.get("resources") or {}
            req, lim = res.get("requests") or {}, res.get("limits") or {}
            for kind in ("cpu", "memory"):
                if kind not in req:
                    err(f"{cw}: no resources.requests.{kind}")
                if kind not in lim:
                    err(f"{cw}: no resources.limits.{kind}")
            try:
                if "cpu" in req and "cpu" in lim and cpu(req["cpu"]) > cpu(lim["cpu"]):
                    err(f"{cw}: cpu request above its limit")
                if "memory" in req and "memory" in lim and mem(req["memory"]) > mem(lim["memory"]):
                    err(f"{cw}: memory request above its limit")
            except ValueError as e:
                err(f"{cw}: {e}")
            if c in (pod.get("initContainers") or []):
                continue
            args = [str(a) for a in (c.get("command") or []) + (c.get("args") or [])]
            threads = int(flag(args, "--threads", 2))
            if "cpu" in lim and cpu(lim["cpu"]) < threads:
                err(f"{cw}: cpu limit {lim['cpu']} below --threads {threads}")
            if not any(p.get("containerPort") == PORT for p in c.get("ports") or []):
                err(f"{cw}: no containerPort {PORT}")
            # kubelet's grpc probes speak plaintext only: with --tls-cert they must use --health-listen.
            hl = flag(args, "--health-listen", None)
            health_port = int(hl.rsplit(":", 1)[1]) if hl else None
            probe_ports = {health_port} if flag(args, "--tls-cert", None) else {PORT, health_port} - {None}
            if flag(args, "--tls-cert", None) and health_port is None:
                err(f"{cw}: --tls-cert without --health-listen: the grpc probes cannot reach health")
            for probe in ("readinessProbe", "livenessProbe", "startupProbe"):
                p = c.get(probe)
                if p is None and probe == "startupProbe":
                    continue
                g = (p or {}).get("grpc")
                if not g:
                    err(f"{cw}: {probe} is missing or not of type grpc")
                    continue
                if set(p) & {"httpGet", "tcpSocket", "exec"}:
                    err(f"{cw}: {probe} has another handler besides grpc")
                if g.get("port") not in probe_ports:
                    err(f"{cw}: {probe}.grpc.port {g.get('port')} is not {' or '.join(map(str, sorted(probe_ports - {None})))}")
                if g.get("service") != SERVICE:
                    err(f"{cw}: {probe}.grpc.service is not {SERVICE}")
            shutdown = float(flag(args, "--shutdown-grace", 10))
            pre = (((c.get("lifecycle") or {}).get("preStop") or {}).get("sleep") or {}).get("seconds", 0)
            if not grace > shutdown + pre:
                err(f"{cw}: terminationGracePeriodSeconds {grace} is not above --shutdown-grace {shutdown:g} "
                    f"+ preStop sleep {pre}: in-flight requests would be SIGKILLed")
        sel_ok = False
        for svc in services:
            sel = svc.get("spec", {}).get("selector") or {}
            if sel and all(labels.get(k) == v for k, v in sel.items()):
                sel_ok = True
                ports = svc.get("spec", {}).get("ports") or []
                if not any(p.get("port") == PORT and p.get("targetPort") in (PORT, "grpc") for p in ports):
                    err(f"Service {svc['metadata'].get('name')}: no port {PORT} -> grpc")
        if services and not sel_ok:
            err(f"{where}: no Service selects its pods")
    return errors


def load(files):
    docs = []
    for f in files:
        with open(f) as fh:
            docs += [d for d in yaml.safe_load_all(fh) if d]
    return docs


def self_test(docs):
    """Each mutation breaks one rule; the check must report it."""
    def container(d):
        return [x for x in d if x["kind"] == "Deployment"][0]["spec"]["template"]["spec"]["containers"][0]

    def pod(d):
        return [x for x in d if x["kind"] == "Deployment"][0]["spec"]["template"]["spec"]

    mutations = {
        "readOnlyRootFilesystem dropped": lambda d: container(d)["securityContext"].pop("readOnlyRootFilesystem"),
        "runAsNonRoot false": lambda d: container(d)["securityContext"].__setitem__("runAsNonRoot", False),
        "pod runAsNonRoot dropped": lambda d: pod(d)["securityContext"].pop("runAsNonRoot"),
        "root user": lambda d: container(d)["securityContext"].__setitem__("runAsUser", 0),
        "privilege escalation": lambda d: container(d)["securityContext"].__setitem__("allowPrivilegeEscalation", True),
        "capabilities kept": lambda d: container(d)["securityContext"].pop("capabilities"),
        "seccomp unconfined": lambda d: container(d)["securityContext"].__setitem__("seccompProfile", {"type": "Unconfined"}),
        "readiness tcp": lambda d: container(d).__setitem__("readinessProbe", {"tcpSocket": {"port": PORT}}),
        "liveness dropped": lambda d: container(d).pop("livenessProbe"),
        "probe service name": lambda d: container(d)["livenessProbe"]["grpc"].__setitem__("service", "x"),
        "no memory limit": lambda d: container(d)["resources"]["limits"].pop("memory"),
        "grace too short": lambda d: pod(d).__setitem__("terminationGracePeriodSeconds", 10),
        "hostPath volume": lambda d: pod(d).__setitem__("volumes", [{"name": "h", "hostPath": {"path": "/"}}]),
        "TLS, probes on the TLS port": lambda d: container(d)["args"].extend(
            ["--tls-cert=/tls/tls.crt", "--tls-key=/tls/tls.key"]),
    }
    base = check(docs)
    if base:
        print("check_manifest: self-test needs a passing manifest:\n  " + "\n  ".join(base), file=sys.stderr)
        return 1
    missed = []
    for what, mutate in mutations.items():
        d = copy.deepcopy(docs)
        mutate(d)
        if not check(d):
            missed.append(what)
    if missed:
        print("check_manifest: self-test FAIL: not noticed: " + ", ".join(missed), file=sys.stderr)
        return 1
    print(f"check_manifest: self-test: all {len(mutations)} broken variants rejected")
    return 0


def main(argv):
    if argv and argv[0] == "--self-test":
        return self_test(load(argv[1:]))
    if not argv:
        print(__doc__, file=sys.stderr)
        return 2
    errors = check(load(argv))
    for e in errors:
        print(f"check_manifest: FAIL: {e}", file=sys.stderr)
    if not errors:
        print(f"check_manifest: PASS: {', '.join(argv)}")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
