#!/usr/bin/python3
"""The Kubernetes manifests kept true (issue 27 item 4): `kubectl kustomize
deploy/k8s` renders, and what it renders runs what deploy/compose.yaml runs:
the same image, the same config files (the ConfigMap holds them verbatim and
every pod reads its config from it), and the probes the compose healthchecks
stand for (liveness on the "" service, readiness on the categorizer).

    deploy/check-k8s.py [SOURCE_DIR]

Exit 0: all true; 1: a difference, each one printed; 77: no kubectl (or no
PyYAML) on this machine, so nothing was checked.
"""
import os
import re
import shutil
import subprocess
import sys


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..")
    kubectl = shutil.which("kubectl")
    try:
        import yaml
    except ImportError:
        print("SKIP: no PyYAML (python3-yaml) to read the manifests")
        return 77
    if kubectl is None:
        print("SKIP: no kubectl on PATH to render deploy/k8s")
        return 77
    k8s = os.path.join(root, "deploy", "k8s")
    run = subprocess.run([kubectl, "kustomize", k8s], capture_output=True, text=True)
    if run.returncode != 0:
        print("FAIL: kubectl kustomize deploy/k8s:\n" + run.stderr)
        return 1
    docs = [d for d in yaml.safe_load_all(run.stdout) if d]
    with open(os.path.join(root, "deploy", "compose.yaml")) as f:
        compose = yaml.safe_load(f)
    image = re.sub(r"^\$\{ROOMCAT_IMAGE:-(.*)\}$", r"\1", compose["x-roomcatd"]["image"])

    problems = []
    maps = {d["metadata"]["name"]: d for d in docs if d["kind"] == "ConfigMap"}
    for name, cm in maps.items():
        for file, text in cm.get("data", {}).items():
            with open(os.path.join(k8s, file)) as f:
                if f.read() != text:
                    problems.append(f"ConfigMap {name}: {file} differs from deploy/k8s/{file}")
    workloads = [d for d in docs if d["kind"] in ("Deployment", "StatefulSet")]
    if len(workloads) < 2:
        problems.append(f"expected the registry and the replicas, rendered {len(workloads)} workloads")
    for w in workloads:
        where = f'{w["kind"]} {w["metadata"]["name"]}'
        spec = w["spec"]["template"]["spec"]
        volumes = {v["name"]: v for v in spec.get("volumes", [])}
        for c in spec["containers"]:
            if c["image"] != image:
                problems.append(f"{where}: image {c['image']}, compose runs {image}")
            live = c.get("livenessProbe", {}).get("grpc", {})
            ready = c.get("readinessProbe", {}).get("grpc", {})
            if live.get("service") != "":
                problems.append(f"{where}: livenessProbe is not gRPC health of the \"\" service")
            if ready.get("service") != "roomcat.v1.RoomCategorizer":
                problems.append(f"{where}: readinessProbe is not gRPC health of roomcat.v1.RoomCategorizer")
            args = c.get("args", [])
            at = args.index("--config") if "--config" in args else -1
            conf = args[at + 1] if 0 <= at < len(args) - 1 else None
            mount = next((m for m in c.get("volumeMounts", [])
                          if conf and conf.startswith(m["mountPath"].rstrip("/") + "/")), None)
            if conf is None or mount is None:
                problems.append(f"{where}: --config {conf} is not on a mounted volume")
                continue
            source = volumes.get(mount["name"], {}).get("configMap", {}).get("name")
            file = os.path.basename(conf)
            if source not in maps or file not in maps[source].get("data", {}):
                problems.append(f"{where}: {conf} is not a file of a rendered ConfigMap")
            served = [s for s in compose["services"].values()
                      if isinstance(s.get("command"), list) and conf in s["command"]]
            if not served:
                problems.append(f"{where}: no compose service runs --config {conf}")
    for p in problems:
        print("FAIL: " + p)
    if not problems:
        print(f"ok: {len(workloads)} workloads render with image {image}, their configs are "
              f"deploy/k8s's files, and their probes are the compose healthchecks'")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
