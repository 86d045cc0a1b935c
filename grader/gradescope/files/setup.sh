#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder's image (Ubuntu, with
# internet). It installs, each in a virtual environment of its own under /opt/jgrade:
#   /opt/jgrade/venv    the grader: this folder's project and its dependencies
#   /opt/jgrade/kernel  what students' kernels run in: kernel-requirements.txt, nothing of this project
# then bubblewrap when it can, and ends with a check that the grader finds its configuration.
set -euo pipefail
SOURCE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
PREFIX="${JGRADE_PREFIX:-/opt/jgrade}"
export DEBIAN_FRONTEND=noninteractive PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_ROOT_USER_ACTION=ignore

new_enough() { "$1" -c 'import sys; sys.exit(sys.version_info < (3, 11))' >/dev/null 2>&1; }

apt-get update -q
PYTHON=""
for candidate in python3 python3.13 python3.12 python3.11; do
    if command -v "$candidate" >/dev/null 2>&1 && new_enough "$candidate"; then PYTHON="$candidate"; break; fi
done
if [ -z "$PYTHON" ]; then  # Ubuntu 22.04 ships 3.10 as python3, and 3.11 as a package of its own
    apt-get install -y -q python3.11 python3.11-venv
    PYTHON=python3.11
fi
version="$("$PYTHON" -c 'import sys; print("%d.%d" % sys.version_info[:2])')"
apt-get install -y -q "python${version}-venv" >/dev/null 2>&1 || apt-get install -y -q python3-venv >/dev/null 2>&1 || true
command -v prlimit >/dev/null 2>&1 || apt-get install -y -q util-linux >/dev/null 2>&1 || true

"$PYTHON" -m venv "$PREFIX/venv"
"$PREFIX/venv/bin/python" -m pip install -q --upgrade pip
"$PREFIX/venv/bin/python" -m pip install -q "$SOURCE"

"$PYTHON" -m venv "$PREFIX/kernel"
"$PREFIX/kernel/bin/python" -m pip install -q --upgrade pip
"$PREFIX/kernel/bin/python" -m pip install -q -r "$SOURCE/kernel-requirements.txt"

bash "$SOURCE/tools/install-sandbox.sh"  # never fatal: the grader reports what is missing

# The secret, the reference and the grader are for root only; the kernel's environment stays readable.
chmod -R go-rwx "$SOURCE" "$PREFIX/venv"

cd "$SOURCE"
PYTHONPATH="$SOURCE" "$PREFIX/venv/bin/python" -m grader.gradescope check --root "$(dirname "$SOURCE")" \
    --kernel-python "$PREFIX/kernel/bin/python"
