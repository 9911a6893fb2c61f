#!/bin/sh
# `skinmesh surface -o NAME.pvtp [--pieces N]`: the index and N pieces (default 8) in
# NAME_pieces/, slabs of equal triangle counts that add up to the mesh; --pieces with another
# format, or out of range, is refused with exit 105 and nothing is written.
# Arguments: the skinmesh binary, a small PQR molecule, a scratch folder.
skinmesh=$1 molecule=$2 dir=$3
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$dir" && mkdir -p "$dir" || exit 1

"$skinmesh" surface "$molecule" -o "$dir/g.pvtp" --pieces 3 -q --report "$dir/g.json" > /dev/null 2> "$dir/g.err"; rc=$?
[ $rc -eq 0 ] || fail "--pieces 3: exit $rc, expected 0: $(cat "$dir/g.err")"
[ "$(ls "$dir/g_pieces" | tr '\n' ' ')" = "g_0.vtp g_1.vtp g_2.vtp " ] || fail "--pieces 3: pieces $(ls "$dir/g_pieces")"
[ "$(grep -c '<Piece Source="g_pieces/g_[0-2].vtp"/>' "$dir/g.pvtp")" -eq 3 ] ||
  fail "--pieces 3: the index does not name the three pieces: $(cat "$dir/g.pvtp")"
grep -q '"pieces": 3' "$dir/g.json" || fail "--pieces 3: the report does not give the pieces"
grep -q '"mesh_file": ".*g.pvtp"' "$dir/g.json" || fail "--pieces 3: the report does not name the index"

# Every piece holds a third of the triangles, give or take one, and together all of them.
total=$(sed -n 's/^  "triangles": \([0-9]*\),$/\1/p' "$dir/g.json")
[ -n "$total" ] && [ "$total" -gt 0 ] || fail "no triangle count in the report"
sum=0
for k in 0 1 2; do
  n=$(sed -n 's/.*NumberOfPolys="\([0-9]*\)".*/\1/p' "$dir/g_pieces/g_$k.vtp")
  [ -n "$n" ] || fail "piece $k: no NumberOfPolys"
  [ $((3 * n - total)) -le 3 ] && [ $((total - 3 * n)) -le 3 ] || fail "piece $k: $n of $total triangles"
  sum=$((sum + n))
done
[ $sum -eq "$total" ] || fail "the pieces hold $sum triangles, the mesh $total"

# Without --pieces a .pvtp has 8.
"$skinmesh" surface "$molecule" -o "$dir/d.pvtp" -q > /dev/null 2> "$dir/d.err" || fail "default pieces: $(cat "$dir/d.err")"
[ "$(ls "$dir/d_pieces" | wc -l)" -eq 8 ] || fail "default pieces: $(ls "$dir/d_pieces")"

# --pieces with a format that is written whole: refused before any work, naming the option.
"$skinmesh" surface "$molecule" -o "$dir/g.off" --pieces 3 -q > /dev/null 2> "$dir/off.err"; rc=$?
[ $rc -eq 105 ] || fail "--pieces with .off: exit $rc, expected 105"
grep -q -- "--pieces" "$dir/off.err" || fail "--pieces with .off: the message does not name the option: $(cat "$dir/off.err")"
[ ! -e "$dir/g.off" ] || fail "--pieces with .off: a mesh was written"
for bad in 0 -2 100001; do
  "$skinmesh" surface "$molecule" -o "$dir/b.pvtp" --pieces "$bad" -q > /dev/null 2> "$dir/bad.err"; rc=$?
  [ $rc -eq 105 ] || fail "--pieces $bad: exit $rc, expected 105"
done
[ ! -e "$dir/b.pvtp" ] && [ ! -e "$dir/b_pieces" ] || fail "a refused --pieces wrote files"
echo "pieces as documented"
