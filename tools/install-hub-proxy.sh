#!/usr/bin/env bash
# Install JupyterHub's own proxy, configurable-http-proxy, at the version pinned by
# tools/hub-proxy/package-lock.json (every file checked against its hash: `npm ci`), into
# .venv/hub-proxy/ (out of the work tree, gone with `make clean`). tests/service/test_hub.py starts
# a real JupyterHub with it. Needs Node.js 20 or newer and npm (Debian's, installed here when
# missing and this is root). Never fatal: without it the Hub test is skipped, and says why.
set -u
here="$(cd "$(dirname "$0")" && pwd)"
dest="${1:-$here/../.venv/hub-proxy}"
node_ok() {
    command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1 || return 1
    [ "$(node -p 'process.versions.node.split(".")[0]' 2>/dev/null || echo 0)" -ge 20 ]
}
if ! node_ok && [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y -q --no-install-recommends nodejs npm >/dev/null 2>&1 || { apt-get update -q >/dev/null 2>&1 && apt-get install -y -q --no-install-recommends nodejs npm >/dev/null 2>&1; }
fi
if ! node_ok; then
    echo "WARNING: Node.js 20 or newer and npm are not installed; JupyterHub's proxy is not installed and the JupyterHub test (tests/service/test_hub.py) will be skipped." >&2
    exit 0
fi
mkdir -p "$dest" || exit 0
cp "$here/hub-proxy/package.json" "$here/hub-proxy/package-lock.json" "$dest/" || exit 0
if ! (cd "$dest" && npm ci --omit=dev --no-audit --no-fund --loglevel=error >/dev/null); then
    echo "WARNING: npm ci of tools/hub-proxy failed; the JupyterHub test (tests/service/test_hub.py) will be skipped." >&2
    exit 0
fi
"$dest/node_modules/.bin/configurable-http-proxy" --version >/dev/null 2>&1 || echo "WARNING: the installed configurable-http-proxy does not start; the JupyterHub test will be skipped." >&2
exit 0
