#!/usr/bin/env bash
# Old and new commit, same benchmark, one run: builds `cargo bench -p dualarm --bench BENCH` at
# OLD (a git worktree under target/side-by-side) and in this checkout, then runs the two binaries
# alternately ROUNDS times on the benchmarks matching FILTER and prints every median divan reports,
# old and new, round by round. Alternating spreads a shared host's load over both sides.
#
#   scripts/bench_side_by_side.sh OLD [BENCH] [FILTER] [ROUNDS]
#   scripts/bench_side_by_side.sh 3af90fd controller jaco_lwr 5
#
# BENCH_FROM=COMMIT builds the new side with COMMIT's version of the benchmark's source (in a
# worktree of HEAD under target/side-by-side), for when the benchmark itself changed since OLD:
#   BENCH_FROM=0fa90f6 scripts/bench_side_by_side.sh 3af90fd controller jaco_lwr 5
set -euo pipefail
cd "$(dirname "$0")/.."
old="${1:?usage: $0 OLD_COMMIT [BENCH] [FILTER] [ROUNDS]}"
bench="${2:-controller}"
filter="${3:-}"
rounds="${4:-5}"

old_dir="target/side-by-side/$(git rev-parse --short "$old")"
if [[ ! -d "$old_dir" ]]; then
  git worktree add --detach "$old_dir" "$old" >/dev/null
fi

# The path of the bench binary cargo builds in DIR, each worktree in its own target directory:
# cargo names a workspace member's artifacts by its path inside the workspace, so two checkouts
# sharing one target directory overwrite each other's libraries and binaries.
build() {
  (cd "$1" && cargo bench -p dualarm --bench "$bench" --no-run --message-format=json 2>/dev/null) |
    python3 -c '
import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m.get("executable") and "bench" in m["target"]["kind"]:
        print(m["executable"])
' | tail -1
}
new_dir=.
if [[ -n "${BENCH_FROM:-}" ]]; then
  new_dir="target/side-by-side/$(git rev-parse --short HEAD)-bench-$(git rev-parse --short "$BENCH_FROM")"
  if [[ ! -d "$new_dir" ]]; then
    git worktree add --detach "$new_dir" HEAD >/dev/null
  fi
  git show "$BENCH_FROM:crates/dualarm/benches/$bench.rs" >"$new_dir/crates/dualarm/benches/$bench.rs"
fi
old_bin="$(build "$old_dir")"
new_bin="$(build "$new_dir")"
[[ -x "$old_bin" && -x "$new_bin" ]] || { echo "could not build both benchmarks" >&2; exit 1; }

echo "old: $(git rev-parse --short "$old")  new: $(git rev-parse --short HEAD)$(git diff --quiet || echo ' (with uncommitted changes)')${BENCH_FROM:+ (benchmark source of $BENCH_FROM)}"
log="$(mktemp)"
for ((r = 1; r <= rounds; r++)); do
  for side in old new; do
    if [[ $side == old ]]; then bin="$old_bin" dir="$old_dir"; else bin="$new_bin" dir="$new_dir"; fi
    # Benchmarks read the shipped models relative to their crate, as `cargo bench` runs them.
    (cd "$dir/crates/dualarm" && "$bin" --bench $filter 2>/dev/null) | sed "s/^/$side /" >>"$log"
  done
done
# divan's rows: `name  fastest │ slowest │ median │ mean │ samples │ iters`; the median of the
# rounds' medians per side, and new over old.
python3 - "$log" <<'PY'
import re, statistics, sys
units = {"ps": 1e-6, "ns": 1e-3, "µs": 1.0, "us": 1.0, "ms": 1e3, "s": 1e6}
rows = {}
# Nested benchmarks (groups, arguments) are named by their path in divan's tree: each level of
# the tree indents the name by three characters.
path = []
for line in open(sys.argv[1], encoding="utf-8"):
    side, _, rest = line.partition(" ")
    m = re.match(r"([\s│├╰─]*)([A-Za-z_0-9]+)(\s.*)", rest.rstrip("\n"))
    if not m:
        continue
    # After the name: fastest │ slowest │ median │ mean │ samples │ iters.
    cells = m.group(3).split("│")
    if len(cells) < 4:
        continue
    depth = len(m.group(1)) // 3
    path = path[:depth] + [m.group(2)]
    v = re.match(r"\s*([0-9.]+)\s*(ps|ns|µs|us|ms|s)\s*$", cells[2])
    if v and depth > 0:
        name = "/".join(path[1:])
        rows.setdefault(name, {"old": [], "new": []})[side].append(float(v.group(1)) * units[v.group(2)])
print(f"{'benchmark':40} {'old µs':>9} {'new µs':>9} {'new/old':>8}   (median of the rounds' medians)")
for name, sides in rows.items():
    if sides["old"] and sides["new"]:
        o, n = statistics.median(sides["old"]), statistics.median(sides["new"])
        print(f"{name:40} {o:9.3f} {n:9.3f} {n / o:8.3f}")
PY
rm -f "$log"
