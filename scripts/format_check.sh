#!/usr/bin/env bash
# scripts/format_check.sh [--fix] [--self-test] [FILE...] — the C++ of the tree against .clang-format
# (clang-format-19, Debian package clang-format-19: the version the style is stated for; another
# version lays some constructs out differently). Without files: every .hpp/.inl/.cpp under
# include/ examples/ tests/ bench/ src/. Check (default): prints each file clang-format
# would change with its count of changed lines and exits 1 when there is one; --fix rewrites them
# in place (once, after merges: every branch in flight would conflict with a reformat);
# --self-test checks this script on a formatted and a misformatted file in a temporary folder.
set -u
root=$(cd "$(dirname "$0")/.." && pwd)
cf=${MMS_CLANG_FORMAT:-clang-format-19}
if ! command -v "$cf" >/dev/null 2>&1; then
  if [ "${CI:-}" = true ]; then echo "FAIL: $cf not found (Debian package clang-format-19), and CI=true must check"; exit 1; fi
  echo "skipped: $cf not found (Debian package clang-format-19)"
  exit 77
fi

fix=0 self=0 files=()
for a in "$@"; do
  case $a in
    --fix) fix=1 ;;
    --self-test) self=1 ;;
    -h|--help) sed -n '2,7p' "$0"; exit 0 ;;
    *) files+=("$a") ;;
  esac
done

# Lines of file $1 that clang-format (style from the .clang-format above it) would change.
changed_lines() {
  "$cf" --style=file "$1" | diff --unchanged-line-format= --old-line-format='x%L' --new-line-format= "$1" - | wc -l
}

if [ "$self" = 1 ]; then
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  cp "$root/.clang-format" "$work/"
  printf 'int twice(int x)\n{\n    const int y = 2 * x;\n    return y;\n}\n' >"$work/good.cpp"
  printf 'int twice( int x ) { return 2*x; }\nint   thrice(int x)\n{\n  return 3 * x;\n}\n' >"$work/bad.cpp"
  "$0" "$work/good.cpp" >/dev/null || { echo "FAIL: a formatted file was reported"; exit 1; }
  out=$("$0" "$work/bad.cpp") && { echo "FAIL: a misformatted file passed"; exit 1; }
  echo "$out" | grep -q "bad.cpp" || { echo "FAIL: the report does not name the misformatted file: $out"; exit 1; }
  "$0" --fix "$work/bad.cpp" >/dev/null
  "$0" "$work/bad.cpp" >/dev/null || { echo "FAIL: --fix left the file misformatted"; exit 1; }
  echo "ok: a formatted file passes, a misformatted one fails by name, --fix formats it"
  exit 0
fi

if [ ${#files[@]} -eq 0 ]; then
  cd "$root" || exit 1
  mapfile -t files < <(find include examples tests bench src -type f \( -name '*.hpp' -o -name '*.inl' -o -name '*.cpp' \) | sort)
fi
# One clang-format over every file first: when none would change, that is the answer (0.8
# core-seconds for the tree instead of 26 for a clang-format, diff and wc per file); otherwise the
# loop below names each file and counts its lines.
if [ ${#files[@]} -gt 0 ] && "$cf" --style=file --dry-run --Werror "${files[@]}" >/dev/null 2>&1; then
  [ "$fix" = 1 ] && { echo "format: 0 of ${#files[@]} files reformatted, 0 lines"; exit 0; }
  echo "ok: ${#files[@]} files match .clang-format"
  exit 0
fi
bad=0 lines=0
for f in "${files[@]}"; do
  n=$(changed_lines "$f")
  [ "$n" -eq 0 ] && continue
  if [ "$fix" = 1 ]; then
    "$cf" --style=file -i "$f"
    echo "formatted: $f ($n lines)"
  else
    echo "misformatted: $f ($n lines; scripts/format_check.sh --fix $f)"
  fi
  bad=$((bad + 1)) lines=$((lines + n))
done
if [ "$fix" = 1 ]; then
  echo "format: $bad of ${#files[@]} files reformatted, $lines lines"
  exit 0
fi
if [ "$bad" -gt 0 ]; then
  echo "FAIL: $bad of ${#files[@]} files differ from .clang-format ($lines lines)"
  exit 1
fi
echo "ok: ${#files[@]} files match .clang-format"
