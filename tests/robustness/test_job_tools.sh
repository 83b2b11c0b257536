#!/usr/bin/env bash
# tests/robustness/test_job_tools.sh [SOURCE_DIR] — every program and Python module the test job
# runs comes from a Debian package it installs. On a fresh machine the test job has only what
# scripts/test.sh installs (MMS_PKGS_TEST_JOB in scripts/deps.sh, read from there) plus the base
# system, so a tool that this machine happens to have (e.g. python3, installed by the demo's list)
# passes here and fails there. This collects what the test scripts call:
#   - interpreters in shebangs (#!/usr/bin/python3, #!/usr/bin/env python3),
#   - absolute paths (/usr/bin/python3, /usr/share/javascript/three),
#   - commands of the shell scripts (via $MMS_PYTHON and the like too), the CMake test
#     registrations (COMMAND, find_program, execute_process, the presets' compilers) and the
#     Python scripts (shutil.which, subprocess lists),
#   - the Python modules they import (located by $MMS_PYTHON, as the tests run them),
# in tests/, scripts/test.sh, .ci/run, the build's CMake files, and every scripts/* file those
# name; then checks with dpkg -S that each comes from a package of the job's list, one they depend
# on, or an Essential/required package (a minbase root has those). A failure names the tool, the
# file calling it and the package to add. Without dpkg it skips (exit 77); under CI=true it fails.
set -u
src=${1:-$(cd "$(dirname "$0")/../.." && pwd)}
[ -f "$src/scripts/deps.sh" ] || { echo "FAIL: $src/scripts/deps.sh not found (argument: the source tree)"; exit 1; }
if ! command -v dpkg-query >/dev/null 2>&1; then
  if [ "${CI:-}" = true ]; then echo "FAIL: dpkg-query not found (not Debian?), and CI=true must check its packages"; exit 1; fi
  echo "skipped: dpkg-query not found: not a Debian system, so no package list to check"
  exit 77
fi
# shellcheck source=scripts/deps.sh
. "$src/scripts/deps.sh"
[ -n "${MMS_PKGS_TEST_JOB:-}" ] || { echo "FAIL: scripts/deps.sh defines no MMS_PKGS_TEST_JOB"; exit 1; }
export LC_ALL=C
work=$(mktemp -d)
# MMS_TOOLS_KEEP=1 keeps the work files (calls, paths, owners, closure) to see what was checked.
trap 'if [ -n "${MMS_TOOLS_KEEP:-}" ]; then echo "(work files kept in $work)"; else rm -rf "$work"; fi' EXIT

# --- The files the test job runs: tests/ (not the fuzz corpora), the entry points, the CMake build,
# and (to a fixed point) every scripts/* file one of them names.
{
  find "$src/tests" -path "$src/tests/fuzz/corpus" -prune -o -type f \
    \( -name '*.sh' -o -name '*.py' -o -name '*.cmake' -o -name CMakeLists.txt \) -print
  for f in scripts/test.sh .ci/run CMakeLists.txt CMakePresets.json; do [ -f "$src/$f" ] && echo "$src/$f"; done
  find "$src/cmake" "$src/bench" "$src/examples" -maxdepth 1 -type f \( -name '*.cmake' -o -name CMakeLists.txt \) 2>/dev/null
} | sort -u >"$work/files"
# Not this check (its awk and Python are text here) nor scripts/deps.sh: deps.sh's own tools
# (dpkg-query, apt-get; sudo only when not root) are the installer, of the base system.
self_and_installer() { grep -vxF -e "$src/tests/robustness/test_job_tools.sh" -e "$src/scripts/deps.sh"; }
while :; do
  mapfile -t files <"$work/files"
  # (not in comments, nor the presets' descriptions: "examples only (scripts/demo.sh)")
  grep -hvE '^\s*#|"(displayName|description)"' "${files[@]}" 2>/dev/null |
    grep -oE 'scripts/[A-Za-z0-9_.-]+\.(sh|py)' | sort -u |
    while read -r s; do [ -f "$src/$s" ] && echo "$src/$s"; done >"$work/more"
  sort -u "$work/files" "$work/more" | self_and_installer >"$work/next"
  cmp -s "$work/files" "$work/next" && break
  mv "$work/next" "$work/files"
