#!/bin/sh
# `skinmesh blocks plan | job | merge`: block jobs run as separate processes, round by round,
# and through scripts/mesh-in-block-jobs.sh, give the file `skinmesh surface` writes with the
# same options, byte for byte; a job run before
# the blocks it reads, a missing or damaged result, a molecule changed since the plan and a
# molecule with no blocks to plan are refused with exit 2 (105 for the last), naming the file,
# and nothing is written.
# Arguments: the skinmesh binary, a protein (2lzt), a scratch folder.
skinmesh=$1 molecule=$2 dir=$3
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$dir" && mkdir -p "$dir" || exit 1
width=30

"$skinmesh" blocks plan "$molecule" "$dir/p" --block-width $width -q > "$dir/plan.out" 2> "$dir/plan.err" ||
  fail "plan: $(cat "$dir/plan.err")"
[ -f "$dir/p/plan.json" ] && [ -f "$dir/p/rounds.txt" ] || fail "plan: no plan.json or rounds.txt"
[ "$(wc -l < "$dir/p/rounds.txt")" -eq 8 ] || fail "rounds.txt has not 8 lines: $(cat "$dir/p/rounds.txt")"
blocks=$(sed -n 's/^  "blocks": \([0-9]*\),$/\1/p' "$dir/p/plan.json")
[ -n "$blocks" ] && [ "$blocks" -ge 8 ] || fail "plan: $blocks blocks, expected at least 8"
[ "$(cat "$dir/p/rounds.txt" | wc -w)" -eq "$blocks" ] || fail "rounds.txt does not list each block once"

# A block of the second round before the first round ran: it names the result it misses.
second=$(sed -n 2p "$dir/p/rounds.txt" | cut -d' ' -f1)
"$skinmesh" blocks job "$dir/p" "$second" -q > /dev/null 2> "$dir/early.err"; rc=$?
[ $rc -eq 2 ] || fail "job $second before round 0: exit $rc, expected 2"
grep -q "block_0.bin.*missing" "$dir/early.err" || fail "job $second before round 0: $(cat "$dir/early.err")"
[ ! -e "$dir/p/block_$second.bin" ] || fail "job $second before round 0 wrote its result"
"$skinmesh" blocks job "$dir/p" "$blocks" -q > /dev/null 2> "$dir/range.err"; rc=$?
[ $rc -eq 105 ] || fail "job $blocks of $blocks: exit $rc, expected 105"

# The rounds in turn, each job a process of its own.
while read -r ids; do
  for k in $ids; do
    "$skinmesh" blocks job "$dir/p" "$k" -q > /dev/null 2> "$dir/job.err" || fail "job $k: $(cat "$dir/job.err")"
  done
done < "$dir/p/rounds.txt"

# A missing or damaged result stops the merge, naming the file; no mesh is written.
mv "$dir/p/block_1.bin" "$dir/block_1.bin"
"$skinmesh" blocks merge "$dir/p" -o "$dir/m.ply" -q > /dev/null 2> "$dir/missing.err"; rc=$?
[ $rc -eq 2 ] || fail "merge without block 1: exit $rc, expected 2"
grep -q "block_1.bin" "$dir/missing.err" || fail "merge without block 1: $(cat "$dir/missing.err")"
head -c 1000 "$dir/block_1.bin" > "$dir/p/block_1.bin"
"$skinmesh" blocks merge "$dir/p" -o "$dir/m.ply" -q > /dev/null 2> "$dir/damaged.err"; rc=$?
[ $rc -eq 2 ] || fail "merge with block 1 cut short: exit $rc, expected 2"
grep -q "block_1.bin.*truncated" "$dir/damaged.err" || fail "merge with block 1 cut short: $(cat "$dir/damaged.err")"
[ ! -e "$dir/m.ply" ] || fail "a failed merge wrote a mesh"
mv "$dir/block_1.bin" "$dir/p/block_1.bin"

# The merge and one process: the same bytes.
"$skinmesh" blocks merge "$dir/p" -o "$dir/m.ply" -q --report "$dir/m.json" > /dev/null 2> "$dir/merge.err" ||
  fail "merge: $(cat "$dir/merge.err")"
"$skinmesh" surface "$molecule" -o "$dir/s.ply" --block-width $width -q > /dev/null 2> "$dir/surface.err" ||
  fail "surface: $(cat "$dir/surface.err")"
cmp -s "$dir/m.ply" "$dir/s.ply" || fail "the merged mesh differs from the one of one process"
grep -q "\"blocks\": $blocks," "$dir/m.json" || fail "the merge's report does not give $blocks blocks"
grep -q '"checks_passed": true' "$dir/m.json" || fail "the merged mesh does not pass its checks"

# The launcher script (two jobs at a time through xargs) writes the same file.
SKINMESH="$skinmesh" JOBS=2 bash "$(dirname "$0")/../scripts/mesh-in-block-jobs.sh" "$molecule" "$dir/l" "$dir/l.ply" \
  --block-width $width > /dev/null 2> "$dir/launcher.err" || fail "launcher: $(cat "$dir/launcher.err")"
cmp -s "$dir/l.ply" "$dir/s.ply" || fail "the launcher's mesh differs from the one of one process"

# A molecule changed since the plan: the job refuses it, naming the plan.
cp "$molecule" "$dir/mol.pqr"
"$skinmesh" blocks plan "$dir/mol.pqr" "$dir/q" --block-width $width -q > /dev/null 2>&1 || fail "plan of the copy"
sed -i '0,/^ATOM/{/^ATOM/d}' "$dir/mol.pqr"
"$skinmesh" blocks job "$dir/q" 0 -q > /dev/null 2> "$dir/changed.err"; rc=$?
[ $rc -eq 2 ] || fail "job on a changed molecule: exit $rc, expected 2"
grep -q "plan.json.*make the plan again" "$dir/changed.err" || fail "job on a changed molecule: $(cat "$dir/changed.err")"

# No blocks to plan at the default width (one triangulation), no plan to merge.
"$skinmesh" blocks plan "$molecule" "$dir/r" -q > /dev/null 2> "$dir/one.err"; rc=$?
[ $rc -eq 105 ] || fail "plan of one block: exit $rc, expected 105"
grep -q "no blocks" "$dir/one.err" || fail "plan of one block: $(cat "$dir/one.err")"
[ ! -e "$dir/r/plan.json" ] || fail "plan of one block wrote a plan"
"$skinmesh" blocks merge "$dir/none" -o "$dir/n.ply" -q > /dev/null 2> "$dir/none.err"; rc=$?
[ $rc -eq 2 ] || fail "merge of no plan: exit $rc, expected 2"
grep -q "plan.json" "$dir/none.err" || fail "merge of no plan: $(cat "$dir/none.err")"
echo "block jobs: $blocks blocks in 8 rounds, the merged mesh is the one-process mesh byte for byte"
