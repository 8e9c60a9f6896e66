#!/usr/bin/env bash
# Before/after numbers of the walk bench (sim/benches/walk.rs) without a copy of old code in
# the tree: REV is checked out into a temporary git worktree, its bench saved there as the
# criterion baseline `before`, then this tree's bench is run against that baseline. Both runs
# keep their results in one place, $CRITERION_HOME (default $CARGO_TARGET_DIR/criterion), but
# build in target directories of their own: cargo keys a workspace's own crates by their path
# relative to the workspace, so two checkouts built into one target directory take each
# other's artifacts for fresh. REV builds into $CARGO_TARGET_DIR/walk-before-after.
#
#   bench/walk-before-after.sh REV [criterion arguments…]
#
# e.g. `bench/walk-before-after.sh 58017d2 --warm-up-time 1 --measurement-time 3`, or with a
# filter, `bench/walk-before-after.sh HEAD~3 'per-impact'`. The arguments go to both runs.
# Benches REV does not have are measured but not compared (`--baseline-lenient`; criterion's
# strict `--baseline` would stop at the first of them): names that changed between the commits
# have no before/after. Prefix with `taskset -c 1` (and `nice`) on a shared machine.
set -euo pipefail
if [[ $# -lt 1 ]]; then
  echo "usage: $0 REV [criterion arguments…]" >&2
  exit 2
fi
rev=$1
shift
root=$(git rev-parse --show-toplevel)
git -C "$root" rev-parse --verify --quiet "$rev^{commit}" >/dev/null || {
  echo "$0: $rev is not a commit" >&2
  exit 2
}
target=${CARGO_TARGET_DIR:-$root/target}
export CRITERION_HOME=${CRITERION_HOME:-$target/criterion}
tmp=$(mktemp -d)
wt=$tmp/before
git -C "$root" worktree add --detach --quiet "$wt" "$rev"
cleanup() {
  git -C "$root" worktree remove --force "$wt"
  rmdir "$tmp"
}
trap cleanup EXIT
echo "== $rev ($(git -C "$wt" log -1 --format='%h %cs')): saving the baseline 'before'" >&2
(cd "$wt" && CARGO_TARGET_DIR=$target/walk-before-after \
  cargo bench --locked -p pdac-sim --bench walk -- --save-baseline before "$@")
echo "== this tree ($(git -C "$root" log -1 --format='%h'), with its uncommitted changes): against 'before'" >&2
(cd "$root" && CARGO_TARGET_DIR=$target \
  cargo bench --locked -p pdac-sim --bench walk -- --baseline-lenient before "$@")
