#!/bin/sh
# Exit code 4 of `skinmesh volume` and --keep-failed. Arguments: the skinmesh binary, a
# one-atom PQR molecule, a scratch folder.
#
# TetGen's coplanarity tolerance raised to 0.01 (-T0.01, through --tetgen-switches) makes it
# treat the small sphere's nearly coplanar surface triangles as coplanar, so the molecular
# surface is not kept: a real run whose mesh fails its own check, in about a second.
skinmesh=$1 molecule=$2 dir=$3
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$dir" && mkdir -p "$dir" || exit 1
# Every file in the folder (temporaries are hidden: .NAME.PID.N.tmp), one a line, sorted.
files() { (cd "$dir/$1" && ls -A | sort | tr '\n' ' '); }

# The same run without the switch is sound: exit 0, the mesh under the asked names.
mkdir "$dir/ok"
"$skinmesh" volume "$molecule" --backend tetgen -o "$dir/ok/v.vtu" -q --report "$dir/ok/v.json" > /dev/null \
  2> "$dir/ok.err"; rc=$?
[ $rc -eq 0 ] || fail "sound run: exit $rc, expected 0: $(cat "$dir/ok.err")"
[ "$(files ok)" = "v.boundary.vtp v.json v.vtu " ] || fail "sound run: files $(files ok)"
grep -q '"checks_passed": true' "$dir/ok/v.json" || fail "sound run: the report does not say the checks passed"
# The report's input: the options as given and what was read, as every command reports it;
# the surface mesher's options are among the options, not the input.
sed -n '/^  "input": {/,/^  }/p' "$dir/ok/v.json" > "$dir/ok.input"
sed -n '/^  "options": {/,/^  }/p' "$dir/ok/v.json" > "$dir/ok.options"
for field in '"path": ".*born-ion.pqr"' '"format": "pqr"' '"format_option": ""' '"atoms": 1,' \
             '"keep_water": false' '"model": 1,' '"probe": 1.4' '"shrink": 0.5'; do
  grep -q "^    $field" "$dir/ok.input" || fail "sound run: the report's input lacks $field"
done
! grep -q '"mesher"' "$dir/ok.input" || fail "sound run: the report's input holds the mesher's options"
grep -q '^    "mesher": {' "$dir/ok.options" || fail "sound run: the report's options lack the mesher's"

# The failing run: exit 4, the check named, nothing written but the report, no temporaries.
mkdir "$dir/failed"
"$skinmesh" volume "$molecule" --backend tetgen --tetgen-switches T0.01 -o "$dir/failed/v.vtu" -q \
  --report "$dir/failed/v.json" > /dev/null 2> "$dir/failed.err"; rc=$?
[ $rc -eq 4 ] || fail "failed checks: exit $rc, expected 4: $(cat "$dir/failed.err")"
grep -q "molecular surface is not kept exactly" "$dir/failed.err" || fail "failed checks: the check is not named: $(cat "$dir/failed.err")"
grep -q "not written (--keep-failed" "$dir/failed.err" || fail "failed checks: stderr does not say the mesh was not written"
[ "$(files failed)" = "v.json " ] || fail "failed checks: files $(files failed), expected only the report"
grep -q '"checks_passed": false' "$dir/failed/v.json" || fail "failed checks: the report does not say the checks failed"
grep -q '"outputs": \[\]' "$dir/failed/v.json" || fail "failed checks: the report lists outputs"
grep -q '"failed_checks": \[$' "$dir/failed/v.json" || fail "failed checks: the report lists no failed check"

# With --keep-failed: still exit 4, the mesh written as NAME.failed.EXT (the boundary file
# too) and nothing under the asked names; the report names the files it wrote.
mkdir "$dir/kept"
"$skinmesh" volume "$molecule" --backend tetgen --tetgen-switches T0.01 -o "$dir/kept/v.vtu" -q --keep-failed \
  --report "$dir/kept/v.json" > /dev/null 2> "$dir/kept.err"; rc=$?
[ $rc -eq 4 ] || fail "--keep-failed: exit $rc, expected 4: $(cat "$dir/kept.err")"
grep -q "written as NAME.failed.EXT" "$dir/kept.err" || fail "--keep-failed: stderr does not say where it was written"
[ "$(files kept)" = "v.failed.boundary.vtp v.failed.vtu v.json " ] || fail "--keep-failed: files $(files kept)"
[ -s "$dir/kept/v.failed.vtu" ] && [ -s "$dir/kept/v.failed.boundary.vtp" ] || fail "--keep-failed: an empty file"
grep -q '"checks_passed": false' "$dir/kept/v.json" || fail "--keep-failed: the report does not say the checks failed"
grep -q '"[^"]*kept/v.failed.vtu"' "$dir/kept/v.json" || fail "--keep-failed: the report does not name v.failed.vtu"
echo "volume exit codes as documented"
