#!/usr/bin/env python3
"""@brief Builds the Debian package with cpack and checks it without installing it.

  check_deb.py --build BUILD --out DIR --source SRC --binaries "evfuse,evfuse-x,..." --version V

  - `cpack -G DEB` makes DIR/evfuse_<V>_<arch>.deb;
  - control: Package evfuse, Version V, the build's architecture, Depends from dpkg-shlibdeps
    (Fast DDS, OpenCV, yaml-cpp, spdlog, libsystemd; Aravis when evfuse-rgb_capture is packaged);
  - data (dpkg-deb -x): the checks of check_install.py for the prefix /usr (layout, units,
    systemd-analyze verify, YAML paths), files owned by root, binaries 0755, configs 0644;
  - conffiles = exactly the files under /etc; postinst, prerm and postrm are sh scripts;
  - postinst configure, run with stub commands on PATH: creates the user from the packaged
    sysusers.d file, and calls systemctl only when /run/systemd/system exists.
Never installs the package. Exit 0 when everything holds, else 1 with one line per problem.
"""

import argparse
import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_install  # noqa: E402

SHLIBS = ["libfastrtps", "libfastcdr", "libopencv-core", "libyaml-cpp", "libspdlog", "libsystemd0"]


def run(argv, **kw):
    return subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)


