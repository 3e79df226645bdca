#!/usr/bin/env python3
"""@brief Checks an installed evfuse tree (a DESTDIR staging folder or an unpacked .deb).

  check_install.py --tree T --prefix P [--install BUILD] --source SRC --binaries "evfuse,evfuse-x,..."
  check_install.py --live --prefix P --install BUILD --source SRC --binaries ...

With --install, T is first emptied and filled by `DESTDIR=T cmake --install BUILD --prefix P`. The
tree T then stands for the root of a machine with evfuse installed under the prefix P:
  - the layout: binaries in P/bin, configs and profiles in <sysconfdir>/evfuse (/etc for /usr),
    models in P/share/evfuse/models, units in systemd's folder, the sysusers.d file;
  - every unit (template units: each instance evfuse.target wants): each Exec*= binary and each
    --config file exists in T, lies under P's folders, User=/Group= are declared by the sysusers
    file, a service writing under /var/lib/X has StateDirectory=X;
  - every installed YAML: each path value, resolved against the YAML's folder, exists in T
    (inputs), or lies under /var/lib/evfuse (runtime state), never in the config folder
    (outputs: *_path keys); participant_profile exists in the profiles XML;
  - `systemd-analyze verify --root` on every unit passes without a message;
  - a self-check: a broken unit (bad Type=, missing binary) and a YAML naming a missing model
    must be reported, so the checks above cannot pass vacuously.
With --live, P (a scratch folder, emptied first) is installed without DESTDIR, so the installed
paths are real: the checks above run on it (without systemd-analyze), then every unit's
ExecStartPre (`evfuse-X --config <installed YAML> --check-config`, the services' own validation)
must pass; a config whose only issues are paths under /var/lib/evfuse (created by systemd's
StateDirectory=, or a recording the operator supplies) is accepted and listed.
Exit 0 when everything holds, else 1 with one line per problem.
"""

import argparse
import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile

try:
    import yaml
except ImportError:  # pragma: no cover
    print("check_install: needs python3-yaml (apt-get install python3-yaml)")
    sys.exit(1)

STATE_DIR = "/var/lib/evfuse"
PATH_EXT = re.compile(r"\.[A-Za-z][A-Za-z0-9]{1,5}$")
EXEC_KEYS = ("ExecStartPre", "ExecStart", "ExecStartPost", "ExecStop", "ExecStopPost", "ExecReload")


def layout(prefix):
    """The documented layout for an install prefix (deploy/packaging/install.cmake)."""
    prefix = prefix.rstrip("/") or "/"
    usr = prefix in ("/", "/usr")
    if usr:
        sysconf = "/etc"
    elif prefix.startswith("/opt/"):
        sysconf = "/etc/opt/" + prefix[len("/opt/"):]
    else:
        sysconf = prefix + "/etc"
    p = "" if prefix == "/" else prefix
    return {
        "bin": p + "/bin",
        "conf": sysconf + "/evfuse",
        "models": p + "/share/evfuse/models",
        "units": ["/lib/systemd/system", "/usr/lib/systemd/system"] if usr
                 else [p + "/lib/systemd/system"],
        "sysusers": "/usr/lib/sysusers.d" if usr else p + "/lib/sysusers.d",
    }


def at(tree, path):
    """path (absolute, on the target machine) inside the tree."""
    return os.path.join(tree, path.lstrip("/"))


def under(path, folder):
    return os.path.normpath(path) == folder or os.path.normpath(path).startswith(folder.rstrip("/") + "/")


def parse_unit(file):
    """{key: [values]} of a unit file (sections merged; continuation lines joined)."""
    out = {}
    text = open(file, encoding="utf-8").read().replace("\\\n", " ")
    for line in text.splitlines():
        line = line.strip()
        if not line or line[0] in "#;[" or "=" not in line:
            continue
        key, value = line.split("=", 1)
        out.setdefault(key.strip(), []).append(value.strip())
    return out


def unit_instances(unit_dir_files):
    """(instance name, file) for each unit; template units once per instance a target wants."""
    wanted = set()
    for f in unit_dir_files:
        for key in ("Wants", "Requires"):
            for v in parse_unit(f).get(key, []):
                wanted.update(v.split())
    result = []
    for f in unit_dir_files:
        name = os.path.basename(f)
        if "@." in name:
            stem, suffix = name.split("@", 1)
            inst = sorted(w for w in wanted if w.startswith(stem + "@") and w.endswith(suffix)
                          and w != name)
            result += [(w, f) for w in inst]
            if not inst:
                result.append((None, f))  # problem reported by check_units
        else:
            result.append((name, f))
    return result


