#!/usr/bin/env bash
# Try the newest releases of every dependency, without touching the lock:
# a scratch virtual environment gets aerotail with the newest versions its
# pyproject.toml bounds allow (pip resolves them afresh, ignoring
# requirements.lock), then the fast tests run in it.  An upgrade is then a
# choice made with the result in hand (bash scripts/lock.sh, commit, CI),
# not a surprise on a fresh machine.  Not part of .ci/run.
#
#   bash scripts/check-latest.sh          # the fast tests (no OpenFOAM or Slurm runs)
#   bash scripts/check-latest.sh --all    # the whole suite
#
# It prints the versions that differ from the lock, then pytest's summary,
# and exits with pytest's status.  The scratch environment is removed.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
python=${PYTHON:-python3}

# The fast tests: everything but the files that drive OpenFOAM and Slurm
# for minutes, and the check that the running environment is the locked set
# (this one is the newest releases on purpose).
select=(--ignore=tests/cfd_cases/test_cases.py --ignore=tests/cfd_cases/test_slurm.py
        --deselect=tests/test_lock.py::test_the_installed_packages_are_exactly_the_locked_ones)
case "${1:-}" in
    --all) select=(--deselect=tests/test_lock.py::test_the_installed_packages_are_exactly_the_locked_ones) ;;
    "") ;;
    *) echo "check-latest: unknown argument '$1' (use --all or nothing)" >&2; exit 2 ;;
esac

scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
echo "check-latest: newest releases into $scratch/venv" >&2
"$python" -m venv "$scratch/venv"
"$scratch/venv/bin/python" -m pip install -q --upgrade pip
# The dependencies alone (pyproject.toml's, with the test extra), each at the
# newest release its bound allows; the tests import aerotail from the work
# tree, so nothing is built or installed from it.
mapfile -t wanted < <("$scratch/venv/bin/python" -c '
import tomllib
project = tomllib.load(open("pyproject.toml", "rb"))["project"]
print("\n".join(project["dependencies"] + project["optional-dependencies"]["test"]))')
"$scratch/venv/bin/python" -m pip install -q --upgrade --upgrade-strategy eager "${wanted[@]}"

"$scratch/venv/bin/python" - "$root/requirements.lock" <<'PY'
import re
import sys
from importlib import metadata

locked = {}
for line in open(sys.argv[1]):
    match = re.match(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s\\;]+)", line)
    if match:
        locked[re.sub(r"[-_.]+", "-", match.group(1)).lower()] = match.group(2)
newest = {re.sub(r"[-_.]+", "-", d.metadata["Name"]).lower(): d.version for d in metadata.distributions()}
moved = [f"  {n}: lock {locked[n]}, newest {newest[n]}" for n in sorted(locked.keys() & newest.keys())
         if locked[n] != newest[n]]
added = [f"  {n}=={newest[n]} (not in the lock)" for n in sorted(newest.keys() - locked.keys())
         if n != "aerotail"]
print("check-latest: versions that differ from requirements.lock:" if moved or added
      else "check-latest: the newest releases are the locked ones")
if moved or added:
    print("\n".join(moved + added))
PY

status=0
"$scratch/venv/bin/python" -m pytest -q -n 2 -p no:cacheprovider "${select[@]}" || status=$?
echo "check-latest: pytest exited $status on $(date -u +%Y-%m-%d)"
exit $status
