#!/usr/bin/env bash
# systemd-analyze verify of standd.service(.in) with ExecStart pointed at the built binary and
# the install-time @…@ paths filled in as a /usr install would; the man page named in
# Documentation= is dropped (a build tree has none installed, and verify runs man on it).
# Fails on any diagnostic line about the unit (verify exits 0 on some warnings).
set -euo pipefail
analyze=$1 unit=$2 binary=$3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
sed -e "s|^ExecStart=[^ ]*/standd |ExecStart=$binary |" \
    -e "s|@CALSTAND_DOCDIR@|/usr/share/doc/calstand|g" \
    -e "s|man:standd(8) ||" "$unit" >"$dir/standd.service"
if grep -n "@[A-Z_]*@" "$dir/standd.service"; then echo "unfilled placeholder"; exit 1; fi
out=$("$analyze" verify "$dir/standd.service" 2>&1) || { echo "$out"; exit 1; }
# Only lines about our unit count (a container may lack other units' binaries).
if grep -E "standd\.service" <<<"$out" | grep -v "Documentation"; then exit 1; fi
echo "systemd-analyze verify: clean"
