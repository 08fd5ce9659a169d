#!/bin/sh
# Fails when the unit's systemd-analyze security exposure is above 2.0. Without
# systemd-analyze it skips (77), except under CI=true, where a missing tool fails the test.
unit="$1"
if ! command -v systemd-analyze >/dev/null 2>&1; then
  if [ "${CI:-}" = "true" ]; then
    echo "FAIL: systemd-analyze not found (CI=true: a missing tool fails the test)"
    exit 1
  fi
  echo "SKIP: systemd-analyze not found"
  exit 77
fi
exec systemd-analyze security --offline=true --threshold=20 "$unit"
