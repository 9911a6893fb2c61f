#!/bin/sh
# Exit codes of `skinmesh surface`. Arguments: the skinmesh binary, tests/data, a small PQR
# molecule, a scratch folder.
skinmesh=$1 data=$2 molecule=$3 dir=$4
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$dir" && mkdir -p "$dir" || exit 1

# A degenerate input that once gave a mesh with a hole and exit 0: a sound mesh now, exit 0.
grep -v '^#' "$data/degenerate/five_atom_zigzag.xyzr" > "$dir/zigzag.xyzr"
"$skinmesh" surface "$dir/zigzag.xyzr" -o "$dir/zigzag.off" -q > /dev/null; rc=$?
[ $rc -eq 0 ] || fail "zig-zag: exit $rc, expected 0"
[ -s "$dir/zigzag.off" ] || fail "zig-zag: no mesh written"

# Coordinates beyond the precision bound: exit 2 at once, naming the file, nothing written.
printf '0 0 0 1\n1e7 0 0 1\n' > "$dir/far.xyzr"
"$skinmesh" surface "$dir/far.xyzr" -o "$dir/far.off" -q > /dev/null 2> "$dir/far.err"; rc=$?
[ $rc -eq 2 ] || fail "far atoms: exit $rc, expected 2"
grep -q "far.xyzr" "$dir/far.err" || fail "far atoms: the message does not name the file: $(cat "$dir/far.err")"
grep -q "precision bound" "$dir/far.err" || fail "far atoms: the message does not give the bound: $(cat "$dir/far.err")"
[ ! -e "$dir/far.off" ] || fail "far atoms: a mesh was written"

# Shrink 0.3 lies outside the mesher's guarantee (rho is 1-Lipschitz for s = 1/2 only) and its
# mesh fails the checks: exit 4, no mesh under the asked name ...
"$skinmesh" surface "$molecule" --shrink 0.3 --no-self-intersection-check -o "$dir/s03.off" -q \
  --report "$dir/s03.json" > /dev/null 2> "$dir/s03.err"; rc=$?
[ $rc -eq 4 ] || fail "shrink 0.3: exit $rc, expected 4"
[ ! -e "$dir/s03.off" ] && [ ! -e "$dir/s03.failed.off" ] || fail "shrink 0.3: a failed mesh was written"
grep -q '"checks_passed": false' "$dir/s03.json" || fail "shrink 0.3: the report does not say the checks failed"
# ... and with --keep-failed it is kept as NAME.failed.EXT, the report naming that file.
"$skinmesh" surface "$molecule" --shrink 0.3 --no-self-intersection-check -o "$dir/s03.off" -q --keep-failed \
  --report "$dir/s03.json" > /dev/null 2> "$dir/s03.err"; rc=$?
[ $rc -eq 4 ] || fail "shrink 0.3 --keep-failed: exit $rc, expected 4"
[ -s "$dir/s03.failed.off" ] || fail "shrink 0.3 --keep-failed: no s03.failed.off"
[ ! -e "$dir/s03.off" ] || fail "shrink 0.3 --keep-failed: written under the asked name"
grep -q '"mesh_file": ".*s03.failed.off"' "$dir/s03.json" || fail "shrink 0.3 --keep-failed: the report does not name the failed file"
echo "all exit codes as documented"
