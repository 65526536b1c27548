#!/usr/bin/env bash
# Checks the folder layering of rules.txt: usage check.sh SOURCE_DIR [BUILD_DIR]
#   - no file of a role folder includes a header of another role folder, and no CMakeLists.txt
#     of a role folder names a target defined in another role folder;
#   - no file of a "nobus" folder includes common/dds/;
#   - with BUILD_DIR: no "unlinked" library is on the named program's link line (build.ninja).
# Prints one line per violation and exits 1 if there is any.
set -u
src=$1 build=${2:-}
rules=$(dirname "$0")/rules.txt
fail=0
violation() { echo "layering: $*"; fail=1; }

roles=$(awk '$1 == "role" {print $2}' "$rules")
for from in $roles; do
  [[ -d $src/$from ]] || continue
  for to in $roles; do
    [[ $from == "$to" ]] && continue
    while IFS= read -r hit; do
      [[ -n $hit ]] && violation "$hit: the role $from includes the role $to (roles share only common/ and idl/)"
    done < <(grep -rnE --include='*.h' --include='*.cc' -- "#include[[:space:]]+\"$to/" "$src/$from" 2>/dev/null)
    # Targets the other role defines, named in this role's CMakeLists.txt files.
    targets=$(grep -rhoE --include=CMakeLists.txt -- "add_(library|executable)\([[:space:]]*[A-Za-z0-9_-]+" "$src/$to" 2>/dev/null |
              sed -E 's/add_(library|executable)\([[:space:]]*//' | sort -u)
    # Every token of a target_link_libraries / add_dependencies call (the first is the target
    # being linked; the rest are what it links).
    [[ -z $targets ]] && continue
    while IFS= read -r hit; do
      [[ -n $hit ]] && violation "$hit"
    done < <(grep -rnE --include=CMakeLists.txt -- "(target_link_libraries|add_dependencies)\(" "$src/$from" 2>/dev/null |
             awk -v targets="$targets" -v to="$to" -v from="$from" '
               BEGIN { n = split(targets, t, "\n"); for (i = 1; i <= n; ++i) bad[t[i]] = 1 }
               { line = $0; sub(/^[^:]*:[0-9]+:/, "", line); gsub(/[()]/, " ", line)
                 k = split(line, tok, /[ \t]+/); first = 1
                 for (i = 1; i <= k; ++i) {
                   if (tok[i] == "" || tok[i] ~ /^(target_link_libraries|add_dependencies)$/) continue
                   if (first) { first = 0; continue }
                   if (tok[i] in bad) { split($0, loc, ":"); print loc[1] ":" loc[2] ": the role " from " links " tok[i] ", a target of the role " to }
                 } }')
  done
done

for area in $(awk '$1 == "nobus" {print $2}' "$rules"); do
  [[ -d $src/$area ]] || continue
  while IFS= read -r hit; do
    [[ -n $hit ]] && violation "$hit: $area includes the transport (common/dds/)"
  done < <(grep -rnE --include='*.h' --include='*.cc' -- '#include[[:space:]]+"common/dds/' "$src/$area" 2>/dev/null)
done

if [[ -n $build ]]; then
  ninja_file=$build/build.ninja
  [[ -f $ninja_file ]] || { echo "layering: $ninja_file not found (configure with Ninja)"; exit 1; }
  while read -r _ program libs; do
    [[ -z ${program:-} ]] && continue
    # The program's link edge: "build bin/PROGRAM: CXX_EXECUTABLE_LINKER..." and its LINK_LIBRARIES line.
    line=$(awk -v p="bin/$program:" '$1 == "build" && $2 == p {found = 1} found && /LINK_LIBRARIES/ {print; exit}' "$ninja_file")
    [[ -n $line ]] || { violation "no link line for bin/$program in $ninja_file"; continue; }
    for lib in $libs; do
      if grep -qE "(^|[/ ])(lib)?$lib(\.a|\.so)" <<<"$line"; then violation "$program links $lib"; fi
    done
  done < <(awk '$1 == "unlinked"' "$rules")
fi
exit $fail
