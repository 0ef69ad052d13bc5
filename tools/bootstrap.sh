#!/usr/bin/env bash
# One entry point for a fresh Debian 12 machine:
#   bash tools/bootstrap.sh demo   install what is missing, build, run the main job on the bundled sample:
#                                  the editor on it when a display is there ($DISPLAY or
#                                  $WAYLAND_DISPLAY and the window opens), else the headless
#                                  demonstration (MW_DEMO=headless forces that one)
#   bash tools/bootstrap.sh test   install what is missing, build, run every test (what CI runs)
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-demo}
jobs=$(nproc)

# 1. Debian packages (one list: tools/debian-packages.txt); only what is missing is installed.
mapfile -t pkgs < <(grep -v '^\s*#' tools/debian-packages.txt | grep -v '^\s*$')
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "Installing Debian packages: ${missing[*]}"
  SUDO=; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# 2. Configure and build (Release, warnings as errors).
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DMW_WERROR=ON
cmake --build build -j"$jobs"

case "$mode" in
  demo)
    # The bundled sample: a generated crash-style assembly (rail, B-pillar panel, overlapping
    # flange part), then the same assembly with noise.
    out=build/sample
    mkdir -p "$out"
    mw=./build/editor/meshwright
    $mw generate --preset sample -o "$out/sample.k"
    $mw generate --preset sample --noise 0.3 -o "$out/sample-noisy.k"
    # With a display, the editor on the noisy sample beside the clean one (relax it with R or
    # the relaxation panel, drag the manipulator, save with Ctrl+S). Its exit status 2 means
    # it could not open its window (no X server behind $DISPLAY, no Vulkan, a Wayland-only
    # session without GLFW's Wayland build): then the headless demonstration below runs.
    editor=./build/editor/meshwright-editor
    if [ "${MW_DEMO:-}" != headless ] && { [ -n "${DISPLAY:-}" ] || [ -n "${WAYLAND_DISPLAY:-}" ]; } && [ -x "$editor" ]; then
      echo "opening the editor on $out/sample-noisy.k (reference: $out/sample.k); close the window to end"
      rm -f "$out/sample-noisy.k.mwjournal"  # a journal from an earlier demo would be offered for recovery
      rc=0
      "$editor" "$out/sample-noisy.k" --reference "$out/sample.k" --recover no || rc=$?
      if [ "$rc" -ne 2 ]; then exit "$rc"; fi
      echo "the editor could not open a window: the headless demonstration instead"
    fi
    # Headless: check it, relax it back into shape keeping surface, creases and borders, check
    # again and render the pictures.
    $mw info "$out/sample.k"
    $mw convert "$out/sample.k" "$out/sample.inp"
    $mw check "$out/sample-noisy.k" --worst 5 || true
    $mw relax "$out/sample-noisy.k" --report "$out/relax-report.json" -o "$out/sample-relaxed.k"
    $mw check "$out/sample-relaxed.k" --worst 5 || true
    $mw render "$out/sample-noisy.k" --glyphs -o "$out/noisy-glyphs.png"
    $mw render "$out/sample-relaxed.k" --field distance --reference "$out/sample.k" -o "$out/relaxed-distance.png"
    echo "pictures: $out/noisy-glyphs.png $out/relaxed-distance.png"
    echo "edited deck: $out/sample-relaxed.k (relaxed from $out/sample-noisy.k; report $out/relax-report.json)"
    ;;
  test)
    (cd build && ctest --output-on-failure -j"$jobs")
    # Sanitizer pass over the core tests (ASan + UBSan), then bounded fuzzing of every deck parser.
    bash tools/sanitize-and-fuzz.sh
    ;;
  *)
    echo "usage: bash tools/bootstrap.sh demo|test" >&2
    exit 2
    ;;
esac