done
mapfile -t files <"$work/files"
mapfile -t shell_files < <(grep -E '\.sh$|/\.ci/run$' "$work/files")

# --- What they call, as "NAME-OR-PATH<TAB>FILE:LINE" lines in $work/calls (python modules in $work/modules).
builtins=" $(compgen -b -k | tr '\n' ' ') "
# Programs this build makes (run by their target name in CMake COMMANDs).
targets=" $(find "$src/examples" "$src/bench" -maxdepth 1 -name '*.cpp' -printf '%f\n' 2>/dev/null | sed 's/\.cpp$//' | tr '\n' ' ')"
targets+="$(grep -ohE '(add_executable|mms_add_program)\([A-Za-z0-9_]+' "${files[@]}" | sed 's/.*(//' | tr '\n' ' ') "
# Shell functions defined in the scanned scripts (fail, strip, run_quiet, ...).
functions=" $(grep -ohE '^[[:space:]]*[A-Za-z_][A-Za-z0-9_]*\(\)' "${shell_files[@]}" "$src/scripts/deps.sh" | tr -d ' \t()' | tr '\n' ' ') "
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
: >"$work/calls"
: >"$work/modules"
: >"$work/unresolved"
call() { printf '%s\t%s\n' "$1" "$2" >>"$work/calls"; }

