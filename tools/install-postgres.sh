#!/usr/bin/env bash
# Install PostgreSQL's server programs (initdb, postgres) from Debian, which the service's tests
# start a throwaway cluster with (`jgrade serve --database postgresql://...`; tests/service/conftest.py).
# Never fatal: without them the PostgreSQL tests are skipped, and say why.
set -u
have_postgres() {
    command -v initdb >/dev/null 2>&1 && return 0
    ls /usr/lib/postgresql/*/bin/initdb >/dev/null 2>&1
}
if have_postgres; then
    exit 0
fi
if [ "$(id -u)" != "0" ]; then
    echo "WARNING: PostgreSQL is not installed and this is not root; ask an administrator for 'apt-get install postgresql' (the service's PostgreSQL tests are skipped without it)." >&2
    exit 0
fi
if command -v apt-get >/dev/null 2>&1; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y -q --no-install-recommends postgresql >/dev/null 2>&1 || { apt-get update -q >/dev/null 2>&1 && apt-get install -y -q --no-install-recommends postgresql >/dev/null 2>&1; }
fi
have_postgres || echo "WARNING: could not install PostgreSQL; the service's PostgreSQL tests will be skipped." >&2
exit 0
