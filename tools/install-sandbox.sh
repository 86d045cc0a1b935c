#!/usr/bin/env bash
# Install what isolates students' kernels: Debian's bubblewrap (and util-linux's prlimit and
# setpriv, present on Debian already). Never fatal: the grader reports what is missing.
set -u
if command -v bwrap >/dev/null 2>&1; then
    exit 0
fi
if [ "$(id -u)" != "0" ]; then
    echo "WARNING: bubblewrap is not installed and this is not root; ask an administrator for 'apt-get install bubblewrap'." >&2
    exit 0
fi
if command -v apt-get >/dev/null 2>&1; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y -q bubblewrap >/dev/null 2>&1 || { apt-get update -q >/dev/null 2>&1 && apt-get install -y -q bubblewrap >/dev/null 2>&1; }
fi
command -v bwrap >/dev/null 2>&1 || echo "WARNING: could not install bubblewrap; kernels will run without a sandbox." >&2
exit 0
