#!/usr/bin/env bash
# Part of the test command: core tests under AddressSanitizer + UndefinedBehaviorSanitizer,
# then each deck parser's libFuzzer target for a bounded time on a seed corpus of real decks,
# and the selection-expression target on a few seed expressions.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
fuzz_seconds=${MW_FUZZ_SECONDS:-60}

# Warnings are enforced by the main (GCC) build; this pass hunts memory and UB errors, so it
# does not stop on clang-only warnings. -O1 with line tables keeps it quick and the traces readable.
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS='-O1 -gline-tables-only -DNDEBUG' -DMW_WERROR=OFF -DMW_SANITIZE=ON -DMW_BUILD_BENCH=OFF -DMW_BUILD_ENGINE=OFF \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DMW_FUZZ=ON
cmake --build build-asan -j"$jobs"
(cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --output-on-failure -j"$jobs" -L core)

models=../shared/models
for fmt in lsdyna radioss nastran abaqus; do
  corpus=build-asan/fuzz-corpus/$fmt
  mkdir -p "$corpus"
  case $fmt in
    lsdyna) src=$models/lsdyna ;;
    radioss) src=$models/radioss ;;
    nastran) src=$models/nastran ;;
    abaqus) src=$models/abaqus ;;
  esac
  # Seeds: the first 16 KiB of each real deck keeps inputs small enough for the fuzzer.
  for f in "$src"/*; do head -c 16384 "$f" > "$corpus/$(basename "$f")"; done
  # Include trees: files cut at "\n@@\n" (main, a.inc, b.inc, ..., sub/g.inc; see fuzz_reader.cpp),
  # with names that climb out, repeat and cycle.
  node=$'       1       0.0       0.0       0.0\n       2       1.0       0.0       0.0\n       3       1.0       1.0       0.0'
  case $fmt in
    lsdyna) printf '%s' $'*KEYWORD\n*INCLUDE\na.inc\n*INCLUDE\n../in/b.inc\n*INCLUDE_PATH\n./sub\n*INCLUDE\ng.inc\n*END\n@@\n*NODE\n'"$node"$'\n@@\n*INCLUDE\na.inc\n*INCLUDE\nsub/../../x\n@@\n@@\n@@\n@@\n@@\n*INCLUDE\n../b.inc\n' ;;
    radioss) printf '%s' $'#RADIOSS STARTER\n/BEGIN\nfuzz\n      2024         0\n#include a.inc\n#include sub/g.inc\n/END\n@@\n/NODE\n'"$node"$'\n@@\n@@\n@@\n@@\n@@\n@@\n#include ../b.inc\n#include ../../x\n' ;;
    nastran) printf '%s' $'BEGIN BULK\nINCLUDE \'a.inc\'\nINCLUDE \'sub/g.inc\'\nENDDATA\n@@\nGRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nGRID,3,,1.,1.,0.\nCTRIA3,1,1,1,2,3\nINCLUDE \'b.inc\'\n@@\nINCLUDE \'a.inc\'\n@@\n@@\n@@\n@@\n@@\nINCLUDE \'../../x\'\n' ;;
    abaqus) printf '%s' $'*HEADING\nfuzz\n*INCLUDE, INPUT=a.inc\n*INCLUDE, INPUT=sub/g.inc\n@@\n*NODE\n1, 0., 0., 0.\n2, 1., 0., 0.\n3, 1., 1., 0.\n*ELEMENT, TYPE=S3, ELSET=E\n1, 1, 2, 3\n*INCLUDE, INPUT=b.inc\n@@\n*INCLUDE, INPUT=a.inc\n@@\n@@\n@@\n@@\n@@\n*INCLUDE, INPUT=../../x\n' ;;
  esac > "$corpus/include-tree-seed"
  echo "Fuzzing the $fmt reader for ${fuzz_seconds}s"
  ./build-asan/tests/fuzz/fuzz_$fmt -max_total_time="$fuzz_seconds" -max_len=32768 -rss_limit_mb=2048 \
    -print_final_stats=1 "$corpus" 2>&1 | tail -n 12
done

# Selection expressions: seeds of each construct (lists, ranges, parts by title, names,
# operators, nesting); the fuzzer grows them into deep and long hostile ones.
corpus=build-asan/fuzz-corpus/select
mkdir -p "$corpus"
i=0
for e in '1-3, 12, part 3' 'part 3 7 except 1200-1300' 'shell 7 or (part 7 and selected)' \
  'part "Rail", part "pillar \xff"' 'not (lasso & locked) \\ 40-90' '!!(1|2+3) and all except none' \
  'n 1 2 - 5, e 3-4, p 3' '((((((1))))))'; do
  printf '%b' "$e" > "$corpus/seed$i"
  i=$((i + 1))
done
echo "Fuzzing selection expressions for ${fuzz_seconds}s"
./build-asan/tests/fuzz/fuzz_select -max_total_time="$fuzz_seconds" -max_len=65536 -rss_limit_mb=2048 \
  -print_final_stats=1 "$corpus" 2>&1 | tail -n 12