# A shell command word: skip builtins, functions, the programs under test ("$prog", build/...);
# $MMS_PYTHON and the variables deps.sh sets resolve to their value.
shell_word() {
  local w=$1 where=$2 var
  case $w in
    ""|-*|[0-9]*|\[*|*=*|\>*|\<*) return ;;
  esac
  if [[ $w == \$* ]]; then
    var=${w#\$}; var=${var#\{}; var=${var%\}}
    if [[ $var =~ ^[A-Z_][A-Z0-9_]*$ ]] && [ -n "${!var:-}" ]; then
      call "${!var%% *}" "$where (\$$var)"
    else
      echo "$w $where" >>"$work/unresolved"
    fi
    return
  fi
  [[ $w == */* && $w != /* ]] && return                   # a relative path: one of ours
  [[ $builtins == *" $w "* || $functions == *" $w "* ]] && return
  [[ $w =~ ^[A-Za-z0-9_.+/-]+$ ]] || return               # a pattern or an expansion, not a name
  call "$w" "$where"
}

# Shell: a small lexer (awk). Quoted text is blanked (a \001 marks where it was) except $VAR and
# $(...) inside it; comments, here-documents and arithmetic are dropped; each command (split at
# ; | & && || ( ) and standalone { } !, a $(...) or `...` being one of its own) is printed as
# "LINE<TAB>WORDS". Case patterns ("valley*)") are dropped. A file it cannot balance is reported.
shell_commands() {
  awk '
  function flush() { if (cur ~ /[^ \t\001]/) print NR "\t" cur; cur = "" }
  function push(t) { st[++sp] = t; saved[sp] = cur; cur = ""; cnt[sp] = 0 }
  function pop_sub() { flush(); cur = saved[sp] "\001"; sp-- }
  function standalone(i) { return (i == 1 || substr(line, i - 1, 1) ~ /[ \t;]/) && (i == n || substr(line, i + 1, 1) ~ /[ \t;]/) }
  BEGIN { sp = 1; st[1] = "cmd"; here = "" }
  {
    line = $0; n = length(line)
    if (here != "") { if (line ~ "^[ \t]*" here "[ \t]*$") here = ""; next }
    if (NR == 1 && line ~ /^#!/) next
    for (i = 1; i <= n; i++) {
      c = substr(line, i, 1); c2 = substr(line, i, 2); c3 = substr(line, i, 3); t = st[sp]
      if (t == "sq") { if (c == "\047") { sp--; cur = cur "\001" } continue }
      if (t == "dq") {
        if (c == "\\") { i++; continue }
        if (c == "\"") { sp--; cur = cur "\001"; continue }
        if (c3 == "$((") { st[++sp] = "arith"; cnt[sp] = 2; i += 2; continue }
        if (c2 == "$(") { push("sub"); i++; continue }
        if (c == "`") { push("bq"); continue }
        if (c !~ /[ \t;|&()<>]/) cur = cur c   # one word, whatever it holds
        continue
      }
      if (t == "arith") {
        if (c2 == "$(" && c3 != "$((") { push("sub"); i++; continue }
        if (c == "(") cnt[sp]++
        else if (c == ")" && --cnt[sp] == 0) { sp--; cur = cur "\001" }
        continue
      }
      # a command: top level, or inside $( ) or ` `
      if (c == "\\") { i++; continue }
      if (c == "#" && (i == 1 || substr(line, i - 1, 1) ~ /[ \t;(]/)) break
      if (c == "\047") { st[++sp] = "sq"; continue }
      if (c == "\"") { st[++sp] = "dq"; continue }
      if (c3 == "$((") { st[++sp] = "arith"; cnt[sp] = 2; i += 2; continue }
      if (c2 == "((" && cur ~ /^[ \t]*(for[ \t]*)?$/) { st[++sp] = "arith"; cnt[sp] = 2; i++; continue }
      if (c2 == "$(") { push("sub"); i++; continue }
      if (c == "`") { if (t == "bq") pop_sub(); else push("bq"); continue }
      if (c == ")" && t == "sub") { pop_sub(); continue }
      if (c3 == "<<<") { cur = cur " <"; i += 2; continue }
      if (c2 == "<<" && match(substr(line, i), /^<<-?[ \t]*[\047"]?[A-Za-z_]+[\047"]?/)) {
        h = substr(line, i, RLENGTH); gsub(/[<\047" \t-]/, "", h); here = h; i += RLENGTH - 1; continue
      }
      if (c2 == "&&" || c2 == "||" || c2 == ";;" || c2 == "|&") { flush(); i++; continue }
      if (c2 ~ /^[0-9][<>]/ || c2 == ">&" || c2 == "&>" || c2 == ">>") { cur = cur " >"; i++; continue }
      if (c == ">" || c == "<") { cur = cur " >"; continue }
      if ((c == "{" || c == "}") && standalone(i)) { flush(); continue }
      if (c == "!" && standalone(i)) continue                          # if ! cmd, [ ! -f x ]
      pat = cur; gsub(/^[ \t]+|[ \t]+$/, "", pat)
      if (c == "|" && pat != "" && pat !~ /[ \t]/ && match(substr(line, i), /^(\|[^ \t()|;&]+)+\)/)) {
        cur = ""; i += RLENGTH - 1; continue                            # "a|b)" of a case
      }
      if (c == ")") {
        if (pat != "" && pat !~ /[ \t]/) { cur = ""; continue }          # "pattern)" of a case
        if (cur ~ / in [^ \t]+[ \t]*$/) { sub(/ in [^ \t]+[ \t]*$/, " in", cur) }  # case X in pattern)
        flush(); continue
      }
      if (c == ";" || c == "|" || c == "&" || c == "(") { flush(); continue }
      cur = cur c
    }
    if (st[sp] == "cmd" || st[sp] == "sub" || st[sp] == "bq") flush()
  }
  END { if (sp != 1 || here != "") print "0\tUNBALANCED " st[sp] }' "$1"
}

scan_shell() {
  local f=$1 rel=$2 lno words w skip i
  set -f
  while IFS=$'\t' read -r lno words; do
    if [[ $words == UNBALANCED* ]]; then
      fail "$rel: its quotes or parentheses do not balance for this check's shell reader, so its commands were not checked"
      continue
    fi
    # shellcheck disable=SC2206
    local ws=($words)  # (globbing is off: a "*" stays a word)
    skip=0
    for ((i = 0; i < ${#ws[@]}; i++)); do
      w=${ws[i]}
      case $w in
        *=*) continue ;;                                             # an assignment
        for|case|select|function|local|export|readonly|declare|\[|\[\[|\]|\]\]) skip=1; break ;;  # no command in these words
        command) [[ ${ws[i + 1]:-} == -[vV] ]] && { skip=1; break; }; continue ;;      # a lookup, not a call
        if|then|else|elif|do|while|until|time|exec|nohup) continue ;;
        timeout) call timeout "$rel:$lno"; while [[ ${ws[i + 1]:-} == -* ]]; do ((i++)); done; ((i++)); continue ;;
        env|sudo|nice|xargs|setsid) call "$w" "$rel:$lno"; while [[ ${ws[i + 1]:-} == -* || ${ws[i + 1]:-} == *=* ]]; do ((i++)); done; continue ;;
      esac
      break
    done
    [ "$skip" -eq 0 ] && [ "$i" -lt "${#ws[@]}" ] && shell_word "${ws[i]//$'\001'/}" "$rel:$lno"
    # (what `parallel`, `bash x.sh` or `timeout 60 "$prog"` run in turn is ours, or scanned itself)
  done < <(shell_commands "$f")
  set +f
  return 0
}

while read -r f; do
  rel=${f#"$src"/}
  # Shebang: the interpreter (through env or by path).
  first=$(head -n 1 "$f")
  case $first in
    '#!/usr/bin/env '*) read -r interp _ <<<"${first#\#!/usr/bin/env }"; call /usr/bin/env "$rel:1"; call "$interp" "$rel:1" ;;
    '#!/'*) read -r interp _ <<<"${first#\#!}"; call "$interp" "$rel:1" ;;
  esac
  # Absolute paths into the system: programs and data files (three.js).
  grep -noE '(^|[^A-Za-z0-9_.$}/-])/(usr/)?(s?bin|share|lib)/[A-Za-z0-9_.+-]+(/[A-Za-z0-9_.+-]+)*' "$f" |
    sed -E 's#^([0-9]+):[^/]*#\1\t#' | while IFS=$'\t' read -r lno p; do call "${p%.}" "$rel:$lno"; done
  case $f in
    *.sh|*/.ci/run) scan_shell "$f" "$rel" ;;
    *.py)
      # shutil.which("a") or shutil.which("b") on one line: alternatives, one of them suffices.
      grep -nE 'shutil\.which\(\s*"[^"]+"' "$f" | while IFS=: read -r lno text; do
        call "$(grep -oE 'shutil\.which\(\s*"[^"]+"' <<<"$text" | sed -E 's/.*"([^"]+)"$/\1/' | paste -sd'|')" "$rel:$lno"
      done
      grep -noE 'subprocess\.[a-z_]+\(\s*\[\s*"[^"]+"' "$f" |
        sed -E 's/^([0-9]+):.*"([^"]+)"$/\1\t\2/' | while IFS=$'\t' read -r lno w; do call "$w" "$rel:$lno"; done
      # import a, b.c [as d]  /  from a.b import c  (not prose in a docstring: the whole line)
      grep -nE '^\s*(import\s+[A-Za-z_][A-Za-z0-9_.]*(\s+as\s+\w+)?(\s*,\s*[A-Za-z_][A-Za-z0-9_.]*(\s+as\s+\w+)?)*|from\s+[A-Za-z_][A-Za-z0-9_.]*\s+import\s+.*)\s*(#.*)?$' "$f" |
        sed -E 's/\s*#.*//; s/^([0-9]+):\s*from\s+([A-Za-z0-9_.]+)\s+import\s.*/\1\tfrom\t\2/; s/^([0-9]+):\s*import\s+/\1\timport\t/; s/\s+as\s+\w+//g' |
        while IFS=$'\t' read -r lno _ names; do
          for m in ${names//,/ }; do
            printf '%s\t%s\t%s\n' "${m%%.*}" "$rel:$lno" "$(dirname "$f")" >>"$work/modules"
          done
        done ;;
    *.cmake|*/CMakeLists.txt)
      # find_program(VAR [NAMES] a b ...): what ${VAR} runs.
      grep -noE 'find_program\(\s*[A-Za-z0-9_]+\s+(NAMES\s+)?[A-Za-z0-9_.+-]+' "$f" |
        sed -E 's/^([0-9]+):.*\s([A-Za-z0-9_.+-]+)$/\1\t\2/' | while IFS=$'\t' read -r lno w; do call "$w" "$rel:$lno"; done
      grep -noE 'COMMAND\s+[^ )]+' "$f" | sed -E 's/^([0-9]+):COMMAND\s+/\1\t/' |
        while IFS=$'\t' read -r lno w; do
          w=${w//\"/}
          # shellcheck disable=SC2016 # CMake's variables, literally
          case $w in
            '${CMAKE_COMMAND}') call cmake "$rel:$lno" ;;
            '${CMAKE_CTEST_COMMAND}') call ctest "$rel:$lno" ;;
            *'$'*|/*) ;;                          # a found program (above) or a built target
            *) [[ $targets == *" $w "* ]] || call "$w" "$rel:$lno" ;;
          esac
        done
      # python3 -c "import X" (a probe that decides whether a test is registered).
      grep -noE -- '-c\s+"import [A-Za-z0-9_]+' "$f" | sed -E 's/^([0-9]+):.* ([A-Za-z0-9_]+)$/\1\t\2/' |
        while IFS=$'\t' read -r lno m; do printf '%s\t%s\t%s\n' "$m" "$rel:$lno" "$src" >>"$work/modules"; done ;;
    *.json)
      # The presets' compilers and generator.
      grep -noE '"CMAKE_(CXX|C)_COMPILER"\s*:\s*"[^"]+"' "$f" | sed -E 's/^([0-9]+):.*"([^"]+)"$/\1\t\2/' |
        while IFS=$'\t' read -r lno w; do call "$w" "$rel:$lno"; done
      grep -nq '"generator": *"Ninja"' "$f" && call ninja "$rel:$(grep -n '"generator": *"Ninja"' "$f" | head -n 1 | cut -d: -f1)" ;;
  esac
done <"$work/files"

# --- Resolve: a name through the Debian PATH (not /usr/local, not a venv: a fresh machine has
# neither), a path as it is; then its package: the path as dpkg knows it (/bin/bash on a merged
# /usr), else where its symlinks lead (alternatives).
sort -u -o "$work/calls" "$work/calls"
: >"$work/paths"
while IFS=$'\t' read -r what where; do
  p=$what
  if [[ $what != /* ]]; then
    p=""
    for name in ${what//|/ }; do
      for d in /usr/bin /usr/sbin /bin /sbin; do [ -x "$d/$name" ] && { p=$d/$name; break 2; }; done
    done
    if [ -z "$p" ]; then
      fail "'$what' (called in $where) is not installed here, so no package of the test job's list provides it: add its Debian package to MMS_PKGS_TESTS in scripts/deps.sh"
      continue
    fi
  fi
  if [ ! -e "$p" ]; then
    fail "$p (named in $where) does not exist here, so no package of the test job's list provides it: add its Debian package to MMS_PKGS_TESTS in scripts/deps.sh"
    continue
  fi
  printf '%s\t%s\t%s\n' "$what" "$where" "$p" >>"$work/paths"
done <"$work/calls"

# Python modules, located (not imported) by the interpreter the tests use, isolated from the
# user's site and PYTHONPATH; local modules (tests/replay/fixture.py) are found beside the script.
python_modules=0
if [ -s "$work/modules" ]; then
  if [ -x "$MMS_PYTHON" ]; then
    sort -u "$work/modules" | "$MMS_PYTHON" -I -c '
import importlib.util, sys
for line in sys.stdin:
    mod, where, d = line.rstrip("\n").split("\t")
    sys.path.insert(0, d)
    try:
        spec = importlib.util.find_spec(mod)
    except Exception:
        spec = None
    sys.path.pop(0)
    origin = "MISSING" if spec is None else (spec.origin or "built-in")
    print(mod, where, origin, sep="\t")' >"$work/located"
    while IFS=$'\t' read -r mod where origin; do
      python_modules=$((python_modules + 1))
      case $origin in
        MISSING) fail "Python module '$mod' (imported in $where) is not importable by $MMS_PYTHON: add its Debian package (python3-$mod, usually) to MMS_PKGS_TESTS in scripts/deps.sh" ;;
        built-in|frozen) ;;
        "$src"/*) ;;                                # one of ours
        /usr/lib/python3.[0-9]*/*) ;;               # the standard library: comes with the interpreter
        *) printf '%s\t%s\t%s\n' "python module $mod" "$where" "$origin" >>"$work/paths" ;;
      esac
    done <"$work/located"
  else
    fail "$MMS_PYTHON (MMS_PYTHON, which the Python tests run under) is not installed: add python3 to MMS_PKGS_TESTS in scripts/deps.sh"
  fi
