#!/usr/bin/env bash
# The editor's responsiveness at scale (issue #16, "Performance"), measured with an input replay
# and the frame-time log (docs/editor-replay.md) in the real editor under Xvfb with lavapipe:
#
#   1. load to the first frame: process start to the end of frame 0 (read and check the deck,
#      open the window, upload, draw)                                          goal <= 1.5 s
#   2. frame time while dragging the manipulator's arrow with a 50,000-node selection:
#      the frames marked "move preview" (median and worst)                     goal <= 100 ms
#   3. release to the updated model (no relaxation): the frame marked
#      "release:left model" (the step applied, the quality updated, moved nodes uploaded, drawn)
#                                                                              goal <= 0.2 s
#
# Usage: bench/editor/replay_perf.sh [BUILD_DIR] [ELEMENTS] [OUT_DIR]
#   defaults: build, 1e6, build/bench-replay. Needs xvfb-run and Mesa's lavapipe; builds nothing
#   (ninja -C build meshwright meshwright-editor first). The deck is `meshwright generate
#   --preset assembly --elements N --noise 0.3` (what bench/render/bench_drag_preview.cpp uses);
#   the selection is the 50,000 node labels around the middle one (labels are 1..N there), the
#   manipulator locked on the middle node, relax on release off, the arrow dragged 30 pixels in
#   20 steps. The frame log and the editor's output stay in OUT_DIR.
set -euo pipefail
build=${1:-build}
elements=${2:-1e6}
out=${3:-$build/bench-replay}
mw=$build/editor/meshwright
editor=$build/editor/meshwright-editor
icd=${MW_LVP_ICD:-/usr/share/vulkan/icd.d/lvp_icd.x86_64.json}
for f in "$mw" "$editor"; do
  [ -x "$f" ] || { echo "error: $f not built (ninja -C $build meshwright meshwright-editor)" >&2; exit 2; }
done
command -v xvfb-run > /dev/null || { echo "error: xvfb-run not installed" >&2; exit 2; }
mkdir -p "$out"
deck=$out/assembly.k
"$mw" generate --preset assembly --elements "$elements" --noise 0.3 -o "$deck" | head -1
rm -f "$deck.mwjournal"
nodes=$(awk '/^\*NODE/{n=1;next} /^\*/{n=0} n && !/^\$/{c++} END{print c}' "$deck")
mid=$((nodes / 2))
lo=$((mid - 25000 > 1 ? mid - 25000 : 1))
hi=$((lo + 49999 < nodes ? lo + 49999 : nodes))
cat > "$out/drag.replay" << EOF
# bench/editor/replay_perf.sh: a 50,000-node selection dragged by the arrow, released, quit
f2 action "select-expr:$lo-$hi"
+1 action lock:$mid
+1 action relax-on-release:off
+2 drag left arrow by 0 -30 steps 20
+4 quit
EOF
VK_ICD_FILENAMES=$icd xvfb-run -a -s '-screen 0 1400x820x24' "$editor" "$deck" --recover no \
  --replay "$out/drag.replay" --frame-log "$out/frames.txt" > "$out/editor.log" 2>&1 || {
  echo "error: the editor failed (rc $?); see $out/editor.log" >&2
  tail -5 "$out/editor.log" >&2
  exit 2
}
grep -E "dragging the arrow|status: deformed" "$out/editor.log" | sed 's/^replay line [0-9]*: //' | head -2
cpus=$(nproc)
load=$(cut -d' ' -f1 /proc/loadavg)
awk -v cpus="$cpus" -v elements="$elements" -v loadavg="$load" '
  function median(a, n,   i, j, v) {
    for (i = 2; i <= n; ++i) { v = a[i]; for (j = i - 1; j >= 1 && a[j] > v; --j) a[j + 1] = a[j]; a[j + 1] = v }
    return n == 0 ? 0 : n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
  }
  $1 != "frame" { next }
  / first/ { load = $3 + $4; load_cpu = $5 }
  / move preview/ { d[++n] = $4; c[n] = $5; if ($4 > worst) worst = $4 }
  / release:left/ && / model/ { release = $4; release_cpu = $5 }
  # Frames with no mark: before the selection (frame 1) and with it shown (after the release).
  NF == 5 && $2 == 1 { idle0 = $4; idle0_cpu = $5 }
  NF == 5 && release != "" { idle[++k] = $4; idlec[k] = $5 }
  END {
    if (n == 0 || release == "") { print "error: no drag or release frames in the log" > "/dev/stderr"; exit 2 }
    printf "editor on lavapipe, %s elements; %d CPU cores, load average %s when it ended (others compiling)\n", elements, cpus, loadavg
    printf "                                 wall (ms)   process CPU (ms)   goal\n"
    printf "  load to first frame           %8.0f        %8.0f       <= 1500 (CPU: frame 0 only)\n", load, load_cpu
    printf "  drag frame, 50,000 nodes      %8.1f        %8.1f       <= 100 (median of %d; worst wall %.1f)\n", median(d, n), median(c, n), n, worst
    printf "  release to updated model      %8.1f        %8.1f       <= 200\n", release, release_cpu
    printf "  idle frame, nothing selected  %8.1f        %8.1f\n", idle0, idle0_cpu
    printf "  idle frame, 50,000 selected   %8.1f        %8.1f       (median of %d)\n", median(idle, k), median(idlec, k), k
  }' "$out/frames.txt"
