#!/bin/sh
# Fails when the unit's systemd-analyze security exposure is above 2.0; skips (77) when
# systemd-analyze is not installed.
unit="$1"
if ! command -v systemd-analyze >/dev/null 2>&1; then
  echo "SKIP: systemd-analyze not found"
  exit 77
fi
exec systemd-analyze security --offline=true --threshold=20 "$unit"
