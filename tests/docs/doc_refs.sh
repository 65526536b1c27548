#!/usr/bin/env bash
# Checks that every reference to the design points into the repository: usage doc_refs.sh SRC_DIR
#   - every docs/<page>.md cited anywhere in the tree (and every <page>.md linked from docs/)
#     exists, and so does the heading its #anchor names (GitHub's anchors: the heading in lower
#     case, characters other than letters, digits, spaces, '-' and '_' dropped, spaces as '-');
#   - no file cites a design document a clone does not have (the DESIGN / STYLE / ALGORITHMS
#     pages and the reference folder they lived in). A line that names such a path on purpose says
#     "not a citation".
# Prints one line per violation and exits 1 if there is any.
set -u
src=$1
fail=0
violation() { echo "doc-refs: $*"; fail=1; }

if git -C "$src" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git -C "$src" ls-files --cached --others --exclude-standard | grep -v '^build')
else
  mapfile -t files < <(cd "$src" && find . -type f -not -path './build*' -not -path './.git/*' | sed 's|^\./||')
fi
self=tests/docs/

# The anchors of a Markdown file, one per line.
anchors() {
  awk '/^```/ {fence = !fence; next} !fence && /^#+ / {
         t = $0; sub(/^#+ +/, "", t); t = tolower(t); s = ""
         for (i = 1; i <= length(t); ++i) { c = substr(t, i, 1); if (c ~ /[a-z0-9 _-]/) s = s c }
         gsub(/ /, "-", s); print s }' "$1"
}

check_ref() {  # check_ref WHERE PAGE ANCHOR
  local where=$1 page=$2 anchor=$3
  if [[ ! -f $src/docs/$page ]]; then violation "$where: docs/$page does not exist"; return; fi
  [[ -z $anchor ]] && return
  anchors "$src/docs/$page" | grep -qxF -- "$anchor" || violation "$where: docs/$page has no section #$anchor"
}

# Text files only, this checker left out (it names the patterns).
paths=()
for f in "${files[@]}"; do
  [[ -f $src/$f && $f != "$self"* ]] && paths+=("$f")
done

# docs/<page>.md[#anchor], anywhere.
while IFS= read -r hit; do
  [[ -z $hit ]] && continue
  where=${hit%:*} ref=${hit##*:}
  page=${ref#docs/} anchor=""
  if [[ $page == *"#"* ]]; then anchor=${page#*#}; page=${page%%#*}; fi
  check_ref "$where" "$page" "$anchor"
done < <(cd "$src" && grep -InoE 'docs/[A-Za-z0-9_.-]+\.md(#[A-Za-z0-9_-]+)?' -- "${paths[@]}" 2>/dev/null)

# Links between the pages of docs/: [text](page.md#anchor), [text](#anchor).
while IFS= read -r hit; do
  [[ -z $hit ]] && continue
  f=${hit%%:*} rest=${hit#*:} line=${rest%%:*} ref=${rest#*:}
  ref=${ref#](} ref=${ref%)}
  page=$ref anchor=""
  if [[ $page == *"#"* ]]; then anchor=${page#*#}; page=${page%%#*}; fi
  [[ -z $page ]] && page=${f#docs/}
  check_ref "$f:$line" "$page" "$anchor"
done < <(cd "$src" && grep -noE '\]\([A-Za-z0-9_-]*(\.md)?(#[A-Za-z0-9_-]+)?\)' -- docs/*.md 2>/dev/null | grep -E '\.md|#')

# Citations of design documents a clone does not have.
while IFS= read -r hit; do
  [[ -z $hit ]] && continue
  [[ $hit == *"not a citation"* ]] && continue
  f=${hit%%:*} rest=${hit#*:}
  violation "$f:${rest%%:*}: cites a document outside the repository (point it into docs/)"
done < <(cd "$src" && grep -InE 'DESIGN §|DESIGN\.md|ALGORITHMS\.md|STYLE §|STYLE\.md|STYLE-ANCHORS|SIM-PLANNER-SPEC|PERFORMANCE\.md|DEPENDENCIES\.md|reference/golden|\.\./shared/|shared/(reference|tracks)' -- "${paths[@]}" 2>/dev/null)
exit $fail