def expand(value, instance):
    if instance and "@" in instance:
        i = instance.split("@", 1)[1].rsplit(".", 1)[0]
        value = value.replace("%i", i).replace("%I", i)
    return value.replace("%%", "%")


def check_units(tree, lay, unit_files, users, problems):
    """Problems of the units; returns {config file: StateDirectory= names of the units using it}."""
    configs = {}
    for name, f in unit_instances(unit_files):
        base = os.path.basename(f)
        if name is None:
            problems.append(f"{base}: template unit without an instance in any Wants=")
            continue
        u = parse_unit(f)
        states = set()
        for v in u.get("StateDirectory", []):
            states.update(v.split())
        if base.endswith(".service"):
            if "ExecStart" not in u:
                problems.append(f"{name}: no ExecStart=")
            for key in ("User", "Group"):
                for v in u.get(key, []):
                    if v not in users:
                        problems.append(f"{name}: {key}={v} is not declared by the sysusers file")
        for key in EXEC_KEYS:
            for cmd in u.get(key, []):
                argv = expand(cmd, name).split()
                if not argv:
                    continue
                binary = argv[0].lstrip("-@:+!")
                if not binary.startswith("/"):
                    problems.append(f"{name}: {key} binary '{binary}' is not absolute")
                    continue
                if not under(binary, lay["bin"]):
                    problems.append(f"{name}: {key} binary {binary} is not under {lay['bin']}")
                if not (os.path.isfile(at(tree, binary)) and os.access(at(tree, binary), os.X_OK)):
                    problems.append(f"{name}: {key} binary {binary} is not installed")
                for i, arg in enumerate(argv[:-1]):
                    if arg != "--config":
                        continue
                    cfg = argv[i + 1]
                    if not under(cfg, lay["conf"] + "/config"):
                        problems.append(f"{name}: {key} --config {cfg} is not under {lay['conf']}/config")
                    if not os.path.isfile(at(tree, cfg)):
                        problems.append(f"{name}: {key} --config {cfg} is not installed")
                    else:
                        configs.setdefault(cfg, set()).update(states)
    return configs