fi

# The names dpkg may know a path by: the path (its /bin form too, on a merged /usr), else, for a
# link through /etc/alternatives (awk, c++), every choice of that alternative, else where it leads.
usr_forms() { echo "$1"; case $1 in /usr/bin/*|/usr/sbin/*|/usr/lib/*) echo "${1#/usr}" ;; /bin/*|/sbin/*|/lib/*) echo "/usr$1" ;; esac; }
alternatives_of() {
  local l=$1 n=0
  while [ -L "$l" ] && [ $((n += 1)) -lt 10 ]; do
    l=$(readlink "$l")
    case $l in /etc/alternatives/*) update-alternatives --list "${l#/etc/alternatives/}" 2>/dev/null; return ;; esac
  done
}
candidates() {
  local t
  usr_forms "$1"
  for t in $(alternatives_of "$1"); do usr_forms "$t"; done
  usr_forms "$(readlink -f "$1")"
}
cut -f3 "$work/paths" | sort -u | while read -r p; do candidates "$p"; done | sort -u >"$work/cands"
# One dpkg-query call for all: "pkg[, pkg]: path" lines (diversions aside).
# shellcheck disable=SC2046
dpkg-query -S $(cat "$work/cands") 2>/dev/null | grep -v '^diversion by' >"$work/owners" || true
owners_of_names() { # the packages owning any of the names given (arch qualifiers dropped)
  local c
  for c in "$@"; do awk -v c="$c" 'BEGIN { FS = ": " } $2 == c { print $1 }' "$work/owners"; done |
    sed -E 's/:[a-z0-9]+(,|$)/\1/g; s/, */ /g' | tr ' ' '\n' | sed '/^$/d' | sort -u | tr '\n' ' '
}
owner_of() {
  local o alts
  # shellcheck disable=SC2046 # paths without spaces
  o=$(owners_of_names $(usr_forms "$1"))
  [ -n "$o" ] && { echo "$o"; return; }
  alts=$(alternatives_of "$1")
  if [ -n "$alts" ]; then
    # shellcheck disable=SC2046
    o=$(owners_of_names $(for t in $alts; do usr_forms "$t"; done))
    [ -n "$o" ] && { echo "$o"; return; }
  fi
  # shellcheck disable=SC2046
  owners_of_names $(usr_forms "$(readlink -f "$1")")
}

