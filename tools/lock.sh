#!/usr/bin/env bash
# `make lock`: write the pinned environments, from what pyproject.toml, requirements/build.in and
# kernel-requirements.txt allow (`make lock` installs the uv it runs with; nothing else needs uv).
#
#   requirements/grader.lock      .venv and the Dask workers: the grader with its test, lab,
#                                 cluster and service extras, and pip and setuptools, which install and build it
#   requirements/autograder.lock  Gradescope's grader: the same pins, without the extras
#   requirements/kernel.lock      .venv-kernel and Gradescope's kernel: the same pins of the
#                                 libraries it shares with the grader (numpy, sympy, ...)
#
# Each pins every package, with the hashes of every file PyPI publishes of that version, for
# Python 3.11 on Linux; a lock resolved for aarch64 must come out the same as for x86_64, so one
# lock installs on both (checked below). The newest releases the bounds allow, unless `--keep`:
# then every pin the inputs still allow stays (after adding a dependency, say).
set -euo pipefail
cd "$(dirname "$0")/.."
UV="${UV:?set UV to the uv to lock with}"
upgrade=(--upgrade)
if [ "${1:-}" = "--keep" ]; then upgrade=(); fi

compile() {
    "$UV" pip compile --quiet --generate-hashes --python-version 3.11 --custom-compile-command "make lock" "$@"
}
grader_inputs=(pyproject.toml requirements/build.in --extra test --extra lab --extra cluster --extra service)
autograder_inputs=(pyproject.toml requirements/build.in -c requirements/grader.lock)
kernel_inputs=(kernel-requirements.txt -c requirements/grader.lock)

x86=(--python-platform x86_64-unknown-linux-gnu)
compile "${x86[@]}" "${upgrade[@]}" "${grader_inputs[@]}" -o requirements/grader.lock
compile "${x86[@]}" "${upgrade[@]}" "${autograder_inputs[@]}" -o requirements/autograder.lock
compile "${x86[@]}" "${upgrade[@]}" "${kernel_inputs[@]}" -o requirements/kernel.lock

# The same inputs for aarch64, starting from the pins just written: any difference means a
# package resolves otherwise there, and one lock would not serve both.
check="$(mktemp -d)"
trap 'rm -rf "$check"' EXIT
for lock in grader autograder kernel; do
    cp "requirements/$lock.lock" "$check/$lock.lock"
    inputs="${lock}_inputs[@]"
    compile --python-platform aarch64-unknown-linux-gnu "${!inputs}" -o "$check/$lock.lock"
    if ! cmp -s "requirements/$lock.lock" "$check/$lock.lock"; then
        diff -u "requirements/$lock.lock" "$check/$lock.lock" >&2 || true
        echo "make lock: requirements/$lock.lock resolves otherwise on aarch64 (above); pin the package that differs" >&2
        exit 1
    fi
done
echo "wrote requirements/grader.lock, requirements/autograder.lock and requirements/kernel.lock"
