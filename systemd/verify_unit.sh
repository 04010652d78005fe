#!/usr/bin/env bash
# systemd-analyze verify of standd.service with ExecStart pointed at the built binary.
# Fails on any diagnostic line about the unit (verify exits 0 on some warnings).
set -euo pipefail
analyze=$1 unit=$2 binary=$3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
sed "s|^ExecStart=/usr/sbin/standd|ExecStart=$binary|" "$unit" >"$dir/standd.service"
out=$("$analyze" verify "$dir/standd.service" 2>&1) || { echo "$out"; exit 1; }
# Only lines about our unit count (a container may lack other units' binaries).
if grep -E "standd\.service" <<<"$out" | grep -v "Documentation"; then exit 1; fi
echo "systemd-analyze verify: clean"