# --- The packages a fresh test job has: its list, the Essential and required packages of a
# minbase root, and everything those depend on (alternatives and virtual packages resolved to what
# is installed here).
dpkg-query -W -f='${db:Status-Abbrev}\t${Package}\t${Essential}\t${Priority}\t${Provides}\t${Pre-Depends}, ${Depends}\n' >"$work/db"
awk -F'\t' -v want="$MMS_PKGS_TEST_JOB" '
  function strip(s) { gsub(/\([^)]*\)/, "", s); gsub(/:[a-z0-9]+/, "", s); gsub(/[ \t]/, "", s); return s }
  $1 ~ /^ii/ {
    name = $2; inst[name] = 1; deps[name] = $6
    if ($3 == "yes" || $4 == "required") base[name] = 1
    n = split($5, pv, ","); for (i = 1; i <= n; i++) { v = strip(pv[i]); if (v != "") prov[v] = prov[v] " " name }
  }
  END {
    n = split(want, w, " "); for (i = 1; i <= n; i++) queue[++qn] = w[i]
    for (b in base) queue[++qn] = b
    for (qi = 1; qi <= qn; qi++) {
      p = queue[qi]
      if (p in seen) continue
      seen[p] = 1
      if (!(p in inst)) { m = split(prov[p], pp, " "); for (j = 1; j <= m; j++) queue[++qn] = pp[j]; continue }
      print p
      m = split(deps[p], d, ",")
      for (j = 1; j <= m; j++) {
        k = split(d[j], alt, "|")
        for (a = 1; a <= k; a++) { x = strip(alt[a]); if (x != "") queue[++qn] = x }
      }
    }
  }' "$work/db" | sort -u >"$work/closure"
