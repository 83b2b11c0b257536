#!/usr/bin/env bash
# scripts/fresh_check.sh — the README's two commands on a fresh machine: a debootstrap minbase
# Debian 12 (bookworm) root with only git + ca-certificates added, a clean clone of this
# checkout's HEAD in it and ../shared bind-mounted read-only beside the clone (as CI lays them),
# then `scripts/demo.sh` and `scripts/test.sh` with CI=true. It catches an install step that only
# works because this machine already has the package. Needs root; not part of CI's run.
#
#   scripts/fresh_check.sh [--demo-only] [--keep] [--root DIR] [--timeout-min N]
#
#   --demo-only      run scripts/demo.sh only (a cold build of the mission program: minutes;
#                    the whole test command takes 30-60 min of both cores)
#   --keep           keep the root afterwards for inspection (it is unmounted all the same)
#   --root DIR       build the root in DIR (must not exist, or be empty); default: a new
#                    folder under /var/tmp
#   --timeout-min N  bound on each of the two commands (default 150); debootstrap has 20 min
#
# The mirror is the host's own: the bookworm entries of /etc/apt/sources.list.d/*.sources and
# /etc/apt/sources.list, read at run time. Logs go to build/fresh_check/ in this checkout. Every
# mount and process it makes is undone on exit, also on Ctrl-C or kill.
set -euo pipefail
cd "$(dirname "$0")/.."
src=$(pwd)
suite=bookworm

usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; exit 0; }
die() { echo "fresh_check.sh: $*" >&2; exit 2; }

demo_only=0 keep=0 root="" timeout_min=150
while [ $# -gt 0 ]; do
  case $1 in
    --demo-only) demo_only=1 ;;
    --keep) keep=1 ;;
    --root) [ $# -ge 2 ] || die "--root needs a folder"; root=$2; shift ;;
    --root=*) root=${1#--root=} ;;
    --timeout-min) [ $# -ge 2 ] || die "--timeout-min needs a number of minutes"; timeout_min=$2; shift ;;
    --timeout-min=*) timeout_min=${1#--timeout-min=} ;;
    -h|--help) usage ;;
    *) die "unknown argument '$1' (--help lists the options)" ;;
  esac
  shift
done
[[ $timeout_min =~ ^[1-9][0-9]*$ ]] || die "--timeout-min must be a positive whole number of minutes, got '$timeout_min'"
[ "$(id -u)" -eq 0 ] || die "needs root (debootstrap, chroot and mounts): run it as root or with sudo"
command -v dpkg >/dev/null 2>&1 || die "needs a Debian host (dpkg and debootstrap)"
git rev-parse --verify -q HEAD >/dev/null || die "$src is not a git checkout with a commit"
shared=$(cd .. && pwd)/shared
[ -d "$shared" ] || die "no $shared beside the checkout (the tests read its DEMs; CI lays it there)"

. scripts/deps.sh
mms_need_packages debootstrap
export PATH=$PATH:/usr/sbin:/sbin # debootstrap and chroot live there

# The host's bookworm sources as "URI SUITE" lines (main component only, as the project uses).
host_sources() {
  local f
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    # deb822: blank-line separated stanzas; Types/URIs/Suites/Components/Enabled fields.
    awk 'function flush() {
           if (types ~ /(^| )deb( |$)/ && comps ~ /(^| )main( |$)/ && enabled !~ /^no$/) {
             nu = split(uris, u, " "); ns = split(suites, s, " ")
             for (i = 1; i <= nu; i++) for (j = 1; j <= ns; j++) print u[i], s[j]
           }
           types = uris = suites = comps = enabled = ""
         }
         /^[ \t]*#/ { next }
         /^[ \t]*$/ { flush(); next }
         { key = tolower($1); sub(/:$/, "", key); $1 = ""; sub(/^ /, "")
           if (key == "types") types = $0; else if (key == "uris") uris = $0
           else if (key == "suites") suites = $0; else if (key == "components") comps = $0
           else if (key == "enabled") enabled = tolower($0) }
         END { flush() }' "$f"
  done
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
    [ -f "$f" ] || continue
    # One-line form: deb [options] URI SUITE COMPONENT...
    sed -e 's/#.*//' -e 's/\[[^]]*\]//' "$f" |
      awk '$1 == "deb" && NF >= 4 { for (i = 4; i <= NF; i++) if ($i == "main") { print $2, $3; break } }'
  done
}
sources=$(host_sources | awk -v s="$suite" '$2 == s || $2 == s "-updates" || $2 == s "-security"' | awk '!seen[$0]++')
mirror=$(awk -v s="$suite" '$2 == s { print $1; exit }' <<<"$sources")
[ -n "$mirror" ] || die "no '$suite main' entry in the host's apt sources (/etc/apt/sources.list.d/*.sources, /etc/apt/sources.list) to take the mirror from"