def yaml_strings(node, key=""):
    if isinstance(node, dict):
        for k, v in node.items():
            yield from yaml_strings(v, f"{key}.{k}" if key else str(k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from yaml_strings(v, f"{key}[{i}]")
    elif isinstance(node, str):
        yield key, node


def is_path(key, value):
    if not value or key.endswith("_topic") or key.rsplit(".", 1)[-1] in ("topic", "participant_profile"):
        return False
    return "/" in value or bool(PATH_EXT.search(value))


def check_yaml(tree, lay, cfg, problems, states=None):
    """Problems of one installed YAML (cfg: its path on the target machine; states: the
    StateDirectory= names of the units started with it, None when no unit uses it)."""
    try:
        doc = yaml.safe_load(open(at(tree, cfg), encoding="utf-8"))
    except yaml.YAMLError as e:
        problems.append(f"{cfg}: invalid YAML: {e}")
        return
    folder = os.path.dirname(cfg)
    under_state = []
    profiles = None
    for key, value in yaml_strings(doc):
        if not is_path(key, value):
            continue
        path = os.path.normpath(value if value.startswith("/") else os.path.join(folder, value))
        output = key.endswith("_path")
        if under(path, STATE_DIR):
            under_state.append((key, path))
        elif under(path, lay["conf"]) and output:
            problems.append(f"{cfg}: {key} = '{value}' writes into {lay['conf']} (read-only; use {STATE_DIR})")
        elif not output and not os.path.exists(at(tree, path)):
            problems.append(f"{cfg}: {key} = '{value}' -> {path} is not installed")
        if key.endswith("profiles_file"):
            profiles = path
    if profiles and os.path.isfile(at(tree, profiles)):
        xml = open(at(tree, profiles), encoding="utf-8").read()
        want = (doc.get("dds") or {}).get("participant_profile") if isinstance(doc, dict) else None
        if want and not re.search(r'profile_name="%s"' % re.escape(want), xml):
            problems.append(f"{cfg}: participant_profile '{want}' is not in {profiles}")
    if states is not None:
        for key, path in under_state:
            rel = os.path.relpath(path, "/var/lib")
            if not any(rel == s or rel.startswith(s.rstrip("/") + "/") for s in states):
                problems.append(f"{cfg}: {key} = {path} but the unit has no StateDirectory= for it")


def systemd_verify(tree, units, problems):
    """systemd-analyze verify --root: a copy of the tree (hard links) plus the host's own units
    (sysinit.target, ...) that the default dependencies need."""
    root = tempfile.mkdtemp(prefix="evfuse-verify-")
    try:
        subprocess.run(["cp", "-al", tree + "/.", root], check=True)
        host = "/usr/lib/systemd/system"
        dst = at(root, host)
        os.makedirs(dst, exist_ok=True)
        subprocess.run(["cp", "-an", host + "/.", dst], check=True)
        r = subprocess.run(["systemd-analyze", "verify", "--root=" + root, "--man=no",
                            "--generators=no", "--recursive-errors=no"] + units,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        out = r.stdout.replace(root, "").strip()
        if r.returncode != 0 or out:
            problems.append(f"systemd-analyze verify (rc {r.returncode}) on {' '.join(units)}:\n  "
                            + "\n  ".join(out.splitlines()))
    finally:
        shutil.rmtree(root, ignore_errors=True)


def unit_files_of(tree, lay):
    for d in lay["units"]:
        files = sorted(glob.glob(at(tree, d) + "/evfuse*"))
        if files:
            return d, files
    return None, []


def check_tree(tree, prefix, source, binaries, verify=True):
    lay = layout(prefix)
    problems = []
    # Layout.
    for b in binaries:
        p = at(tree, lay["bin"] + "/" + b)
        if not (os.path.isfile(p) and os.access(p, os.X_OK)):
            problems.append(f"binary {lay['bin']}/{b} is not installed")
    for src in sorted(glob.glob(os.path.join(source, "deploy/config/*.yaml"))):
        if not os.path.isfile(at(tree, f"{lay['conf']}/config/{os.path.basename(src)}")):
            problems.append(f"config {lay['conf']}/config/{os.path.basename(src)} is not installed")
    for src in sorted(glob.glob(os.path.join(source, "deploy/dds/*"))):
        if not os.path.isfile(at(tree, f"{lay['conf']}/dds/{os.path.basename(src)}")):
            problems.append(f"profiles {lay['conf']}/dds/{os.path.basename(src)} are not installed")
    for src in sorted(glob.glob(os.path.join(source, "deploy/models/*"))):
        if not os.path.isfile(at(tree, f"{lay['models']}/{os.path.basename(src)}")):
            problems.append(f"model {lay['models']}/{os.path.basename(src)} is not installed")
    for wrong in ("usr/etc", "usr/local/etc") if prefix.rstrip("/") == "/usr" else ():
        if os.path.exists(at(tree, wrong)):
            problems.append(f"/{wrong} exists: an install rule ignores the prefix's sysconfdir")
    users = set()
    sysusers = at(tree, lay["sysusers"] + "/evfuse.conf")
    if os.path.isfile(sysusers):
        for line in open(sysusers, encoding="utf-8"):
            f = line.split()
            if len(f) >= 2 and f[0] in ("u", "g"):
                users.add(f[1])
    else:
        problems.append(f"{lay['sysusers']}/evfuse.conf is not installed")

    unit_dir, unit_files = unit_files_of(tree, lay)
    if not unit_files:
        problems.append(f"no evfuse units in {' or '.join(lay['units'])}")
        return problems, 0, 0
    templates = {os.path.basename(t)[:-3] for t in glob.glob(os.path.join(source, "deploy/systemd/*.in"))}
    templates |= {os.path.basename(t) for t in glob.glob(os.path.join(source, "deploy/systemd/*.target"))}
    for t in sorted(templates - {os.path.basename(f) for f in unit_files}):
        problems.append(f"unit {unit_dir}/{t} is not installed")

    started = check_units(tree, lay, unit_files, users, problems)
    for cfg in sorted(glob.glob(at(tree, lay["conf"] + "/config") + "/*.yaml")):
        cfg = "/" + os.path.relpath(cfg, tree)
        check_yaml(tree, lay, cfg, problems, started.get(cfg))
    names = [n for n, _ in unit_instances(unit_files) if n]
    if verify:
        systemd_verify(tree, names, problems)
    return problems, len(names), len(started)


def self_check(tree, prefix, source, binaries):
    """The checks must see a broken unit and a missing model: run them on a copy that has both."""
    lay = layout(prefix)
    scratch = tempfile.mkdtemp(prefix="evfuse-selfcheck-")
    try:
        subprocess.run(["cp", "-al", tree + "/.", scratch], check=True)
        unit_dir, files = unit_files_of(scratch, lay)
        victim = next(f for f in files if f.endswith(".service") and "@" not in os.path.basename(f))
        text = open(victim, encoding="utf-8").read()
        os.unlink(victim)  # a hard link: write a new file
        text = re.sub(r"^Type=.*$", "Type=notify-typo", text, count=1, flags=re.M)
        text = re.sub(r"^ExecStart=(\S+)", r"ExecStart=\1-missing", text, count=1, flags=re.M)
        open(victim, "w", encoding="utf-8").write(text)
        cfgs = sorted(glob.glob(at(scratch, lay["conf"] + "/config") + "/detector_*.yaml"))
        if cfgs:
            ytext = open(cfgs[0], encoding="utf-8").read()
            os.unlink(cfgs[0])
            ytext = re.sub(r"(model:\s*)(\S+)", r"\1\2.missing", ytext, count=1)
            open(cfgs[0], "w", encoding="utf-8").write(ytext)
        problems, _, _ = check_tree(scratch, prefix, source, binaries)
        name = os.path.basename(victim)
        text = "\n".join(problems)
        missing = []
        if not re.search(re.escape(name) + r".*-missing is not installed", text):
            missing.append(f"a missing ExecStart binary of {name}")
        if "notify-typo" not in text:
            missing.append(f"systemd-analyze's complaint about Type=notify-typo in {name}")
        if cfgs and ".missing" not in text.replace(name, ""):
            missing.append(f"a missing model in {os.path.basename(cfgs[0])}")
        return [f"self-check: the checks did not report {m}" for m in missing]
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def run_check_config(lay, unit_files, problems):
    """Runs every unit's ExecStartPre (the services' --check-config) on the real installed paths."""
    ran, waived = 0, []
    for name, f in unit_instances(unit_files):
        if not name:
            continue
        for cmd in parse_unit(f).get("ExecStartPre", []):
            argv = expand(cmd, name).split()
            argv[0] = argv[0].lstrip("-@:+!")
            r = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               timeout=60)
            ran += 1
            if r.returncode == 0:
                continue
            issues = [l for l in r.stdout.splitlines() if l.strip()]
            if issues and all(STATE_DIR + "/" in l for l in issues):
                waived.append(f"{name}: " + "; ".join(issues))
            else:
                problems.append(f"{name}: {' '.join(argv)} exited {r.returncode}:\n  "
                                + "\n  ".join(issues))
    return ran, waived


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tree", help="the staging folder (DESTDIR); not with --live")
    ap.add_argument("--live", action="store_true", help="install to the prefix itself, run ExecStartPre")
    ap.add_argument("--prefix", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--binaries", required=True, help="','-separated executable names")
    ap.add_argument("--install", metavar="BUILD", help="first install BUILD into --tree")
    ap.add_argument("--cmake", default="cmake")
    a = ap.parse_args()
    if a.live == bool(a.tree) or (a.live and not a.install):
        ap.error("give either --tree, or --live with --install")
    binaries = [b for b in a.binaries.split(",") if b]
    if a.live:
        tree = "/"
        prefix = os.path.abspath(a.prefix)
        if prefix in ("/", "/usr", "/usr/local") or not os.path.isdir(os.path.dirname(prefix)):
            ap.error("--live needs a scratch prefix (it is emptied)")
        shutil.rmtree(prefix, ignore_errors=True)
        env = {k: v for k, v in os.environ.items() if k != "DESTDIR"}
    else:
        tree = os.path.abspath(a.tree)
        prefix = a.prefix
        env = dict(os.environ, DESTDIR=tree)
    if a.install:
        if not a.live:
            shutil.rmtree(tree, ignore_errors=True)
            os.makedirs(tree)
        r = subprocess.run([a.cmake, "--install", a.install, "--prefix", prefix], env=env,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if r.returncode != 0:
            print(r.stdout)
            print(f"FAIL: cmake --install {a.install} --prefix {prefix} exited {r.returncode}")
            return 1
        print("\n".join(l for l in r.stdout.splitlines() if "evfuse layout" in l))
    problems, n_units, n_cfg = check_tree(tree, prefix, a.source, binaries, verify=not a.live)
    if a.live:
        _, unit_files = unit_files_of(tree, layout(prefix))
        ran, waived = run_check_config(layout(prefix), unit_files, problems)
        for w in waived:
            print("accepted (runtime state): " + w)
    else:
        problems += self_check(tree, prefix, a.source, binaries)
    for p in problems:
        print("FAIL: " + p)
    if problems:
        print(f"the install is kept for a look: {prefix if a.live else tree}")
        return 1
    shutil.rmtree(prefix if a.live else tree, ignore_errors=True)  # 400 MB of binaries
    where = f"prefix {prefix}" if a.live else f"tree {tree}, prefix {prefix}"
    print(f"install ({where}): {len(binaries)} binaries, {n_units} units ({n_cfg} configs started "
          f"by them), every path of every YAML resolves"
          + (f"; {ran - len(waived)} of {ran} ExecStartPre --check-config runs pass, {len(waived)} "
             "wait for /var/lib/evfuse" if a.live else
             "; systemd-analyze verify passes; self-check reports a broken unit and model"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
