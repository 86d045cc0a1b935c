#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder's image (Ubuntu, with
# internet). It installs, each in a virtual environment of its own under /opt/jgrade and from
# the locks this zip carries (the versions the instructor grades with, each file checked
# against its hash, nothing unpinned):
#   /opt/jgrade/venv    the grader: requirements/autograder.lock, then this folder's project alone
#   /opt/jgrade/kernel  what students' kernels run in: requirements/kernel.lock, nothing of this project
# then bubblewrap when it can, and ends with a check that the grader finds its configuration
# (it prints the kernel's Python, numpy, SymPy and matplotlib versions).
set -euo pipefail
SOURCE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
PREFIX="${JGRADE_PREFIX:-/opt/jgrade}"
export DEBIAN_FRONTEND=noninteractive PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_ROOT_USER_ACTION=ignore

new_enough() { "$1" -c 'import sys; sys.exit(sys.version_info < (3, 11))' >/dev/null 2>&1; }

apt-get update -q
# The locks are made for Python 3.11: Ubuntu 22.04 ships 3.10 as python3, and 3.11 as a package of its own.
PYTHON=""
if command -v python3.11 >/dev/null 2>&1 || apt-get install -y -q python3.11 python3.11-venv; then
    PYTHON=python3.11
else
    for candidate in python3 python3.13 python3.12; do
        if command -v "$candidate" >/dev/null 2>&1 && new_enough "$candidate"; then PYTHON="$candidate"; break; fi
    done
    [ -n "$PYTHON" ] || { echo "setup.sh: no Python 3.11 or newer could be found or installed" >&2; exit 1; }
    echo "WARNING: no Python 3.11 here; the locks were made for 3.11 and are installed with $PYTHON" >&2
fi
version="$("$PYTHON" -c 'import sys; print("%d.%d" % sys.version_info[:2])')"
apt-get install -y -q "python${version}-venv" >/dev/null 2>&1 || apt-get install -y -q python3-venv >/dev/null 2>&1 || true
command -v prlimit >/dev/null 2>&1 || apt-get install -y -q util-linux >/dev/null 2>&1 || true

"$PYTHON" -m venv "$PREFIX/venv"
"$PREFIX/venv/bin/python" -m pip install -q --require-hashes -r "$SOURCE/requirements/autograder.lock"
"$PREFIX/venv/bin/python" -m pip install -q --no-build-isolation --no-deps "$SOURCE"  # built by the lock's setuptools

# Installed by the grader's pip (the lock's), whatever pip this Python's venv module bundles.
"$PYTHON" -m venv --without-pip "$PREFIX/kernel"
"$PREFIX/venv/bin/python" -m pip --python "$PREFIX/kernel/bin/python" install -q --require-hashes \
    -r "$SOURCE/requirements/kernel.lock"

bash "$SOURCE/tools/install-sandbox.sh"  # never fatal: the grader reports what is missing

# The secret, the reference and the grader are for root only; the kernel's environment stays readable.
chmod -R go-rwx "$SOURCE" "$PREFIX/venv"

cd "$SOURCE"
PYTHONPATH="$SOURCE" "$PREFIX/venv/bin/python" -m grader.gradescope check --root "$(dirname "$SOURCE")" \
    --kernel-python "$PREFIX/kernel/bin/python"
