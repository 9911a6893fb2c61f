#!/usr/bin/env bash
# Builds the molecule readers' libFuzzer targets with clang into build-fuzz/ and fuzzes each
# for a bounded time, seeded with the shared molecules (their first lines: fuzzing favours
# small inputs), the reader test files and the seeds in tests/fuzz/corpus. Exits non-zero on
# the first finding; libFuzzer leaves the input as build-fuzz/findings/<target>/crash-*.
#   SKINMESH_FUZZ_SECONDS  fuzzing time per target (default 30)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$root/build-fuzz"
shared="${SKINMESH_SHARED_DIR:-$root/../shared}/data/molecules"
seconds="${SKINMESH_FUZZ_SECONDS:-30}"
jobs="$(nproc 2>/dev/null || echo 2)"

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S "$root" -B "$build" -G Ninja -DSKINMESH_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "${launcher[@]}" >/dev/null
cmake --build "$build" -j "$jobs" >/dev/null

# seed_corpus DIR EXTENSION...: the small seeds of those extensions, fresh in DIR.
seed_corpus() {
  local dir="$1"
  shift
  rm -rf "$dir"
  mkdir -p "$dir"
  for extension in "$@"; do
    for file in "$shared"/*."$extension"; do
      [ -f "$file" ] && head -n 100 "$file" >"$dir/shared-$(basename "$file")"
    done
    for file in "$root"/tests/data/io/*."$extension" "$root"/tests/fuzz/corpus/*."$extension"; do
      [ -f "$file" ] && cp "$file" "$dir/"
    done
  done
  return 0
}

corpora="$build/corpus"
seed_corpus "$corpora/pqr" pqr
seed_corpus "$corpora/pdb" pdb
seed_corpus "$corpora/mmcif" cif
seed_corpus "$corpora/xyzr" xyzr
# The gzip target reads .pqr.gz: the PQR seeds compressed, and the truncated .gz test file.
seed_corpus "$corpora/gz" pqr
for file in "$corpora/gz"/*.pqr; do gzip -9 -n "$file"; done
cp "$root"/tests/data/io/*.gz "$corpora/gz/"

export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$root/tests/fuzz/ubsan.supp"
for format in pqr pdb mmcif xyzr gz; do
  findings="$build/findings/$format"
  rm -rf "$findings"
  mkdir -p "$findings"
  echo "fuzz: read_$format for ${seconds} s on $(ls "$corpora/$format" | wc -l) seeds" >&2
  # New inputs go to a scratch corpus so that the seed folders stay as made.
  work="$build/work/$format"
  rm -rf "$work"
  mkdir -p "$work"
  if ! "$build/tests/fuzz/fuzz_read_$format" "$work" "$corpora/$format" -max_total_time="$seconds" -timeout=10 \
       -rss_limit_mb=2048 -max_len=8192 -artifact_prefix="$findings/" -print_final_stats=1 \
       >"$findings/log.txt" 2>&1; then
    tail -n 60 "$findings/log.txt" >&2
    echo "fuzz: read_$format found an input that breaks the reader's contract: $(ls "$findings" | grep -v log.txt)" >&2
    exit 1
  fi
  grep -E "^stat::number_of_executed_units|^Done" "$findings/log.txt" >&2 || true
done
echo "fuzz: no findings" >&2
