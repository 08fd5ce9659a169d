#!/bin/sh
# check_unit_security.sh UNIT_FILE [INSTANCE]
# Fails when the unit's systemd-analyze security exposure is above 2.0. A template
# (name@.service) is scored as the instance INSTANCE, through a symlink named like one.
# systemd-analyze missing: skips (77), but fails under CI=true (the tool belongs there).
unit="$1"
instance="$2"
if ! command -v systemd-analyze >/dev/null 2>&1; then
  if [ "${CI:-}" = "true" ]; then
    echo "FAIL: systemd-analyze not found (CI=true: a missing tool fails the test; tools/setup installs systemd)"
    exit 1
  fi
  echo "SKIP: systemd-analyze not found"
  exit 77
fi
if [ -n "$instance" ]; then
  dir=$(mktemp -d) || exit 1
  trap 'rm -rf "$dir"' EXIT
  name=$(basename "$unit" | sed "s/@\.service\$/@$instance.service/")
  ln -s "$(readlink -f "$unit")" "$dir/$name"
  unit="$dir/$name"
fi
systemd-analyze security --offline=true --threshold=20 "$unit"
