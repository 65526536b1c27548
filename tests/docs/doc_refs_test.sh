#!/usr/bin/env bash
# The tree's references to the design all resolve (doc_refs.sh), and the check can fail: a tree
# with a missing page, a missing section and a citation of an outside design document gives
# exactly those three violations; the same tree mended gives none.
set -u
here=$(cd "$(dirname "$0")" && pwd)
src=$1
bash "$here/doc_refs.sh" "$src" || { echo "FAIL: references to the design that do not resolve (above)"; exit 1; }

tmp=$(mktemp -d "${TMPDIR:-/tmp}/gtos-docrefs.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/docs" "$tmp/common"
printf '# Title\n\n## The game\n\n```\n# not a heading\n```\nSee [x](other.md#the-game).\n' >"$tmp/docs/page.md"
printf '# Other\n\n## The game\n' >"$tmp/docs/other.md"
printf '// see docs/page.md#the-game and docs/other.md\n' >"$tmp/common/good.h"
printf '// see docs/missing.md\n// see docs/page.md#not-a-heading\n// the game (DESIGN §1)\n' >"$tmp/common/bad.h"
out=$(bash "$here/doc_refs.sh" "$tmp")
rc=$?
n=$(grep -c '^doc-refs:' <<<"$out")
if [[ $rc -ne 1 || $n -ne 3 ]]; then
  echo "FAIL: the check found $n violations (rc $rc) in a tree with 3:"; echo "$out"; exit 1
fi
rm "$tmp/common/bad.h"
bash "$here/doc_refs.sh" "$tmp" >/dev/null || { echo "FAIL: the mended tree does not pass"; exit 1; }
echo "PASS: every cited docs/ page and section exists, no outside design document is cited; the check fails on a bad tree"
