#!/usr/bin/env bash
# Install the browser the class report's test looks at the page with: Debian's chromium, run
# headless. Never fatal: without it that one test is skipped, and says why.
set -u
if command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1; then
    exit 0
fi
if [ "$(id -u)" != "0" ]; then
    echo "WARNING: chromium is not installed and this is not root; ask an administrator for 'apt-get install chromium' (the report's browser test is skipped without it)." >&2
    exit 0
fi
if command -v apt-get >/dev/null 2>&1; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y -q --no-install-recommends chromium >/dev/null 2>&1 || { apt-get update -q >/dev/null 2>&1 && apt-get install -y -q --no-install-recommends chromium >/dev/null 2>&1; }
fi
command -v chromium >/dev/null 2>&1 || echo "WARNING: could not install chromium; the report's browser test will be skipped." >&2
exit 0
