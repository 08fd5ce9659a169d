#!/usr/bin/env bash
# Runs a node check of tests/browser (ctest's entry point): without node or its modules the
# test is skipped (exit 77), except under CI=true, where it fails.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
missing() {
  echo "tests/browser: $1" >&2
  if [[ ${CI:-} == true ]]; then exit 1; fi
  exit 77
}
command -v node >/dev/null || missing "node is not installed"
[[ -d $here/node_modules/puppeteer-core ]] || missing "puppeteer-core is not installed (run tools/setup-browser-tests)"
exec node "$here/$1" "${@:2}"
