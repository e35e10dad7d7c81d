#!/usr/bin/env bash
# Issue #15's stress check: the default suite ROUNDS times in a row (default 5), two copies
# running at once, in one fresh clone of this repository's HEAD. Both copies share the clone's
# .venv and its kernel cache (XDG_CACHE_HOME), which starts empty, so the first round also has
# two processes compiling into one Numba cache at once. Each copy is the README's test command
# (with pytest-xdist's -n auto: on 2 cores, 4 pytest workers at once).
#
#     bash .ci/two_copies_at_once.sh [DIR] [ROUNDS]
#
# Writes DIR/rounds.txt (one line per copy: exit status, seconds, pytest's last line) and the
# logs DIR/r<round><copy>.log. Exits 1 if any copy failed.
set -u
here=$(cd "$(dirname "$0")/.." && pwd)
dir=${1:-/tmp/two-copies}
rounds=${2:-5}
rm -rf "$dir" && mkdir -p "$dir"
git clone -q "$here" "$dir/repo" && cd "$dir/repo" || exit 1
git log --oneline -1 > "$dir/commit.txt"
python3 -m venv .venv && .venv/bin/pip install -q -e ".[test]" || exit 1
export XDG_CACHE_HOME="$dir/cache"
for round in $(seq 1 "$rounds"); do
  echo "round $round start $(date +%T) load $(cut -d' ' -f1-3 /proc/loadavg)" >> "$dir/rounds.txt"
  for copy in a b; do
    (
      start=$(date +%s)
      .venv/bin/python -m pytest -q > "$dir/r$round$copy.log" 2>&1
      status=$?
      echo "round $round copy $copy rc=$status $(( $(date +%s) - start )) s:" \
           "$(tail -1 "$dir/r$round$copy.log")" >> "$dir/rounds.txt"
    ) &
  done
  wait
done
echo "done $(date +%T)" >> "$dir/rounds.txt"
! grep -q "rc=[^0]" "$dir/rounds.txt"