if [ -z "$root" ]; then
  root=$(mktemp -d /var/tmp/mms-fresh.XXXXXX)
else
  [ ! -e "$root" ] || { [ -d "$root" ] && [ -z "$(ls -A "$root")" ]; } ||
    die "--root $root exists and is not an empty folder"
  mkdir -p "$root"
  root=$(cd "$root" && pwd)
fi
[ "$root" != / ] || die "--root must not be /"
logs=$src/build/fresh_check
mkdir -p "$logs"
rm -f "$logs"/*.log

mounts=()   # mount points in the order made; undone in reverse
child=""    # the command running in the background (so a signal interrupts the wait at once)

# Processes whose root is the chroot (the commands and anything they left), by pid.
chroot_pids() {
  local p r
  for p in /proc/[0-9]*; do
    r=$(readlink "$p/root" 2>/dev/null) || continue
    [ "$r" = "$root" ] && echo "${p#/proc/}"
  done
  return 0
}

mounts_below() { findmnt -rn -o TARGET | awk -v r="$root" '$0 == r || index($0, r "/") == 1'; }

cleanup() {
  local rc=$? pids i
  trap '' INT TERM
  [ -z "$child" ] || kill -TERM "$child" 2>/dev/null || true
  # TERM, up to 10 s for them to go, then KILL.
  for i in $(seq 20); do
    pids=$(chroot_pids)
    [ -z "$pids" ] && break
    # shellcheck disable=SC2086
    kill -TERM $pids 2>/dev/null || true
    sleep 0.5
  done
  pids=$(chroot_pids)
  # shellcheck disable=SC2086
  [ -z "$pids" ] || { kill -KILL $pids 2>/dev/null; sleep 1; } || true
  [ -z "$child" ] || wait "$child" 2>/dev/null || true
  pids=$(chroot_pids)
  [ -z "$pids" ] || echo "fresh_check.sh: processes still in the root after KILL: ${pids//$'\n'/ }" >&2
  for ((i = ${#mounts[@]} - 1; i >= 0; i--)); do
    umount -l "${mounts[i]}" 2>/dev/null || echo "fresh_check.sh: could not unmount ${mounts[i]}" >&2
  done
  # Any other mount below the root (debootstrap's own /proc and /sys if it was stopped), deepest first.
  mounts_below | sort -r | while read -r m; do umount -l "$m" 2>/dev/null || true; done
  if [ -n "$(mounts_below)" ] || [ -n "$pids" ]; then
    echo "fresh_check.sh: mounts or processes remain in $root, so it is left in place:" >&2
    mounts_below >&2
  elif [ "$keep" -eq 1 ]; then
    echo "fresh_check.sh: root kept in $root (unmounted; rm -rf it when done)"
  else
    rm -rf --one-file-system "$root"
    echo "fresh_check.sh: root $root removed, no mounts or processes left"
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'echo "fresh_check.sh: interrupted, cleaning up" >&2; exit 130' INT
trap 'echo "fresh_check.sh: terminated, cleaning up" >&2; exit 143' TERM

# run_bounded MINUTES LOG CMD...: CMD under timeout in the background (a trapped signal ends
# `wait` at once, where a foreground child would delay the trap until it exits), output to LOG,
# followed on the terminal unless MMS_FRESH_QUIET=1.
run_bounded() {
  local minutes=$1 log=$2 rc=0 follow=""
  shift 2
  timeout --kill-after=30s "${minutes}m" "$@" </dev/null >"$log" 2>&1 &
  child=$!
  if [ "${MMS_FRESH_QUIET:-0}" != 1 ]; then
    tail -n +1 --pid="$child" -f "$log" &
    follow=$!
  fi
  wait "$child" || rc=$?
  child=""
  [ -z "$follow" ] || wait "$follow" 2>/dev/null || true
  [ "$rc" -ne 124 ] || echo "fresh_check.sh: timed out after $minutes min: $*" | tee -a "$log"
  return "$rc"
}

mount_in() { # mount_in TARGET MOUNT-ARGS...: mount and remember it
  local target=$1
  shift
  mkdir -p "$target"
  mount "$@" "$target"
  mounts+=("$target")
  # Private: a mount below a bind of the host's /dev must not propagate back to the host's.
  mount --make-private "$target"
}

commit=$(git rev-parse HEAD)
[ -z "$(git status --porcelain --untracked-files=no)" ] ||
  echo "fresh_check.sh: note: uncommitted changes are not checked, only HEAD $commit"
echo "fresh_check.sh: debootstrap --variant=minbase $suite into $root from the host's mirror (log: $logs/debootstrap.log)"
t0=$(date +%s)
if ! MMS_FRESH_QUIET=1 run_bounded 20 "$logs/debootstrap.log" \
    debootstrap --variant=minbase --include=git,ca-certificates "$suite" "$root" "$mirror"; then
  tail -n 20 "$logs/debootstrap.log" >&2
  die "debootstrap failed (log: $logs/debootstrap.log)"
fi
echo "fresh_check.sh: root ready in $(( $(date +%s) - t0 )) s"

# The host's bookworm entries (updates and security too), as a fresh machine would have them.
awk '{ print "deb", $1, $2, "main" }' <<<"$sources" >"$root/etc/apt/sources.list"
cp /etc/resolv.conf "$root/etc/resolv.conf"
# No service starts inside the chroot (a package's postinst may try).
printf '#!/bin/sh\nexit 101\n' >"$root/usr/sbin/policy-rc.d"
chmod +x "$root/usr/sbin/policy-rc.d"

# A clean clone of HEAD, as CI makes, with shared/ beside it read-only.
git clone --quiet --no-checkout "$src" "$root/ci/mms"
git -C "$root/ci/mms" checkout --quiet --detach "$commit"
mount_in "$root/ci/shared" --bind "$shared"
mount -o remount,bind,ro "$root/ci/shared"

mount_in "$root/proc" -t proc proc
mount_in "$root/sys" -t sysfs sysfs
mount_in "$root/dev" --bind /dev
mount_in "$root/dev/pts" --bind /dev/pts
mount_in "$root/dev/shm" -t tmpfs -o mode=1777,nosuid,nodev shm # chromium's shared memory

in_root() { # in_root LOG CMD: CMD in the clone, in a clean environment with CI=true
  run_bounded "$timeout_min" "$1" chroot "$root" /usr/bin/env -i HOME=/root LANG=C.UTF-8 \
    PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin CI=true \
    bash -c "cd /ci/mms && $2"
}

summary=()
echo "== scripts/demo.sh (log: $logs/demo.log)"
t1=$(date +%s)
demo_rc=0
in_root "$logs/demo.log" scripts/demo.sh || demo_rc=$?
summary+=("demo.sh: exit $demo_rc in $(( $(date +%s) - t1 )) s")
test_rc=0
if [ "$demo_only" -eq 0 ]; then
  echo "== scripts/test.sh (log: $logs/test.log)"
  t2=$(date +%s)
  in_root "$logs/test.log" scripts/test.sh || test_rc=$?
  summary+=("test.sh: exit $test_rc in $(( $(date +%s) - t2 )) s; last line: $(tail -n 1 "$logs/test.log")")
fi
echo "== fresh_check.sh ($suite minbase, HEAD $commit, $(( $(date +%s) - t0 )) s in all)"
printf '   %s\n' "${summary[@]}"
[ "$demo_rc" -eq 0 ] && [ "$test_rc" -eq 0 ]