for p in $MMS_PKGS_TEST_JOB; do
  grep -qx "$p" "$work/closure" || fail "the test job's package $p is not installed here (scripts/test.sh installs it; run it once)"
done

suggest() { # the package to add for OWNER: python3 rather than python3-minimal
  local o=$1
  [[ $o == *-minimal ]] && grep -qx "${o%-minimal}" <(cut -f2 "$work/db") && o=${o%-minimal}
  echo "$o"
}
checked=0
while IFS=$'\t' read -r what where p; do
  checked=$((checked + 1))  # (one line per path, its callers joined)
  owners=$(owner_of "$p")
  owners=${owners% }
  if [ -z "$owners" ]; then
    fail "$what ($p, called in $where) belongs to no Debian package (installed by hand, /usr/local, a venv?): a fresh machine will not have it; use a Debian package's and list that in MMS_PKGS_TESTS in scripts/deps.sh"
    continue
  fi
  ok=0
  for o in $owners; do grep -qx "$o" "$work/closure" && ok=1; done
  [ "$ok" -eq 1 ] || fail "$what ($p, called in $where) comes from package ${owners// /, }, which the test job does not install: add $(suggest "${owners%% *}") to MMS_PKGS_TESTS in scripts/deps.sh"
done < <(sort -t$'\t' -k3,3 -k2,2r "$work/paths" | awk -F'\t' '
  # one line per path: the first name, and where it is called (the first three places, and a count)
  function out() { if (p != "") print what "\t" w (n > 3 ? " and " n - 3 " more" : "") "\t" p }
  $3 != p { out(); p = $3; what = $1; w = $2; n = 1; next }
  { if (++n <= 3) w = w ", " $2 }
  END { out() }')

[ "$fails" -eq 0 ] || { echo "FAIL: $fails problem(s); the test job installs: $MMS_PKGS_TEST_JOB"; exit 1; }
echo "ok: $checked programs, data paths and modules (of $(wc -l <"$work/calls") calls, $python_modules module imports, $(wc -l <"$work/files") files) all come from the test job's $(wc -w <<<"$MMS_PKGS_TEST_JOB") packages, their $(wc -l <"$work/closure") with dependencies and the base system"
