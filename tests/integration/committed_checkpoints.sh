#!/usr/bin/env bash
# Every run folder committed under bench/checkpoints/ (bench/checkpoints/README.md) still resumes
# with this build: its scene.toml is read, the newest checkpoint matches the scene's identity and
# loads, both servers take its state, and the run ends at once at the time it reached (resuming
# to that time adds no row). A scene-key or checkpoint-format change that would orphan a committed
# run turns this red. Works on copies; the committed folders are left as they are.
set -euo pipefail
src="${CAPSIM_SOURCE_DIR:?}" bin="${CAPSIM_BIN_DIR:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
n=0
for dir in "$src"/bench/checkpoints/*/; do
  [ -f "$dir/scene.toml" ] || continue
  name="$(basename "$dir")"
  cp -r "$dir" "$tmp/$name"
  t="$(python3 -c 'import json, sys; print(repr(json.load(open(sys.argv[1]))["t"]))' "$dir/summary.json")"
  rows="$(wc -l < "$dir/timeseries.csv")"
  if ! timeout 240 "$bin/capsim" resume "$tmp/$name" --t-end "$t" --quiet; then
    echo "committed_checkpoints: bench/checkpoints/$name does not resume (see $tmp/$name/capsim.log):" >&2
    tail -5 "$tmp/$name/capsim.log" >&2 || true
    trap - EXIT
    exit 1
  fi
  status="$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["status"])' "$tmp/$name/summary.json")"
  [ "$status" = completed ] || { echo "committed_checkpoints: $name ended '$status'" >&2; exit 1; }
  [ "$(wc -l < "$tmp/$name/timeseries.csv")" = "$rows" ] || { echo "committed_checkpoints: $name gained rows" >&2; exit 1; }
  echo "bench/checkpoints/$name resumes at t = $t"
  n=$((n + 1))
done
[ "$n" -gt 0 ] || { echo "committed_checkpoints: no run folder under bench/checkpoints" >&2; exit 1; }
