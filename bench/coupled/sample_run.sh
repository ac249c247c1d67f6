#!/usr/bin/env bash
# Sample a running `capsim run` once a minute: clock, load average, t and step of its newest
# progress line, CPU seconds (user + system, all threads, from /proc) and resident memory of
# capsim and of the two servers it spawned. For runs too long for one sitting (the s = 6 shell
# run of docs/performance.md, bench/results/shell-s6-run.csv); stop it with Ctrl-C.
#   bench/coupled/sample_run.sh RUN_DIR OUT.csv [SECONDS]
set -euo pipefail
dir="$1" out="$2" every="${3:-60}"
[ -f "$dir/capsim.log" ] || { echo "sample_run.sh: no capsim.log in $dir" >&2; exit 2; }
[ -f "$out" ] || echo "clock,load1,t,step,fluid_cpu_s,shell_cpu_s,capsim_cpu_s,fluid_rss_mb,shell_rss_mb" > "$out"
hz=$(getconf CLK_TCK)
cpu() { [ -n "$1" ] && awk -v hz="$hz" '{print ($14 + $15) / hz}' "/proc/$1/stat" 2>/dev/null || true; }
rss() { [ -n "$1" ] && awk '/VmRSS/ {print $2 / 1024}' "/proc/$1/status" 2>/dev/null || true; }
while true; do
  lock="$(cat "$dir/.capsim-lock" 2>/dev/null || true)"  # the pid of the capsim that runs it
  c="$(echo "$lock" | tr -dc 0-9)"
  f="" s=""
  if [ -n "$c" ]; then
    f="$(pgrep -P "$c" -f capsim-fluid || true)" s="$(pgrep -P "$c" -f capsim-shell || true)"
  fi
  line="$(grep 'steps/s' "$dir/capsim.log" | tail -1 || true)"
  t="$(echo "$line" | sed -n 's/.* t = \([0-9.]*\) .*/\1/p')" step="$(echo "$line" | sed -n 's/.*step \([0-9]*\) .*/\1/p')"
  echo "$(date +%H:%M:%S),$(cut -d' ' -f1 /proc/loadavg),$t,$step,$(cpu "$f"),$(cpu "$s"),$(cpu "$c"),$(rss "$f"),$(rss "$s")" >> "$out"
  sleep "$every"
done