def check_postinst(control, data, problems):
    """Runs postinst configure with stubs: what it calls, with /run/systemd/system as on this host."""
    stubs = tempfile.mkdtemp(prefix="evfuse-postinst-")
    try:
        log = os.path.join(stubs, "calls.log")
        for cmd in ("systemd-sysusers", "systemctl", "adduser", "getent", "deb-systemd-helper",
                    "deb-systemd-invoke", "useradd", "groupadd"):
            with open(os.path.join(stubs, cmd), "w") as f:
                f.write(f'#!/bin/sh\necho "{cmd} $*" >> "{log}"\nexit 0\n')
            os.chmod(os.path.join(stubs, cmd), 0o755)
        r = run(["/bin/sh", os.path.join(control, "postinst"), "configure", ""],
                env={"PATH": stubs + ":/usr/bin:/bin", "HOME": stubs})
        calls = open(log).read().splitlines() if os.path.exists(log) else []
        if r.returncode != 0:
            problems.append(f"postinst configure exited {r.returncode}: {r.stdout.strip()}")
        sysusers = [c for c in calls if c.startswith("systemd-sysusers")]
        if not sysusers:
            problems.append(f"postinst configure did not run systemd-sysusers (calls: {calls})")
        for c in sysusers:
            for arg in c.split()[1:]:
                if arg.startswith("/") and not os.path.isfile(check_install.at(data, arg)):
                    problems.append(f"postinst: systemd-sysusers {arg} is not in the package")
        systemd_up = os.path.isdir("/run/systemd/system")
        reloads = [c for c in calls if c.startswith("systemctl")]
        if not systemd_up and reloads:
            problems.append(f"postinst calls systemctl while systemd is not running: {reloads}")
        if systemd_up and "systemctl daemon-reload" not in reloads:
            problems.append("postinst does not run systemctl daemon-reload under systemd")
    finally:
        shutil.rmtree(stubs, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--binaries", required=True, help="','-separated executable names")
    ap.add_argument("--version", required=True)
    ap.add_argument("--cpack", default="cpack")
    ap.add_argument("--configured-prefix", default="", help="the build's CMAKE_INSTALL_PREFIX")
    a = ap.parse_args()
    out = os.path.abspath(a.out)
    binaries = [b for b in a.binaries.split(",") if b]
    problems = []

    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    r = run([a.cpack, "-G", "DEB", "--config", os.path.join(a.build, "CPackConfig.cmake"), "-B", out],
            cwd=a.build)
    if r.returncode != 0:
        print(r.stdout)
        print(f"FAIL: cpack -G DEB exited {r.returncode}")
        return 1
    arch = run(["dpkg", "--print-architecture"]).stdout.strip()
    debs = glob.glob(os.path.join(out, "*.deb"))
    want = f"evfuse_{a.version}_{arch}.deb"
    if [os.path.basename(d) for d in debs] != [want]:
        print(f"FAIL: cpack made {[os.path.basename(d) for d in debs]}, expected [{want}]")
        return 1
    deb = debs[0]

    # Control fields.
    fields = {}
    for name in ("Package", "Version", "Architecture", "Depends", "Maintainer", "Description"):
        fields[name] = run(["dpkg-deb", "-f", deb, name]).stdout.strip()
    for name, value in (("Package", "evfuse"), ("Version", a.version), ("Architecture", arch)):
        if fields[name] != value:
            problems.append(f"control {name}: '{fields[name]}', expected '{value}'")
    depends = [d.strip() for d in fields["Depends"].split(",") if d.strip()]
    shlibs = SHLIBS + (["libaravis"] if "evfuse-rgb_capture" in binaries else [])
    for lib in shlibs:
        if not any(re.match(re.escape(lib), alt.strip()) for d in depends for alt in d.split("|")):
            problems.append(f"control Depends lacks {lib}*: {fields['Depends']}")
    if not any("systemd" in d for d in depends):
        problems.append(f"control Depends lacks a provider of systemd-sysusers: {fields['Depends']}")
    for name in ("Maintainer", "Description"):
        if not fields[name]:
            problems.append(f"control {name} is empty")

    # Data: owners and modes from the listing, then the install checks on the unpacked tree.
    listing = run(["dpkg-deb", "-c", deb]).stdout.splitlines()
    entries = {}
    for line in listing:
        f = line.split(None, 5)
        if len(f) == 6:
            path = f[5].split(" -> ")[0]
            entries[path.lstrip(".")] = (f[0], f[1])
            if f[1] != "root/root":
                problems.append(f"{path}: owner {f[1]}, expected root/root")
    for b in binaries:
        mode = entries.get(f"/usr/bin/{b}", ("missing",))[0]
        if mode != "-rwxr-xr-x":
            problems.append(f"/usr/bin/{b}: {mode}, expected -rwxr-xr-x")
    etc = sorted(p for p, (m, _) in entries.items() if p.startswith("/etc/") and m.startswith("-"))
    for p in etc:
        if entries[p][0] != "-rw-r--r--":
            problems.append(f"{p}: {entries[p][0]}, expected -rw-r--r--")
    data = os.path.join(out, "root")
    control = os.path.join(out, "control")
    run(["dpkg-deb", "-x", deb, data])
    run(["dpkg-deb", "-e", deb, control])
    tree_problems, n_units, n_cfg = check_install.check_tree(data, "/usr", a.source, binaries)
    problems += tree_problems
    # The CLI compiles in its installed config folder (tools/CMakeLists.txt): right only when the
    # build was configured for the package's prefix.
    cli = os.path.join(data, "usr/bin/evfuse")
    if os.path.isfile(cli):
        text = run(["strings", cli]).stdout
        if a.configured_prefix.rstrip("/") == "/usr":
            if "/etc/evfuse/config" not in text or "/usr/local/etc/evfuse" in text:
                problems.append("/usr/bin/evfuse does not name /etc/evfuse/config as its installed configs")
        else:
            print(f"note: this build is configured for {a.configured_prefix}: the packaged evfuse CLI "
                  f"looks for {a.configured_prefix}/etc/evfuse (configure with "
                  "-DCMAKE_INSTALL_PREFIX=/usr for a release package)")

    # Control files.
    conffiles = []
    if os.path.isfile(os.path.join(control, "conffiles")):
        conffiles = sorted(l.strip() for l in open(os.path.join(control, "conffiles")) if l.strip())
    if conffiles != etc:
        problems.append(f"conffiles {conffiles} != the files under /etc {etc}")
    for script in ("postinst", "prerm", "postrm"):
        p = os.path.join(control, script)
        if not (os.path.isfile(p) and os.access(p, os.X_OK)):
            problems.append(f"control {script} is missing or not executable")
            continue
        if run(["sh", "-n", p]).returncode != 0:
            problems.append(f"control {script} is not valid sh")
    if os.path.isfile(os.path.join(control, "postinst")):
        check_postinst(control, data, problems)

    for p in problems:
        print("FAIL: " + p)
    if problems:
        print(f"the unpacked package is kept for a look: {data}, {control}")
        return 1
    shutil.rmtree(data, ignore_errors=True)
    print(f"{os.path.basename(deb)}: {len(entries)} entries, {len(etc)} conffiles, {n_units} units "
          f"verified, {n_cfg} configs started by units; Depends: {fields['Depends']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
