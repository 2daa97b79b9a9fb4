#!/usr/bin/env python3
"""Every script under scripts/ answers -h/--help with its usage and exit 0, quickly, in an
empty folder it leaves empty: asking a script for help must never start a build, an
install, a render or write a file (scripts/lib/usage.sh for the bash scripts)."""
import os
import signal
import subprocess
import sys
import tempfile

scripts_dir = os.path.abspath(sys.argv[1])  # the scripts run in a temporary folder
failures = []
names = sorted(os.path.relpath(os.path.join(d, n), scripts_dir)
               for d in (scripts_dir, os.path.join(scripts_dir, "face-api")) for n in os.listdir(d)
               if os.path.isfile(os.path.join(d, n)) and os.access(os.path.join(d, n), os.X_OK))
for name in names:
    for flag in ("-h", "--help"):
        with tempfile.TemporaryDirectory() as cwd:
            # Its own process group, so a script that started work is stopped with its children.
            child = subprocess.Popen([os.path.join(scripts_dir, name), flag], cwd=cwd, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True,
                                     start_new_session=True)
            try:
                out, err = child.communicate(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(child.pid, signal.SIGKILL)
                child.communicate()
                failures.append(f"{name} {flag}: still running after 20 s (it started work)")
                continue
            run = subprocess.CompletedProcess(child.args, child.returncode, out, err)
            left = os.listdir(cwd)
            if run.returncode != 0:
                failures.append(f"{name} {flag}: exit {run.returncode}, expected 0: {run.stderr.strip()[:200]}")
            elif len(run.stdout.strip().splitlines()) < 1:
                failures.append(f"{name} {flag}: printed no usage on stdout")
            elif left:
                failures.append(f"{name} {flag}: wrote {left} into the working folder")
if len(names) < 20:  # the folder as this test knows it: a wrong path must not pass
    failures.append(f"only {len(names)} executable scripts found under {scripts_dir}, expected at least 20")
print(f"{len(names)} scripts checked")
for f in failures:
    print("FAIL", f)
sys.exit(1 if failures else 0)
