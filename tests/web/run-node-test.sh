#!/bin/sh
# CTest entry for tests/web: runs one test file with Node's test runner, or
# exits 77 (CTest SKIP_RETURN_CODE) when node or node_modules is missing.
cd "$(dirname "$0")" || exit 1
if ! command -v node >/dev/null 2>&1 || [ ! -d node_modules/playwright-core ]; then
    echo "tests/web: node or node_modules missing (run npm ci in tests/web); skipping"
    exit 77
fi
exec node --test "$@"
