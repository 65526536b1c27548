#!/usr/bin/env bash
# Hostile input (issue 18), tried as a hostile user would, one class of input per run:
#   maps      malformed map YAMLs and images (pixel bombs from the header, wrong formats, FIFOs,
#             folders, names leaving the track folder, NaN and absurd numbers, YAML tricks)
#   agents    agent and vehicle files (FIFOs, folders, duplicate keys, extra documents,
#             non-scalar keys, NaN/inf, alias bombs, binary junk, oversized files)
#   configs   run and train configs (the same YAML tricks, a folder or FIFO as --config, sizes
#             whose products exceed the memory budget, bad values, an unknown track)
#   flags     command-line flags (NaN, inf, overflow, out of range), outputs onto inputs,
#             run ids that would be partition wildcards
#   rundirs   run directories (state.json tampered, re-signed with wrong types or short θ rows,
#             population.csv or config.yaml changed after the run wrote them, manifests damaged)
#   datasets  dataset sidecars and .npy files (wrong JSON types, duplicate keys, shapes that
#             overflow, NaN, truncation, names leaving the folder)
#   models    model and policy files (FIFOs, folders, junk, truncated, flipped bytes)
#   processes gtos run: SIGTERM forwarded and every child waited for; SIGKILL of gtos run ends
#             its children (parent-death signal); a worker of another run gets no task
#   bundles   racer bundles forged by one who knows the format (checksum made right): a subnormal
#             or NaN scale, a LiDAR rate of 0, a segment of 2^1000 s, decisions -1, a duplicate
#             key, 10,000 nested brackets, escape sequences in the run id, ... (issue 25)
#   bus       pulled models and bundles from an uncredentialed publisher (junk, a 16 MiB blob, a
#             sidecar that does not parse, forged bundles, a junk "newer version" hiding the real
#             one, --sha256); `gtos monitor` beside a peer publishing escape sequences, invalid
#             UTF-8 and 100,000 nested brackets (issue 25)
#   store     the job store path (a directory, a symlink loop, junk) refused before anything is
#             written; `gtos report` given one run twice, however spelled, or a copy; a race
#             track given with a trailing slash keeps its name (issue 25)
#   disk      a full disk (a tmpfs filled up, in a user and mount namespace): every writer names
#             "no space left on device" and the file (issue 25; skips without namespaces)
# Every input must give exit code 1 within the time limit (no hang, no crash), exactly one line on
# stderr that names the file or flag and matches the expected message, and leave every file of
# the case unchanged (nothing written, nothing half-written). The inputs are made here from the
# shipped files and the tiny pipeline run of tests/golden (no large files in the repository).
#
# usage: hostile_test.sh CLASS BIN_DIR DEPLOY_DIR TINY_RUN DOMAIN
set -u
class=$1 bin=$2 deploy=$3 tiny=$4 domain=$5
work=$(mktemp -d "${TMPDIR:-/tmp}/gtos-hostile-$class.XXXXXX")
export GTOS_DDS_DOMAIN=$domain
export CYCLONEDDS_URI="file://$deploy/dds/loopback.xml"
export GTOS_MEMORY_BUDGET_GIB=8   # the budget the configs are checked against, the same on every host
export GTOS_CACHE_DIR=${GTOS_CACHE_DIR:-$work/cache}
T=$deploy/tracks/Spielberg
AGENT=$deploy/agents/default.yaml
TINY_CONFIG=$(cd "$(dirname "$0")/.." && pwd)/golden/tiny.yaml
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null; done
  # The programs behind a killed `timeout` live on: end whatever still uses this case's folder.
  pkill -9 -f -- "$work/" 2>/dev/null
  wait 2>/dev/null
  if [[ ${keep:-0} == 0 ]]; then rm -rf "$work"; else echo "kept $work"; fi
}
trap cleanup EXIT

tried=0 failed=0
# snapshot DIR: every entry with type, size and mtime, and the SHA-256 of every regular file
snapshot() {
  [[ -e $1 ]] || { echo "(absent)"; return; }
  (cd "$1" && find . -printf '%p %y %s %T@\n' | sort && find . -type f -print0 | sort -z | xargs -0 -r sha256sum)
}
bad() { echo "FAIL [$class] $1: $2"; failed=$((failed + 1)); keep=1; }
# expect NAME REGEX WATCH_DIR CMD...: CMD exits 1 within 60 s with exactly one stderr line
# matching REGEX (grep -E), and nothing under WATCH_DIR changes.
expect() {
  local name=$1 regex=$2 watch=$3
  shift 3
  tried=$((tried + 1))
  local before after rc lines
  before=$(snapshot "$watch")
  timeout -k 5 60 "$@" >"$work/stdout" 2>"$work/stderr" </dev/null
  rc=$?
  after=$(snapshot "$watch")
  lines=$(grep -c '' "$work/stderr")
  if [[ $rc == 124 || $rc == 137 ]]; then
    bad "$name" "hung (killed after 60 s)"
  elif [[ $rc != 1 ]]; then
    bad "$name" "exit code $rc, expected 1; stderr: $(head -c 600 "$work/stderr")"
  elif [[ $lines != 1 ]]; then
    bad "$name" "$lines lines on stderr, expected one: $(head -c 600 "$work/stderr")"
  elif ! grep -Eq -- "$regex" "$work/stderr"; then
    bad "$name" "message does not match /$regex/: $(cat "$work/stderr")"
  elif [[ $before != "$after" ]]; then
    bad "$name" "files changed under $watch: $(diff <(echo "$before") <(echo "$after") | head -n 6 | tr '\n' ' ')"
  else
    echo "ok [$class] $name: $(cat "$work/stderr")"
  fi
}
# A fresh folder for a case.
case_dir() { rm -rf "$work/$1"; mkdir -p "$work/$1"; echo "$work/$1"; }
# A copy of the Spielberg track in a case folder: prints the track folder.
track_copy() { local d; d=$(case_dir "$1"); cp -r "$T" "$d/"; echo "$d/Spielberg"; }
# A copy of the tiny run (tests/golden): prints the run folder.
run_copy() { local d; d=$(case_dir "$1"); cp -r "$tiny" "$d/run"; echo "$d/run"; }
# re-sign DIR: puts the right SHA-256 of its content into DIR/synthesize/state.json (the state is
# one line of compact JSON with sorted keys; its hash is over the text without the "sha256" field).
resign_state() {
  local f=$1/synthesize/state.json body sha
  body=$(sed 's/,"sha256":"[0-9a-f]*"//' "$f")
  sha=$(printf '%s' "$body" | sha256sum | cut -d' ' -f1)
  printf '%s\n' "$body" | sed "s/,\"version\":/,\"sha256\":\"$sha\",\"version\":/" >"$f"
}
# The sidecar's SHA-256 of a dataset file brought up to date after it was changed on purpose.
rehash_npy() {  # rehash_npy DATASET_DIR FILE OLD_SHA
  local new
  new=$(sha256sum "$1/$2" | cut -d' ' -f1)
  sed -i "s/$3/$new/" "$1/regret_dataset.json"
}
png_header() {  # png_header WIDTH HEIGHT: a PNG signature and an IHDR chunk claiming that size
  printf '\x89PNG\r\n\x1a\n\x00\x00\x00\x0dIHDR'
  printf "$(printf '\\x%02x\\x%02x\\x%02x\\x%02x' $(($1 >> 24 & 255)) $(($1 >> 16 & 255)) $(($1 >> 8 & 255)) $(($1 & 255)))"
  printf "$(printf '\\x%02x\\x%02x\\x%02x\\x%02x' $(($2 >> 24 & 255)) $(($2 >> 16 & 255)) $(($2 >> 8 & 255)) $(($2 & 255)))"
  printf '\x08\x00\x00\x00\x00\x00\x00\x00\x00'
  head -c 4096 /dev/zero
}
alias_bomb() {  # a billion laughs: 9 levels of 9 aliases
  echo 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]'
  local prev=a l
  for l in b c d e f g h i; do
    echo "$l: &$l [*$prev,*$prev,*$prev,*$prev,*$prev,*$prev,*$prev,*$prev,*$prev]"
    prev=$l
  done
}

case $class in
# ---------------------------------------------------------------------------------------------
maps)
  t=$(track_copy bomb); png_header 20000 20000 >"$t/Spielberg_map.png"
  expect png-pixel-bomb "Spielberg_map.png: map image is 20000 x 20000 pixels, more than the 16777216 .*downscale it" "$work/bomb" "$bin/gtos" sim --track "$t"
  t=$(track_copy tall); png_header 2 70000 >"$t/Spielberg_map.png"
  expect png-one-side-too-long "Spielberg_map.png: map image is 2 x 70000 pixels" "$work/tall" "$bin/gtos" sim --track "$t"
  t=$(track_copy zero); png_header 0 0 >"$t/Spielberg_map.png"
  expect png-zero-size "Spielberg_map.png: map image is too small" "$work/zero" "$bin/gtos" sim --track "$t"
  t=$(track_copy huge32); png_header 4294967295 4294967295 >"$t/Spielberg_map.png"
  expect png-2^32-side "Spielberg_map.png: map image is 4294967295 x 4294967295 pixels" "$work/huge32" "$bin/gtos" sim --track "$t"
  t=$(track_copy trunc); head -c 100 "$T/Spielberg_map.png" >"$t/Spielberg_map.png"
  expect png-truncated "Spielberg_map.png: truncated PNG \(chunk 'IDAT' runs past the end of the file\)" "$work/trunc" "$bin/gtos" sim --track "$t"
  t=$(track_copy crc); printf 'Z' | dd of="$t/Spielberg_map.png" bs=1 seek=30000 conv=notrunc 2>/dev/null
  expect png-flipped-byte "Spielberg_map.png: corrupt PNG \(CRC of chunk 'IDAT' does not match\)" "$work/crc" "$bin/gtos" sim --track "$t"
  t=$(track_copy noiend); head -c -12 "$T/Spielberg_map.png" >"$t/Spielberg_map.png"
  expect png-no-iend "Spielberg_map.png: truncated PNG \(no IEND chunk" "$work/noiend" "$bin/gtos" sim --track "$t"
  t=$(track_copy noihdr); { printf '\x89PNG\r\n\x1a\n\x00\x00\x00\x0dJUNK'; head -c 64 /dev/zero; } >"$t/Spielberg_map.png"
  expect png-no-ihdr "Spielberg_map.png: not a valid PNG \(no IHDR chunk first\)" "$work/noihdr" "$bin/gtos" sim --track "$t"
  t=$(track_copy pgm); { printf 'P5\n# a comment\n20000 20000\n255\n'; head -c 64 /dev/zero; } >"$t/Spielberg_map.png"
  expect pgm-pixel-bomb "Spielberg_map.png: map image is 20000 x 20000 pixels" "$work/pgm" "$bin/gtos" sim --track "$t"
  t=$(track_copy pgmjunk); printf 'P5\n# only a comment' >"$t/Spielberg_map.png"
  expect pgm-header-without-size "Spielberg_map.png: not a valid PGM/PPM header" "$work/pgmjunk" "$bin/gtos" sim --track "$t"
  t=$(track_copy jpeg); { printf '\xff\xd8\xff\xe0\x00\x10JFIF'; head -c 64 /dev/zero; } >"$t/Spielberg_map.png"
  expect jpeg-not-png "Spielberg_map.png: not a PNG or PGM image" "$work/jpeg" "$bin/gtos" sim --track "$t"
  t=$(track_copy empty); : >"$t/Spielberg_map.png"
  expect empty-image "Spielberg_map.png: not a PNG or PGM image" "$work/empty" "$bin/gtos" sim --track "$t"
  t=$(track_copy fifo); rm "$t/Spielberg_map.png"; mkfifo "$t/Spielberg_map.png"
  expect image-is-fifo "Spielberg_map.png: map image is a FIFO, not a regular file" "$work/fifo" "$bin/gtos" sim --track "$t"
  t=$(track_copy imgdir); rm "$t/Spielberg_map.png"; mkdir "$t/Spielberg_map.png"
  expect image-is-folder "Spielberg_map.png: map image is a directory \(pass a file\)" "$work/imgdir" "$bin/gtos" sim --track "$t"
  t=$(track_copy abs); sed -i 's|^image:.*|image: /dev/zero|' "$t/Spielberg_map.yaml"
  expect image-absolute "Spielberg_map.yaml: 'image' = '/dev/zero' must name a file in the map's folder" "$work/abs" "$bin/gtos" sim --track "$t"
  t=$(track_copy up); sed -i 's|^image:.*|image: ../../Spielberg/Spielberg_map.png|' "$t/Spielberg_map.yaml"
  expect image-dotdot "Spielberg_map.yaml: 'image' = '../../Spielberg/Spielberg_map.png' must name a file in the map's folder" "$work/up" "$bin/gtos" sim --track "$t"
  t=$(track_copy imglist); sed -i 's|^image:.*|image: [a.png, b.png]|' "$t/Spielberg_map.yaml"
  expect image-list "Spielberg_map.yaml: missing key 'image'" "$work/imglist" "$bin/gtos" sim --track "$t"
  t=$(track_copy dup); echo "resolution: 0.1" >>"$t/Spielberg_map.yaml"
  expect duplicate-key "Spielberg_map.yaml: key 'resolution' appears twice in one mapping at line 7; keep one" "$work/dup" "$bin/gtos" sim --track "$t"
  t=$(track_copy docs); printf -- '---\nresolution: 1.0\n' >>"$t/Spielberg_map.yaml"
  expect second-document "Spielberg_map.yaml: holds 2 YAML documents" "$work/docs" "$bin/gtos" sim --track "$t"
  t=$(track_copy seqkey); echo "[1, 2]: 3" >>"$t/Spielberg_map.yaml"
  expect sequence-key "Spielberg_map.yaml: a mapping key at line 7 is a list, a mapping or null" "$work/seqkey" "$bin/gtos" sim --track "$t"
  t=$(track_copy nullkey); echo "~: 3" >>"$t/Spielberg_map.yaml"
  expect null-key "Spielberg_map.yaml: a mapping key at line 7 is a list, a mapping or null" "$work/nullkey" "$bin/gtos" sim --track "$t"
  t=$(track_copy nanres); sed -i 's|^resolution:.*|resolution: .nan|' "$t/Spielberg_map.yaml"
  expect resolution-nan "Spielberg_map.yaml: key 'resolution': expected a number" "$work/nanres" "$bin/gtos" sim --track "$t"
  t=$(track_copy tinyres); sed -i 's|^resolution:.*|resolution: 1e-300|' "$t/Spielberg_map.yaml"
  expect resolution-tiny "Spielberg_map.yaml: 'resolution' must be a positive number of metres per pixel in \[0.0001, 100\]" "$work/tinyres" "$bin/gtos" sim --track "$t"
  t=$(track_copy infres); sed -i 's|^resolution:.*|resolution: 1e999|' "$t/Spielberg_map.yaml"
  expect resolution-overflow "Spielberg_map.yaml: key 'resolution': expected a number" "$work/infres" "$bin/gtos" sim --track "$t"
  t=$(track_copy nanorigin); sed -i 's|^origin:.*|origin: [nan, 0, 0]|' "$t/Spielberg_map.yaml"
  expect origin-nan "Spielberg_map.yaml: 'origin' must be a list of three finite numbers" "$work/nanorigin" "$bin/gtos" sim --track "$t"
  t=$(track_copy farorigin); sed -i 's|^origin:.*|origin: [1e300, 0, 0]|' "$t/Spielberg_map.yaml"
  expect origin-far "Spielberg_map.yaml: 'origin' values must be finite \(\|x\|, \|y\| <= 1e6 m" "$work/farorigin" "$bin/gtos" sim --track "$t"
  t=$(track_copy origin2); sed -i 's|^origin:.*|origin: [1, 2]|' "$t/Spielberg_map.yaml"
  expect origin-two-values "Spielberg_map.yaml: 'origin' must be a list of three numbers" "$work/origin2" "$bin/gtos" sim --track "$t"
  t=$(track_copy negate); sed -i 's|^negate:.*|negate: 2|' "$t/Spielberg_map.yaml"
  expect negate-2 "Spielberg_map.yaml: 'negate' must be 0 or 1" "$work/negate" "$bin/gtos" sim --track "$t"
  t=$(track_copy thresh); sed -i 's|^occupied_thresh:.*|occupied_thresh: 1.5|' "$t/Spielberg_map.yaml"
  expect threshold-above-1 "Spielberg_map.yaml: thresholds must satisfy" "$work/thresh" "$bin/gtos" sim --track "$t"
  t=$(track_copy yamlfifo); rm "$t/Spielberg_map.yaml"; mkfifo "$t/Spielberg_map.yaml"
  expect map-yaml-fifo "Spielberg_map.yaml: map YAML is a FIFO, not a regular file" "$work/yamlfifo" "$bin/gtos" sim --track "$t"
  t=$(track_copy yamldir); rm "$t/Spielberg_map.yaml"; mkdir "$t/Spielberg_map.yaml"
  expect map-yaml-folder "Spielberg_map.yaml: map YAML is a directory \(pass a file\)" "$work/yamldir" "$bin/gtos" sim --track "$t"
  t=$(track_copy bigyaml); { cat "$T/Spielberg_map.yaml"; head -c 1100000 /dev/zero | tr '\0' '#'; echo; } >"$t/Spielberg_map.yaml"
  expect map-yaml-oversized "Spielberg_map.yaml: map YAML is [0-9]+ bytes, more than the 1.0 MiB this reader accepts" "$work/bigyaml" "$bin/gtos" sim --track "$t"
  t=$(track_copy bomb2); { cat "$T/Spielberg_map.yaml"; alias_bomb | sed 's/^/x/'; } >"$t/Spielberg_map.yaml"
  expect map-yaml-alias-bomb "Spielberg_map.yaml: more than 100000 YAML nodes" "$work/bomb2" "$bin/gtos" sim --track "$t"
  t=$(track_copy deep); { cat "$T/Spielberg_map.yaml"; printf 'deep: '; printf '[%.0s' $(seq 1 100); printf ']%.0s' $(seq 1 100); echo; } >"$t/Spielberg_map.yaml"
  expect map-yaml-deep "Spielberg_map.yaml: YAML nested deeper than 64 levels" "$work/deep" "$bin/gtos" sim --track "$t"
  t=$(track_copy clfifo); rm "$t/Spielberg_centerline.csv"; mkfifo "$t/Spielberg_centerline.csv"
  expect centerline-fifo "Spielberg_centerline.csv: file is a FIFO, not a regular file" "$work/clfifo" "$bin/gtos" sim --track "$t"
  t=$(track_copy rldir); rm "$t/Spielberg_raceline.csv"; mkdir "$t/Spielberg_raceline.csv"
  expect raceline-folder "Spielberg_raceline.csv: file is a directory" "$work/rldir" "$bin/gtos" sim --track "$t"
  t=$(track_copy clinf); sed -i '5s/^[^,]*,/1e999,/' "$t/Spielberg_centerline.csv"
  expect centerline-overflow "Spielberg_centerline.csv:5: field 1 '1e999' is not a number" "$work/clinf" "$bin/gtos" sim --track "$t"
  t=$(track_copy twomaps); mv "$t" "$work/twomaps/Renamed"; cp "$work/twomaps/Renamed/Spielberg_map.yaml" "$work/twomaps/Renamed/Other_map.yaml"
  expect two-map-yamls "Renamed: expected one <Name>_map.yaml in the track folder, found 2" "$work/twomaps" "$bin/gtos" sim --track "$work/twomaps/Renamed"
  ;;
# ---------------------------------------------------------------------------------------------
agents)
  d=$(case_dir agents)
  ok_agent=$(cat "$AGENT")
  agent_case() {  # agent_case NAME REGEX: the text on stdin is the ego agent of a race
    local name=$1 regex=$2
    cat >"$d/$name.yaml"
    expect "agent-$name" "$regex" "$d" "$bin/gtos" race --track "$T" --ego "$d/$name.yaml" --opp "$AGENT" --duration 0.1
  }
  agent_case duplicate "duplicate.yaml: key 'w_mc' appears twice in one mapping at line [0-9]+; keep one" < <(printf '%s\nw_mc: 4.0\n' "$ok_agent")
  agent_case two-docs "two-docs.yaml: holds 2 YAML documents" < <(printf '%s\n---\ngamma: 0.7\n' "$ok_agent")
  agent_case seq-key "seq-key.yaml: a mapping key at line [0-9]+ is a list, a mapping or null" < <(printf '%s\n[1, 2]: 3\n' "$ok_agent")
  agent_case map-key "map-key.yaml: a mapping key at line [0-9]+ is a list, a mapping or null" < <(printf '%s\n{a: 1}: 3\n' "$ok_agent")
  agent_case null-key "null-key.yaml: a mapping key" < <(printf '%s\n? \n: 3\n' "$ok_agent")
  agent_case nan-yaml "nan-yaml.yaml: 'gamma' must be a number, got '.nan'" < <(sed 's/^gamma:.*/gamma: .nan/' "$AGENT")
  agent_case nan-text "nan-text.yaml: 'gamma' must be a number, got 'nan'" < <(sed 's/^gamma:.*/gamma: nan/' "$AGENT")
  agent_case inf "inf.yaml: 'w_mc' must be a number, got 'inf'" < <(sed 's/^w_mc:.*/w_mc: inf/' "$AGENT")
  agent_case overflow "overflow.yaml: 'w_mc' must be a number, got '1e999'" < <(sed 's/^w_mc:.*/w_mc: 1e999/' "$AGENT")
  agent_case list-value "list-value.yaml: 'w_mc' must be a number, got a list or mapping" < <(sed 's/^w_mc:.*/w_mc: [3, 4]/' "$AGENT")
  agent_case map-value "map-value.yaml: 'w_mc' must be a number, got a list or mapping" < <(sed 's/^w_mc:.*/w_mc: {a: 1}/' "$AGENT")
  agent_case hex "hex.yaml: 'w_mc' must be a number, got '0x10'" < <(sed 's/^w_mc:.*/w_mc: 0x10/' "$AGENT")
  agent_case out-of-box "out-of-box.yaml: 'w_mc' = 11 is outside \[1, 10\]" < <(sed 's/^w_mc:.*/w_mc: 11/' "$AGENT")
  agent_case gamma-low "gamma-low.yaml: 'gamma' = 0.1 is outside \[0.6, 1\]" < <(sed 's/^gamma:.*/gamma: 0.1/' "$AGENT")
  agent_case block-scalar "block-scalar.yaml: 'w_v1' must be a number, got 'line one\\\\x0Aline two" < <(printf 'w_v1: |\n  line one\n  line two\n')
  agent_case control-key "control-key.yaml: unknown key 'evil\\\\x0Akey\\\\x1B\[31m'" < <(printf '"evil\\nkey\\x1b[31m": 1\n')
  agent_case missing-key "missing-key.yaml: missing key 'w_v2'" < <(grep -v '^w_v2' "$AGENT")
  agent_case unknown-key "unknown-key.yaml: unknown key 'w_x'" < <(printf '%s\nw_x: 1\n' "$ok_agent")
  agent_case empty "empty.yaml: expected a mapping with keys gamma" < <(:)
  agent_case top-list "top-list.yaml: expected a mapping with keys gamma" < <(printf -- '- 1\n- 2\n')
  agent_case binary "binary.yaml: (malformed YAML|expected a mapping|unknown key|holds [0-9]+ YAML documents|a mapping key)" < <(head -c 3000 /dev/urandom | tr -d '\n')
  agent_case unclosed "unclosed.yaml: malformed YAML at line [0-9]+" < <(printf 'gamma: [1,\n')
  agent_case alias-bomb "alias-bomb.yaml: more than 100000 YAML nodes" < <(alias_bomb)
  agent_case oversized "oversized.yaml: agent file is [0-9]+ bytes, more than the 1.0 MiB this reader accepts" < <({ printf '%s\n' "$ok_agent"; head -c 1100000 /dev/zero | tr '\0' '#'; echo; })
  mkfifo "$d/fifo.yaml"
  expect agent-fifo "fifo.yaml: agent file is a FIFO, not a regular file \(pass a regular file\)" "$d" \
    "$bin/gtos" race --track "$T" --ego "$d/fifo.yaml" --opp "$AGENT" --duration 0.1
  mkdir "$d/folder.yaml"
  expect agent-folder "folder.yaml: agent file is a directory \(pass a file\)" "$d" \
    "$bin/gtos" race --track "$T" --ego "$AGENT" --opp "$d/folder.yaml" --duration 0.1
  expect agent-missing "nowhere.yaml: agent file not found" "$d" \
    "$bin/gtos" race --track "$T" --ego "$d/nowhere.yaml" --opp "$AGENT" --duration 0.1
  expect agent-dev-zero "/dev/zero: agent file is a device, not a regular file" "$d" \
    "$bin/gtos" sim --track "$T" --agent /dev/zero --laps 1
  # Vehicle parameter files go through the same reader.
  vehicle_case() {
    local name=$1 regex=$2
    cat >"$d/v-$name.yaml"
    expect "vehicle-$name" "$regex" "$d" "$bin/gtos" sim --track "$T" --vehicle "$d/v-$name.yaml" --laps 1
  }
  vehicle_case duplicate "v-duplicate.yaml: key 'mu' appears twice in one mapping at line 2; keep one" < <(printf 'mu: 1.0\nmu: 2.0\n')
  vehicle_case minus-inf "v-minus-inf.yaml: 's_min' must be a number, got '-.inf'" < <(printf 's_min: -.inf\n')
  vehicle_case delay-float "v-delay-float.yaml: 'steer_delay_steps' must be an integer, got '1e9'" < <(printf 'steer_delay_steps: 1e9\n')
  vehicle_case delay-overflow "v-delay-overflow.yaml: 'steer_delay_steps' must be an integer" < <(printf 'steer_delay_steps: 99999999999\n')
  vehicle_case seq-key "v-seq-key.yaml: a mapping key at line 1 is a list" < <(printf '[mu]: 1\n')
  vehicle_case two-docs "v-two-docs.yaml: holds 2 YAML documents" < <(printf 'mu: 1\n---\nmu: 2\n')
  mkfifo "$d/v-fifo.yaml"
  expect vehicle-fifo "v-fifo.yaml: vehicle parameter file is a FIFO" "$d" "$bin/gtos" sim --track "$T" --vehicle "$d/v-fifo.yaml"
  ;;
# ---------------------------------------------------------------------------------------------
configs)
  d=$(case_dir configs)
  config_case() {  # config_case NAME REGEX: the text on stdin is a run config; the run dir must not appear
    local name=$1 regex=$2
    cat >"$d/$name.yaml"
    expect "config-$name" "$regex" "$d" "$bin/gtos-coordinator" run --config "$d/$name.yaml" --run-dir "$d/run-$name" \
      --deploy-dir "$deploy" --quiet
  }
  config_case dup-key "dup-key.yaml: key 'population' appears twice" < <(printf 'synthesize: {population: 8, population: 9}\n')
  config_case dup-section "dup-section.yaml: key 'run' appears twice in one mapping at line 2" < <(printf 'run: {seed: 1}\nrun: {seed: 2}\n')
  config_case two-docs "two-docs.yaml: holds 2 YAML documents" < <(printf 'run: {seed: 1}\n---\nrun: {seed: 2}\n')
  config_case seq-key "seq-key.yaml: a mapping key at line 1 is a list, a mapping or null" < <(printf '[1, 2]: 3\n')
  config_case nested-map-key "nested-map-key.yaml: a mapping key at line 2" < <(printf 'synthesize:\n  {a: 1}: 2\n')
  config_case pop-x-scenarios \
    "pop-x-scenarios.yaml: the synthesize stage of this config needs about .*, more than the memory budget of 8.0 GiB .*lower synthesize.population x synthesize.scenarios \(now 100000 x 100000\)" < <(printf 'synthesize: {population: 100000, scenarios: 100000}\n')
  config_case gens-x-pop \
    "gens-x-pop.yaml: the synthesize stage of this config needs about .*synthesize.generations x synthesize.population \(now 100000 x 1000\)" < <(printf 'synthesize: {generations: 100000, population: 1000}\n')
  config_case dpp-trees "dpp-trees.yaml: the enumerate stage of this config needs about .*lower synthesize.dpp_size \(now 10000" < <(printf 'synthesize: {dpp_size: 10000}\n')
  config_case deep-trees "deep-trees.yaml: the enumerate stage .*enumerate.segments \(now 6\)" < <(printf 'enumerate: {segments: 6}\n')
  config_case hidden-widths \
    "hidden-widths.yaml: train.hidden = \[65536, 65536, 65536\] with train.batch_size = 1024 needs about .* to train, more than the memory budget of 8.0 GiB" < <(printf 'train: {hidden: [65536, 65536, 65536]}\n')
  config_case batch-x-widths "batch-x-widths.yaml: train.hidden = \[4096, .*needs about .*use fewer or narrower hidden layers" \
    < <(printf 'train: {hidden: [4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096], batch_size: 1048576}\n')
  config_case race-starts \
    "race-starts.yaml: the race stage of this config needs about .*lower race.lines x race.sides \(now 100000 x 2\)" < <(printf 'race: {lines: 100000, sides: 2}\nsynthesize: {eval_dpp_size: 100}\n')
  config_case nan "nan.yaml: synthesize.sigma0 = nan is outside" < <(printf 'synthesize: {sigma0: .nan}\n')
  config_case inf "inf.yaml: synthesize.segment_s = inf is outside" < <(printf 'synthesize: {segment_s: .inf}\n')
  config_case int-as-float "int-as-float.yaml: synthesize.population: expected an integer, got '1e3'" < <(printf 'synthesize: {population: 1e3}\n')
  config_case negative-seed "negative-seed.yaml: run.seed: expected an integer in \[0, 9223372036854775807\]" < <(printf 'run: {seed: -1}\n')
  config_case seed-overflow "seed-overflow.yaml: run.seed: expected an integer" < <(printf 'run: {seed: 99999999999999999999}\n')
  config_case unknown-track "run.track = 'NoSuchTrack': no such folder, nor a shipped track" < <(printf 'run: {track: NoSuchTrack}\n')
  config_case track-newline "run.track = 'a\\\\nb': no such folder" < <(printf 'run: {track: "a\\nb"}\n')
  config_case train-list "train-list.yaml: 'train' must be a mapping" < <(printf 'train: [1, 2]\n')
  config_case hidden-scalar "hidden-scalar.yaml: train.hidden: expected a list of integers" < <(printf 'train: {hidden: 2048}\n')
  config_case opponents-twice "race.opponents = \"non_gt,non_gt\": 'non_gt' is listed twice" < <(printf 'race: {opponents: "non_gt,non_gt"}\n')
  config_case block-scalar "block-scalar.yaml: (synthesize.population: expected an integer|malformed YAML)" < <(printf 'synthesize: {population: |\n    8\n    9\n  }\n')
  config_case alias-bomb "alias-bomb.yaml: more than 100000 YAML nodes" < <(alias_bomb)
  config_case oversized \
    "oversized.yaml: config file is [0-9]+ bytes, more than the 1.0 MiB this reader accepts" < <({ echo "run: {seed: 1}"; head -c 1100000 /dev/zero | tr '\0' '#'; echo; })
  mkdir "$d/folder"
  expect config-folder "folder: config file is a directory \(pass a file\)" "$d" \
    "$bin/gtos-coordinator" run --config "$d/folder" --run-dir "$d/run-folder" --deploy-dir "$deploy"
  mkfifo "$d/fifo.yaml"
  expect config-fifo "fifo.yaml: config file is a FIFO, not a regular file" "$d" \
    "$bin/gtos-coordinator" run --config "$d/fifo.yaml" --run-dir "$d/run-fifo" --deploy-dir "$deploy"
  expect gtos-run-config-folder "folder: config file is a directory \(pass a file\)" "$d" \
    "$bin/gtos" run --config "$d/folder" --run-dir "$d/run-gtos" --deploy-dir "$deploy"
  printf 'train: {epochs: 5, epochs: 6}\n' >"$d/train-dup.yaml"
  expect trainer-config-dup "train-dup.yaml: key 'epochs' appears twice" "$d" \
    "$bin/gtos-trainer" --config "$d/train-dup.yaml" --dataset "$tiny" --out "$d/trainer-out" --quiet
  expect trainer-config-folder "folder: config file is a directory" "$d" \
    "$bin/gtos-trainer" --config "$d/folder" --dataset "$tiny" --out "$d/trainer-out" --quiet
  printf 'run: {seed: 1}\n' >"$d/ok.yaml"
  expect budget-env-junk "GTOS_MEMORY_BUDGET_GIB='lots': expected a positive number of GiB" "$d" \
    env GTOS_MEMORY_BUDGET_GIB=lots "$bin/gtos-coordinator" run --config "$d/ok.yaml" --run-dir "$d/run-env" --deploy-dir "$deploy"
  ;;
# ---------------------------------------------------------------------------------------------
flags)
  d=$(case_dir flags)
  expect sim-speed-scale-nan "gtos: error: --speed-scale: 'nan' is not finite; give a number in \[0.05, 2\] \(see gtos --help\)" "$d" \
    "$bin/gtos" sim --track "$T" --speed-scale nan
  expect sim-start-d-inf "gtos: error: --start-d: 'inf' is not finite" "$d" "$bin/gtos" sim --track "$T" --start-d inf
  expect sim-time-limit-neg-nan "gtos: error: --time-limit: '-nan' is not finite" "$d" "$bin/gtos" sim --track "$T" --time-limit -nan
  expect sim-start-s-overflow "gtos: error: --start-s: '1e999' is not a number" "$d" "$bin/gtos" sim --track "$T" --start-s 1e999
  expect sim-lookahead-nan "gtos: error: --lookahead-min: 'NaN' is not finite" "$d" "$bin/gtos" sim --track "$T" --lookahead-min NaN
  expect sim-lookahead-order "gtos: error: sim: --lookahead-min 3.000000 exceeds --lookahead-max 1.000000" "$d" \
    "$bin/gtos" sim --track "$T" --lookahead-min 3 --lookahead-max 1
  expect sim-laps-overflow "gtos: error: --laps: .*\(see gtos --help\)" "$d" "$bin/gtos" sim --track "$T" --laps 99999999999
  expect sim-laps-zero "gtos: error: --laps: .*not in range" "$d" "$bin/gtos" sim --track "$T" --laps 0
  expect sim-unknown-flag "gtos: error: The following arguments? (was|were) not expected: .*--lapz" "$d" "$bin/gtos" sim --track "$T" --lapz 3
  expect race-duration-nan "gtos: error: --duration: 'nan' is not finite" "$d" \
    "$bin/gtos" race --track "$T" --ego "$AGENT" --opp "$AGENT" --duration nan
  expect race-duration-huge "gtos: error: --duration: 1e9 is outside \[0.01, 3600\]" "$d" \
    "$bin/gtos" race --track "$T" --ego "$AGENT" --opp "$AGENT" --duration 1e9
  expect race-v0-inf "gtos: error: --v0: 'inf' is not finite" "$d" "$bin/gtos" race --track "$T" --ego "$AGENT" --opp "$AGENT" --v0 inf
  expect race-lidar-nan "gtos: error: --lidar-hz: 'nan' is not finite" "$d" \
    "$bin/gtos" race --track "$T" --ego "$AGENT" --opp "$AGENT" --lidar-hz nan
  expect raceline-step-nan "gtos: error: --step: 'nan' is not finite" "$d" "$bin/gtos" raceline --track "$T" --out "$d/rl.csv" --step nan
  expect raceline-vcap-inf "gtos: error: --v-cap: 'inf' is not finite" "$d" "$bin/gtos" raceline --track "$T" --out "$d/rl.csv" --v-cap inf
  expect pull-timeout-nan "gtos: error: --timeout: 'nan' is not finite" "$d" "$bin/gtos" pull-model --out "$d/m.gtosnn" --timeout nan
  expect monitor-wait-inf "gtos: error: --wait: 'inf' is not finite" "$d" "$bin/gtos" monitor --once --wait inf
  expect monitor-seconds-nan "gtos: error: --seconds: 'nan' is not finite" "$d" "$bin/gtos" monitor --seconds nan
  expect coord-lease-nan "gtos-coordinator: error: --lease-s: 'nan' is not finite" "$d" \
    "$bin/gtos-coordinator" run --config "$TINY_CONFIG" --run-dir "$d/run" --lease-s nan
  expect coord-timeout-inf "gtos-coordinator: error: --worker-timeout-s: 'inf' is not finite" "$d" \
    "$bin/gtos-coordinator" run --config "$TINY_CONFIG" --run-dir "$d/run" --worker-timeout-s inf
  expect coord-run-id-wildcard "gtos-coordinator: error: --run-id 'a\*' may hold only letters, digits" "$d" \
    "$bin/gtos-coordinator" run --config "$TINY_CONFIG" --run-dir "$d/run" --run-id 'a*' --deploy-dir "$deploy"
  expect coord-missing-model "gtos-coordinator: error: .*nowhere.gtosnn: --model not found" "$d" \
    "$bin/gtos-coordinator" run --config "$TINY_CONFIG" --run-dir "$d/run" --model "$d/nowhere.gtosnn" --deploy-dir "$deploy"
  expect coord-unknown-stage "gtos-coordinator: error: --stages: unknown stage 'synth'" "$d" \
    "$bin/gtos-coordinator" run --config "$TINY_CONFIG" --run-dir "$d/run" --stages synth --deploy-dir "$deploy"
  expect worker-run-id-wildcard "gtos-worker: error: --run-id 'gtos.run.\*' may hold only letters" "$d" \
    "$bin/gtos-worker" --run-id 'gtos.run.*' --cache "$d/cache" --quiet
  expect worker-threads-zero "gtos-worker: error: --threads: .*not in range" "$d" "$bin/gtos-worker" --threads 0
  expect trainer-ppo-lr-nan "gtos-trainer ppo: error: --lr: 'nan' is not finite" "$d" \
    "$bin/gtos-trainer" ppo --env cartpole --out "$d/ppo" --lr nan
  # Outputs onto inputs, outputs onto each other.
  t=$(track_copy out1); cp "$AGENT" "$work/out1/agent.yaml"; ln -s "$t/Spielberg_centerline.csv" "$work/out1/link.png"
  expect render-onto-map "Spielberg_map.png: --render would overwrite the input .*Spielberg_map.png \(write the output to another path\)" "$work/out1" \
    "$bin/gtos" sim --track "$t" --render "$t/Spielberg_map.png"
  expect render-onto-agent "agent.yaml: --render would overwrite the input .*agent.yaml" "$work/out1" \
    "$bin/gtos" sim --track "$t" --agent "$work/out1/agent.yaml" --render "$work/out1/agent.yaml"
  expect race-video-onto-agent "agent.yaml: --video would overwrite the input" "$work/out1" \
    "$bin/gtos" race --track "$t" --ego "$work/out1/agent.yaml" --opp "$AGENT" --video "$work/out1/agent.yaml"
  expect race-render-is-video "same.avi: --video and --render name the same file" "$work/out1" \
    "$bin/gtos" race --track "$t" --ego "$AGENT" --opp "$AGENT" --render "$work/out1/same.avi" --video "$work/out1/same.avi"
  expect raceline-out-onto-raceline "Spielberg_raceline.csv: --out would overwrite the input" "$work/out1" \
    "$bin/gtos" raceline --track "$t" --out "$t/Spielberg_raceline.csv"
  expect render-through-symlink-onto-centerline "link.png: --render would overwrite the input .*Spielberg_centerline.csv" "$work/out1" \
    "$bin/gtos" sim --track "$t" --render "$work/out1/link.png"
  r=$(run_copy out2)
  expect trainer-out-onto-config "train_config.yaml: --out would overwrite the input" "$work/out2" \
    "$bin/gtos-trainer" --dataset "$r" --out "$r" --config "$r/model/train_config.yaml" --quiet
  expect replay-render-onto-population "population.csv: --render would overwrite the input" "$work/out2" \
    "$bin/gtos" race-replay --run "$r" --start 0 --render "$r/population.csv" --deploy-dir "$deploy"
  expect replay-video-onto-model "regret_mlp.gtosnn: --video would overwrite the input" "$work/out2" \
    "$bin/gtos" race-replay --run "$r" --start 0 --video "$r/model/regret_mlp.gtosnn" --deploy-dir "$deploy"
  expect pull-model-out-is-folder "gtos: error: .*/: --out needs a file name" "$work/out2" \
    "$bin/gtos" pull-model --out "$work/out2/" --timeout 1
  # One check for the pull timeout of `gtos race --pull` and `gtos pull-model` (issue 25).
  for v in nan 1e30 -1 0; do
    expect "race-pull-timeout-$v" "gtos: error: --pull-timeout: ('$v' is not finite|$v is outside \[0.01, 86400\])" "$d" \
      "$bin/gtos" race --pull racer --pull-timeout "$v" --track "$T" --opp-planner frenet
    expect "pull-model-timeout-$v" "gtos: error: --timeout: ('$v' is not finite|$v is outside \[0.01, 86400\])" "$d" \
      "$bin/gtos" pull-model --out "$d/m.gtosnn" --timeout "$v"
  done
  ;;
# ---------------------------------------------------------------------------------------------
rundirs)
  coord_case() {  # coord_case NAME REGEX RUN STAGES: gtos-coordinator on a damaged copy of the tiny run
    expect "$1" "$2" "$(dirname "$3")" "$bin/gtos-coordinator" run --config "$TINY_CONFIG" --run-dir "$3" --stages "$4" \
      --deploy-dir "$deploy" --quiet
  }
  r=$(run_copy edited); sed -i 's/"crash_rate":"0x0p+0"/"crash_rate":"0x1p-1"/' "$r/synthesize/state.json"
  coord_case state-edited "state.json: content does not match the SHA-256 the run recorded in it \(the file was changed\); delete it to restart the stage" "$r" synthesize
  r=$(run_copy version-string); sed -i 's/"version":2}/"version":"2"}/' "$r/synthesize/state.json"; resign_state "$r"
  coord_case state-version-string "state.json: version must be an integer, got a string" "$r" synthesize
  r=$(run_copy version-old); sed -i 's/"version":2}/"version":1}/' "$r/synthesize/state.json"; resign_state "$r"
  coord_case state-version-old "state.json: state version 1, this gtos writes 2; delete it to restart the stage" "$r" synthesize
  r=$(run_copy short-theta); sed -i -E 's/("theta":\["[^"]*",)"[^"]*",/\1/' "$r/synthesize/state.json"; resign_state "$r"
  coord_case state-short-theta "state.json: archive record 0 has 7 theta values, expected 8" "$r" synthesize
  r=$(run_copy theta-out); sed -i -E 's/("theta":\[)"[^"]*"/\1"0x1p+10"/' "$r/synthesize/state.json"; resign_state "$r"
  coord_case state-theta-outside "state.json: archive record 0: theta\[0\] is outside the planner's box" "$r" synthesize
  r=$(run_copy theta-type); sed -i -E 's/("theta":\[)"[^"]*"/\1 1.5/; s/\[ 1.5/[1.5/' "$r/synthesize/state.json"; resign_state "$r"
  coord_case state-theta-number "state.json: .*theta.* must be a hex-float string" "$r" synthesize
  r=$(run_copy other-config); sed -i -E 's/"config_sha256":"[0-9a-f]{8}/"config_sha256":"00000000/' "$r/synthesize/state.json"; resign_state "$r"
  coord_case state-other-config "state.json: state of another config; use a new --run-dir" "$r" synthesize
  r=$(run_copy config-type); sed -i -E 's/"config_sha256":"[0-9a-f]*"/"config_sha256":7/' "$r/synthesize/state.json"; resign_state "$r"
  coord_case state-config-hash-number "state.json: config_sha256 must be a string, got an integer" "$r" synthesize
  r=$(run_copy order); sed -i -E 's/"generation":0,"index":0,/"generation":0,"index":9,/' "$r/synthesize/state.json"; resign_state "$r"
  coord_case state-archive-order "state.json: archive record .*\(generation 0, index 9\)" "$r" synthesize
  r=$(run_copy archive-type); sed -i -E 's/"archive":\[/"archive":[7,/' "$r/synthesize/state.json"; resign_state "$r"
  coord_case state-archive-record-number "state.json: archive record 0 must be an object" "$r" synthesize
  r=$(run_copy dupkey); sed -i 's/^{/{"version":2,/' "$r/synthesize/state.json"
  coord_case state-duplicate-key "state.json: key \"version\" appears twice in one object; keep one" "$r" synthesize
  r=$(run_copy truncated); head -c 500 "$r/synthesize/state.json" >"$r/t" && mv "$r/t" "$r/synthesize/state.json"
  coord_case state-truncated "state.json: not valid JSON" "$r" synthesize
  r=$(run_copy state-fifo); rm "$r/synthesize/state.json"; mkfifo "$r/synthesize/state.json"
  coord_case state-fifo "state.json: synthesis state is a FIFO, not a regular file" "$r" synthesize
  r=$(run_copy state-dir); rm "$r/synthesize/state.json"; mkdir "$r/synthesize/state.json"
  coord_case state-folder "state.json: synthesis state is a directory" "$r" synthesize
  r=$(run_copy pop-edited); sed -i '2s/,0,/,1,/' "$r/population.csv"
  coord_case population-edited "population.csv: SHA-256 [0-9a-f]{12}\.\.\. differs from the [0-9a-f]{12}\.\.\. the run recorded in .*hashes.sha256 \(the file was changed after it was written\); rerun --stages synthesize" "$r" enumerate
  r=$(run_copy pop-race); echo "0,0,0" >>"$r/population.csv"
  coord_case population-appended-race "population.csv: SHA-256 .* differs .*rerun --stages synthesize" "$r" race
  r=$(run_copy no-manifest); rm "$r/hashes.sha256"
  coord_case population-unrecorded "population.csv: no SHA-256 recorded for it in .*hashes.sha256 \(this run did not write it\); rerun --stages synthesize" "$r" enumerate
  r=$(run_copy bad-manifest); echo "not a hash line" >>"$r/hashes.sha256"
  coord_case manifest-damaged "hashes.sha256:[0-9]+: not a '<sha256>  <file>' line \(the manifest is damaged" "$r" enumerate
  r=$(run_copy manifest-escape); echo "$(printf '0%.0s' $(seq 1 64))  ../../etc/passwd" >>"$r/hashes.sha256"
  coord_case manifest-traversal "hashes.sha256:[0-9]+: not a '<sha256>  <file>' line" "$r" enumerate
  r=$(run_copy pop-fifo); rm "$r/population.csv"; mkfifo "$r/population.csv"
  coord_case population-fifo "population.csv: is a FIFO, not a regular file" "$r" enumerate
  r=$(run_copy config-own); printf '# my notes\n' >>"$r/config.yaml"
  expect config-is-run-config "config.yaml: --config is the run directory's own config.yaml, which the run rewrites in canonical form" "$work/config-own" \
    "$bin/gtos-coordinator" run --config "$r/config.yaml" --run-dir "$r" --stages race --deploy-dir "$deploy" --quiet
  r=$(run_copy other-cfg); printf 'run: {seed: 6}\n' >"$work/other-cfg/six.yaml"
  expect run-dir-of-other-config "the run directory holds another config \(sha256 [0-9a-f]{12}\.\.\., this one [0-9a-f]{12}\.\.\.\); use a new --run-dir" "$work/other-cfg" \
    "$bin/gtos-coordinator" run --config "$work/other-cfg/six.yaml" --run-dir "$r" --stages synthesize --deploy-dir "$deploy" --quiet
  d=$(case_dir runfile); echo x >"$d/file"
  expect run-dir-is-a-file "file: cannot create the run directory" "$d" \
    "$bin/gtos-coordinator" run --config "$TINY_CONFIG" --run-dir "$d/file" --deploy-dir "$deploy" --quiet
  # race-replay reads the run directory too.
  r=$(run_copy replay-config); sed -i 's/seed: 5/seed: 6/' "$r/config.yaml"
  expect replay-config-edited "config.yaml: SHA-256 [0-9a-f]{12}\.\.\. differs from the [0-9a-f]{12}\.\.\. recorded in .*config.sha256" "$work/replay-config" \
    "$bin/gtos" race-replay --run "$r" --start 0 --deploy-dir "$deploy"
  r=$(run_copy replay-pop); sed -i '3s/,0,/,1,/' "$r/population.csv"
  expect replay-population-edited "population.csv: SHA-256 .* differs .*; rerun --stages synthesize on this run directory" "$work/replay-pop" \
    "$bin/gtos" race-replay --run "$r" --start 0 --deploy-dir "$deploy"
  r=$(run_copy replay-start)
  expect replay-start-out-of-range "start 99999" "$work/replay-start" \
    "$bin/gtos" race-replay --run "$r" --start 99999 --deploy-dir "$deploy"
  ;;
# ---------------------------------------------------------------------------------------------
datasets)
  ds_case() {  # ds_case NAME REGEX DIR: gtos-trainer on a damaged copy of the tiny run's dataset
    expect "$1" "$2" "$(dirname "$3")" "$bin/gtos-trainer" --dataset "$3" --out "$(dirname "$3")/out" --epochs 1 --quiet
  }
  ds_copy() { local d; d=$(case_dir "$1"); cp -r "$tiny/dataset" "$d/ds"; echo "$d/ds"; }
  side() { echo "$1/regret_dataset.json"; }
  ds=$(ds_copy version-string); sed -i -E 's/"version": ?1/"version": "1"/' "$(side "$ds")"
  ds_case sidecar-version-string "regret_dataset.json: not a version-1 gtos-regret-dataset sidecar" "$ds"
  ds=$(ds_copy format-number); sed -i -E 's/"format": ?"gtos-regret-dataset"/"format": 3/' "$(side "$ds")"
  ds_case sidecar-format-number "regret_dataset.json: not a version-1 gtos-regret-dataset sidecar" "$ds"
  ds=$(ds_copy shape-string); sed -z -i -E 's/"shape": ?\[\s*[0-9]+/"shape": ["many"/' "$(side "$ds")"
  ds_case sidecar-shape-string "regret_dataset.json: files\.[a-z]+\.shape\[0\] must be an integer, got a string" "$ds"
  ds=$(ds_copy shape-huge); sed -z -i -E 's/"shape": ?\[\s*[0-9]+/"shape": [1099511627776/' "$(side "$ds")"
  ds_case sidecar-shape-2^40 "regret_dataset.json: files\.[a-z]+\.shape\[0\] = 1099511627776 is outside \[0, 2147483647\]" "$ds"
  ds=$(ds_copy shape-negative); sed -z -i -E 's/"shape": ?\[\s*[0-9]+/"shape": [-5/' "$(side "$ds")"
  ds_case sidecar-shape-negative "regret_dataset.json: files\.[a-z]+\.shape\[0\] = -5 is outside" "$ds"
  ds=$(ds_copy sha-number); sed -i -E '0,/"sha256": ?"[0-9a-f]+"/s//"sha256": 12/' "$(side "$ds")"
  ds_case sidecar-sha-number "regret_dataset.json: files\.[a-z]+\.sha256 must be a string, got an integer" "$ds"
  ds=$(ds_copy names-string); sed -z -i -E 's/"names": ?\[\s*("[^"]*"\s*,?\s*)*\]/"names": "x"/' "$(side "$ds")"
  ds_case sidecar-names-string "regret_dataset.json: features.names must be an array, got a string" "$ds"
  ds=$(ds_copy names-numbers); sed -z -i -E 's/"names": ?\[\s*("[^"]*"\s*,?\s*)*\]/"names": [1, 2]/' "$(side "$ds")"
  ds_case sidecar-names-numbers "regret_dataset.json: features.names\[0\] must be a string, got an integer" "$ds"
  ds=$(ds_copy files-array); sed -i -E 's/"files": ?\{/"files": [{/; s/(\}\s*),(\s*"format")/\1],\2/' "$(side "$ds")"
  ds_case sidecar-files-array "regret_dataset.json: (files must be an object, got an array|not valid JSON)" "$ds"
  ds=$(ds_copy top-array); echo "[1, 2, 3]" >"$(side "$ds")"
  ds_case sidecar-top-array "regret_dataset.json: not a version-1 gtos-regret-dataset sidecar" "$ds"
  ds=$(ds_copy dup); sed -i -E '0,/\{/s//{"version": 1,/' "$(side "$ds")"
  ds_case sidecar-duplicate-key "regret_dataset.json: key \"version\" appears twice in one object; keep one" "$ds"
  ds=$(ds_copy deep); { printf '%.0s[' $(seq 1 200); printf '%.0s]' $(seq 1 200); } >"$(side "$ds")"
  ds_case sidecar-deep "regret_dataset.json: JSON nested deeper than 64 levels" "$ds"
  ds=$(ds_copy garbage); head -c 2000 /dev/urandom >"$(side "$ds")"
  ds_case sidecar-garbage "regret_dataset.json: not valid JSON" "$ds"
  ds=$(ds_copy traversal); sed -i -E 's/"file": ?"regret_targets.npy"/"file": "..\/..\/regret_targets.npy"/' "$(side "$ds")"
  ds_case sidecar-file-traversal "regret_dataset.json: files\.targets\.file must be a plain file name" "$ds"
  ds=$(ds_copy side-fifo); rm "$(side "$ds")"; mkfifo "$(side "$ds")"
  ds_case sidecar-fifo "regret_dataset.json: dataset sidecar is a FIFO, not a regular file" "$ds"
  ds=$(ds_copy side-dir); rm "$(side "$ds")"; mkdir "$(side "$ds")"
  ds_case sidecar-folder "regret_dataset.json: dataset sidecar is a directory" "$ds"
  ds=$(ds_copy npy-edited); printf 'X' | dd of="$ds/regret_targets.npy" bs=1 seek=200 conv=notrunc 2>/dev/null
  ds_case npy-edited "regret_targets.npy: SHA-256 differs from .*regret_dataset.json \(the file changed after the dataset was written; rerun the enumerate stage\)" "$ds"
  ds=$(ds_copy npy-fifo); rm "$ds/regret_aux.npy"; mkfifo "$ds/regret_aux.npy"
  ds_case npy-fifo "regret_aux.npy: is a FIFO, not a regular file" "$ds"
  ds=$(ds_copy npy-overflow); old=$(sha256sum "$ds/regret_targets.npy" | cut -d' ' -f1)
  sed -i -E '1s/\(([0-9]+), 1\)/(4611686018427387936, 1)/' "$ds/regret_targets.npy"; rehash_npy "$ds" regret_targets.npy "$old"
  ds_case npy-shape-wraps "regret_targets.npy: not a .npy file this reader accepts \(data size does not match the shape\)" "$ds"
  ds=$(ds_copy npy-trunc); old=$(sha256sum "$ds/regret_meta.npy" | cut -d' ' -f1)
  head -c 300 "$ds/regret_meta.npy" >"$ds/t" && mv "$ds/t" "$ds/regret_meta.npy"; rehash_npy "$ds" regret_meta.npy "$old"
  ds_case npy-truncated "regret_meta.npy: not a .npy file this reader accepts \(data size does not match the shape\)" "$ds"
  ds=$(ds_copy npy-magic); old=$(sha256sum "$ds/regret_aux.npy" | cut -d' ' -f1)
  printf 'NOTNPY' | dd of="$ds/regret_aux.npy" bs=1 conv=notrunc 2>/dev/null; rehash_npy "$ds" regret_aux.npy "$old"
  ds_case npy-bad-magic "regret_aux.npy: not a .npy file this reader accepts \(bad magic\)" "$ds"
  ds=$(ds_copy npy-dtype); old=$(sha256sum "$ds/regret_targets.npy" | cut -d' ' -f1)
  sed -i "1s/'<f4'/'<i4'/" "$ds/regret_targets.npy"; rehash_npy "$ds" regret_targets.npy "$old"
  ds_case npy-wrong-dtype "regret_targets.npy: dtype <i4, expected <f4" "$ds"
  ds=$(ds_copy npy-nan); old=$(sha256sum "$ds/regret_targets.npy" | cut -d' ' -f1)
  printf '\x00\x00\xc0\x7f' | dd of="$ds/regret_targets.npy" bs=1 seek=128 conv=notrunc 2>/dev/null; rehash_npy "$ds" regret_targets.npy "$old"
  ds_case npy-nan "regret_targets.npy: non-finite value at row 0, column 0 \(the dataset is corrupt; rerun the enumerate stage\)" "$ds"
  ;;
# ---------------------------------------------------------------------------------------------
models)
  model_case() {  # model_case NAME REGEX: the file $m in the case folder given as the race stage's model
    local name=$1 regex=$2
    expect "race-replay-$name" "$regex" "$work/m-$name" "$bin/gtos" race-replay --run "$work/m-$name/run" --start 0 \
      --model "$m" --deploy-dir "$deploy"
  }
  r=$(run_copy m-fifo); m=$work/m-fifo/model.gtosnn; mkfifo "$m"
  model_case fifo "model.gtosnn: model file is a FIFO, not a regular file"
  r=$(run_copy m-folder); m=$work/m-folder/model.gtosnn; mkdir "$m"
  model_case folder "model.gtosnn: model file is a directory"
  r=$(run_copy m-junk); m=$work/m-junk/model.gtosnn; head -c 5000 /dev/urandom >"$m"
  model_case junk "model.gtosnn: .*(model file|magic|corrupt|not a)"
  r=$(run_copy m-empty); m=$work/m-empty/model.gtosnn; : >"$m"
  model_case empty "model.gtosnn: "
  r=$(run_copy m-truncated); m=$work/m-truncated/model.gtosnn; head -c 2000 "$r/model/regret_mlp.gtosnn" >"$m"
  model_case truncated "model.gtosnn: .*(truncated|corrupt)"
  r=$(run_copy m-byte-flipped); m=$work/m-byte-flipped/model.gtosnn; cp "$r/model/regret_mlp.gtosnn" "$m"
  printf '\x55' | dd of="$m" bs=1 seek=$(($(stat -c %s "$m") - 100)) conv=notrunc 2>/dev/null
  model_case byte-flipped "model.gtosnn: corrupt model file"
  r=$(run_copy m-coord); printf 'junk' >"$work/m-coord/model.gtosnn"
  expect coordinator-race-junk-model "model.gtosnn: " "$work/m-coord" \
    "$bin/gtos-coordinator" run --config "$TINY_CONFIG" --run-dir "$r" --stages race --model "$work/m-coord/model.gtosnn" \
    --deploy-dir "$deploy" --quiet
  d=$(case_dir policies)
  mkfifo "$d/fifo.gtospol"
  expect policy-fifo "fifo.gtospol: policy file is a FIFO, not a regular file" "$d" "$bin/gtos" sim --track "$T" --policy "$d/fifo.gtospol"
  mkdir "$d/dir.gtospol"
  expect policy-folder "dir.gtospol: policy file is a directory" "$d" "$bin/gtos" sim --track "$T" --policy "$d/dir.gtospol"
  head -c 3000 /dev/urandom >"$d/junk.gtospol"
  expect policy-junk "junk.gtospol: .*policy file" "$d" "$bin/gtos" sim --track "$T" --policy "$d/junk.gtospol"
  : >"$d/empty.gtospol"
  expect policy-empty "empty.gtospol: .*policy file" "$d" "$bin/gtos" sim --track "$T" --policy "$d/empty.gtospol"
  expect policy-missing "missing.gtospol: cannot open the policy file" "$d" "$bin/gtos" sim --track "$T" --policy "$d/missing.gtospol"
  ;;
# ---------------------------------------------------------------------------------------------
processes)
  d=$(case_dir processes)
  # Children of a gtos run: the processes started with its --parent-pid.
  children() { pgrep -f -- "--parent-pid $1( |\$)" 2>/dev/null | tr '\n' ' '; }
  wait_children() {  # wait_children PID N: until N children run
    for _ in $(seq 1 300); do
      [[ $(children "$1" | wc -w) -ge $2 ]] && return 0
      sleep 0.1
    done
    return 1
  }
  wait_gone() {  # wait_gone PID SECONDS: until no child of PID is left
    for _ in $(seq 1 $(($2 * 10))); do
      [[ -z $(children "$1") ]] && return 0
      sleep 0.1
    done
    return 1
  }
  # 1. SIGTERM to gtos run: forwarded to the coordinator, every child stopped and waited for.
  tried=$((tried + 1))
  "$bin/gtos" run --config "$TINY_CONFIG" --run-dir "$d/term" --workers 2 --deploy-dir "$deploy" --quiet >"$d/term.log" 2>&1 &
  gpid=$!; pids+=($gpid)
  if ! wait_children "$gpid" 4; then
    bad gtos-run-sigterm "gtos run did not start its 4 children: $(tail -n 3 "$d/term.log")"
  else
    sleep 1
    kill -TERM "$gpid"
    timeout 30 tail --pid="$gpid" -f /dev/null; wait "$gpid"; rc=$?
    left=$(children "$gpid")
    if [[ $rc != 143 ]]; then bad gtos-run-sigterm "exit code $rc after SIGTERM, expected 143: $(tail -n 2 "$d/term.log")"
    elif [[ -n $left ]]; then bad gtos-run-sigterm "children still running after gtos run exited: $left"
    elif ! grep -q "forwarding it to the coordinator" "$d/term.log"; then bad gtos-run-sigterm "the signal was not forwarded"
    else echo "ok [$class] gtos-run-sigterm: exit 143, coordinator, 2 workers and trainer stopped"; fi
  fi
  # 2. SIGKILL of gtos run: its children notice the parent's death (PR_SET_PDEATHSIG) and exit.
  tried=$((tried + 1))
  "$bin/gtos" run --config "$TINY_CONFIG" --run-dir "$d/kill" --workers 2 --deploy-dir "$deploy" --quiet >"$d/kill.log" 2>&1 &
  gpid=$!; pids+=($gpid)
  if ! wait_children "$gpid" 4; then
    bad gtos-run-sigkill "gtos run did not start its 4 children"
  else
    sleep 1
    kill -KILL "$gpid"; wait "$gpid" 2>/dev/null
    if wait_gone "$gpid" 15; then echo "ok [$class] gtos-run-sigkill: every child exited after its parent was killed"
    else bad gtos-run-sigkill "orphans left 15 s after gtos run was killed: $(children "$gpid")"; pkill -9 -f -- "--parent-pid $gpid"; fi
  fi
  # 3. A worker that serves another run gets no task; one that serves this run does the work.
  tried=$((tried + 1))
  mkdir -p "$d/private"
  printf 'run: {seed: 5, track: Spielberg}\nsynthesize: {generations: 1, population: 4, scenarios: 1, segment_s: 0.5, dpp_size: 1, eval_dpp_size: 1, d_near: 1000}\n' \
    >"$d/private/cfg.yaml"
  timeout 120 "$bin/gtos-worker" --threads 1 --id other-run-worker --run-id someoneelse --cache "$d/cache-o" >"$d/other.log" 2>&1 &
  pids+=($!)
  timeout 120 "$bin/gtos-coordinator" run --config "$d/private/cfg.yaml" --run-dir "$d/private/run" --stages synthesize \
    --executor dds --run-id privaterun --deploy-dir "$deploy" >"$d/coord.log" 2>&1 &
  cpid=$!; pids+=($cpid)
  sleep 8
  if grep -q "privaterun" "$d/other.log"; then bad private-workers "the worker of another run saw this run's job"
  elif [[ -f $d/private/run/synthesize/state.json ]]; then bad private-workers "the generation finished without a worker of this run"
  else
    timeout 100 "$bin/gtos-worker" --threads 1 --id this-run-worker --run-id privaterun --cache "$d/cache-p" >"$d/this.log" 2>&1 &
    pids+=($!)
    wait "$cpid"; rc=$?
    if [[ $rc != 0 ]]; then bad private-workers "the coordinator failed with its own worker: $(tail -n 2 "$d/coord.log")"
    elif grep -q "task" "$d/other.log" && grep -q "privaterun" "$d/other.log"; then bad private-workers "the other run's worker got a task"
    else echo "ok [$class] private-workers: a worker of run 'someoneelse' got nothing; the run's own worker did the generation"; fi
  fi
  ;;
# ---------------------------------------------------------------------------------------------
bundles)
  d=$(case_dir bundles)
  good=$tiny/model/racer.gtosracer
  forge() {  # forge NAME KEY VALUE: $d/NAME.gtosracer, the tiny run's bundle with one header field replaced
    "$bin/gtos_hostile_peer" forge-bundle "$good" "$d/$1.gtosracer" "$2" "$3" || bad "$1" "could not forge the bundle"
  }
  bundle_case() {  # bundle_case NAME KEY VALUE REGEX: the forged bundle raced from a file is refused
    forge "$1" "$2" "$3"
    expect "bundle-$1" "gtos: error: $d/$1.gtosracer$4" "$d" \
      "$bin/gtos" race --ego-racer "$d/$1.gtosracer" --track "$T" --opp-planner frenet
  }
  bundle_case scale-subnormal scale '["0x0.0000000000001p-1022","0x1p+0"]' \
    ": header field 'space.scale\[0\]' = 4.94[0-9]*e-324 is outside \[1e-06, 1e\+06\] \(the spread of f_agg in metres\)"
  bundle_case scale-nan scale '["0x1p+0","nan"]' ": header field 'space.scale\[1\]' = nan is outside"
  bundle_case scale-zero scale '["0x0p+0","0x1p+0"]' ": header field 'space.scale\[0\]' = 0 is outside"
  bundle_case lidar-zero lidar_hz '"0x0p+0"' ": header field 'lidar_hz' = 0 is outside \[1, 100\] \(Hz, as enumerate.lidar_hz\)"
  bundle_case lidar-nan lidar_hz '"nan"' ": header field 'lidar_hz' = nan is outside"
  bundle_case lidar-number lidar_hz '40' ": header field 'lidar_hz' must be a hex-float string"
  bundle_case segment-huge population_segment_s '"0x1p+1000"' \
    ": header field 'population_segment_s' = 1.07[0-9]*e\+301 is outside \[0.1, 600\] \(seconds, as synthesize.segment_s\)"
  bundle_case decisions-negative decisions '-1' ": header field 'decisions' = -1 is outside \[1, 3\]"
  bundle_case decisions-many decisions '99' ": header field 'decisions' = 99 is outside \[1, 3\]"
  bundle_case decisions-huge decisions '18446744073709551615' ": header field 'decisions' = 18446744073709551615 is outside"
  bundle_case tau-inf tau_max_s '"inf"' ": header field 'tau_max_s' = inf is outside"
  bundle_case segments-9 num_segments '9' ": header field 'game.num_segments' = 9 is outside \[2, 6\]"
  bundle_case horizon-negative horizon_s '"-0x1p+0"' ": header field 'game.horizon_s' = -1 is outside"
  bundle_case run-id-escape run_id '"a\u001b[2Jb"' ": header field 'run_id' = 'a\\\\x1b\[2Jb' is not a run id"
  bundle_case near-optimal-empty near_optimal '[]' ": header field 'near_optimal' is empty"
  bundle_case pareto-outside pareto '[99999]' ": header field 'pareto\[0\]' = 99999 is outside"
  bundle_case features-unknown features '"telepathy"' ": header field 'features': features 'telepathy': expected"
  bundle_case duplicate-key +dup '4' " \(its header\): key \"decisions\" appears twice in one object; keep one"
  bundle_case deep run_id "$(printf '[%.0s' $(seq 1 10000))$(printf ']%.0s' $(seq 1 10000))" " \(its header\): JSON nested deeper than 64 levels"
  ;;
# ---------------------------------------------------------------------------------------------
bus)
  d=$(case_dir bus)
  mkdir -p "$d/in" "$d/out"
  model=$tiny/model/regret_mlp.gtosnn
  head -c 19 /dev/urandom >"$d/in/junk19"
  head -c $((16 << 20)) /dev/zero | tr '\0' 'J' >"$d/in/big"
  head -c 1048576 /dev/zero | tr '\0' '{' >"$d/in/braces"
  head -c 100000 /dev/zero | tr '\0' '[' >"$d/in/brackets"
  head -c $((2 << 20)) /dev/zero | tr '\0' ' ' >"$d/in/bigside"
  head -c 3000 "$model" >"$d/in/truncated"
  "$bin/gtos_hostile_peer" forge-bundle "$tiny/model/racer.gtosracer" "$d/in/scale.gtosracer" scale '["0x0.0000000000001p-1022","0x1p+0"]'
  "$bin/gtos_hostile_peer" forge-bundle "$tiny/model/racer.gtosracer" "$d/in/lidar.gtosracer" lidar_hz '"0x0p+0"'
  timeout 170 "$bin/gtos_hostile_peer" publish 160 junk19="$d/in/junk19" braces="$model:$d/in/braces" brackets="$model:$d/in/brackets" \
    bigside="$model:$d/in/bigside" truncated="$d/in/truncated" racer-scale="$d/in/scale.gtosracer" \
    racer-lidar="$d/in/lidar.gtosracer" shadowed="$model@1000" >"$d/publisher1.log" 2>&1 &
  pids+=($!)
  timeout 170 "$bin/gtos_hostile_peer" publish 160 shadowed="$d/in/junk19@2000" >"$d/publisher2.log" 2>&1 &
  pids+=($!)
  sleep 2
  pull_case() {  # pull_case NAME REGEX: pull-model of NAME is refused, nothing written
    expect "pull-$1" "gtos: error: no model named '$1' on the bus within 6 s passed the checks \(refused: version [0-9]+ of run 'hostile': $2" \
      "$d/out" "$bin/gtos" pull-model --name "$1" --out "$d/out/m.gtosnn" --timeout 6
  }
  pull_case junk19 "neither a regret model file \(.gtosnn\) nor a racer bundle \(.gtosracer\)"
  timeout 60 "$bin/gtos_hostile_peer" publish 50 bigjunk="$d/in/big" >"$d/publisher3.log" 2>&1 &
  big=$!; pids+=($big)
  sleep 1
  pull_case bigjunk "neither a regret model file"
  kill "$big" 2>/dev/null
  pull_case braces "model 'braces' \(pulled\) sidecar: not valid JSON"
  pull_case brackets "model 'brackets' \(pulled\) sidecar: JSON nested deeper than 64 levels"
  pull_case bigside "its sidecar is 2097152 bytes, more than the 1024 KiB a model's metrics may have"
  pull_case truncated "model 'truncated' \(pulled\): (truncated|corrupt) model file"
  pull_case racer-scale "model 'racer-scale' \(pulled\): header field 'space.scale\[0\]' = 4.94[0-9]*e-324 is outside"
  pull_case racer-lidar "model 'racer-lidar' \(pulled\): header field 'lidar_hz' = 0 is outside \[1, 100\]"
  expect race-pull-forged "gtos: error: no model named 'racer-scale' on the bus within 6 s passed the checks \(refused: .*space.scale\[0\]" "$d/out" \
    "$bin/gtos" race --pull racer-scale --pull-timeout 6 --track "$T" --opp-planner frenet --video "$d/out/v.avi"
  expect race-pull-a-model "gtos: error: no model named 'shadowed' on the bus within 6 s passed the checks \(refused: .*not a racer bundle" "$d/out" \
    "$bin/gtos" race --pull shadowed --pull-timeout 6 --track "$T" --opp-planner frenet
  expect pull-sha-pin "gtos: error: no model named 'shadowed' .*not the file of --sha256 0{64}" "$d/out" \
    "$bin/gtos" pull-model --name shadowed --out "$d/out/m.gtosnn" --timeout 6 --sha256 "$(printf '0%.0s' $(seq 1 64))"
  # A junk "newer version" does not hide the real model: the newest one that passes is pulled.
  tried=$((tried + 1))
  if "$bin/gtos" pull-model --name shadowed --out "$d/ok.gtosnn" --timeout 6 --sha256 "$(sha256sum "$model" | cut -d' ' -f1)" \
       2>"$d/shadow.log" && cmp -s "$d/ok.gtosnn" "$model"; then
    echo "ok [$class] pull-shadowed: the valid older version was pulled past a junk newer one, pinned by --sha256"
  else
    bad pull-shadowed "the real model was not pulled: $(cat "$d/shadow.log")"
  fi
  # gtos monitor beside a peer publishing escape sequences, invalid UTF-8 and deep JSON.
  timeout 40 "$bin/gtos_hostile_peer" monitor 30 >"$d/mon-peer.log" 2>&1 &
  pids+=($!)
  sleep 1
  tried=$((tried + 1))
  timeout 30 "$bin/gtos" monitor --once --json --wait 3 >"$d/mon.json" 2>"$d/mon.err"
  rc=$?
  if [[ $rc != 0 ]]; then bad monitor-json "exit code $rc: $(head -c 300 "$d/mon.err")"
  elif ! "$bin/gtos_hostile_peer" checkjson "$d/mon.json" >"$d/check.log"; then bad monitor-json "not valid JSON: $(cat "$d/check.log")"
  elif grep -q $'\x1b' "$d/mon.json"; then bad monitor-json "an escape byte reached stdout"
  elif ! grep -q 'JSON nested deeper than 64 levels' "$d/mon.json"; then bad monitor-json "the deep metrics were not refused by name"
  elif ! grep -q '"worker_id":"evil\\u001b' "$d/mon.json"; then bad monitor-json "the peer's worker is not listed (escaped)"
  else echo "ok [$class] monitor-json: valid JSON, the peer's escapes escaped, its deep metrics refused"; fi
  tried=$((tried + 1))
  timeout 30 "$bin/gtos" monitor --once --wait 3 >"$d/mon.txt" 2>"$d/mon.err"
  rc=$?
  if [[ $rc != 0 ]]; then bad monitor-text "exit code $rc: $(head -c 300 "$d/mon.err")"
  elif LC_ALL=C grep -q $'[\x01-\x08\x0b-\x1f\x7f-\xff]' "$d/mon.txt"; then bad monitor-text "a control or non-ASCII byte reached the terminal"
  elif ! grep -q 'evil\\x1b\[2J' "$d/mon.txt"; then bad monitor-text "the peer's worker is not shown (escaped)"
  else echo "ok [$class] monitor-text: no control byte reaches the terminal"; fi
  ;;
# ---------------------------------------------------------------------------------------------
store)
  d=$(case_dir store)
  store_case() {  # store_case NAME REGEX: the run directory $d/NAME holds a jobs.sqlite made by the caller
    expect "store-$1" "gtos-coordinator: error: $d/$1/jobs.sqlite: the job store $2 \(the job store must be a regular SQLite file" "$d" \
      "$bin/gtos-coordinator" run --config "$TINY_CONFIG" --run-dir "$d/$1" --executor dds --deploy-dir "$deploy" --quiet
  }
  mkdir -p "$d/folder/jobs.sqlite"
  store_case folder "is a directory, not a file"
  mkdir -p "$d/loop" && ln -s jobs.sqlite "$d/loop/jobs.sqlite"
  store_case loop "is a symbolic link that does not resolve \(Too many levels of symbolic links\)"
  mkdir -p "$d/dangling" && ln -s nowhere.sqlite "$d/dangling/jobs.sqlite"
  store_case dangling "is a symbolic link that does not resolve \(No such file or directory\)"
  mkdir -p "$d/junk" && head -c 4096 /dev/urandom >"$d/junk/jobs.sqlite"
  store_case junk "is not an SQLite database"
  mkdir -p "$d/fifo" && mkfifo "$d/fifo/jobs.sqlite"
  store_case fifo "is not a regular file"
  # gtos report: each run counts once.
  r=$(run_copy report)
  cp -r "$r" "$work/report/copy"
  expect report-same-run-twice "gtos: error: $r/: the same run directory as $r \(given twice; each run counts once\)" "$work/report" \
    "$bin/gtos" report "$r" "$r/"
  expect report-same-run-dotdot "gtos: error: $r/../run: the same run directory as $r" "$work/report" \
    "$bin/gtos" report "$r" "$r/../run"
  ln -s "$r" "$work/report/link"
  expect report-same-run-symlink "gtos: error: $work/report/link: the same run directory as $r" "$work/report" \
    "$bin/gtos" report "$r" "$work/report/link"
  expect report-copy-of-a-run "gtos: error: $work/report/copy: the same run as $r \(the same config and the same races" "$work/report" \
    "$bin/gtos" report "$r" "$work/report/copy"
  # A track folder given with a trailing slash keeps its name: race_Oschersleben/, never race_/.
  tried=$((tried + 1))
  r=$(run_copy slash)
  if ! timeout 300 "$bin/gtos-coordinator" run --config "$TINY_CONFIG" --run-dir "$r" --stages race \
       --race-track "$deploy/tracks/Oschersleben/" --deploy-dir "$deploy" --quiet >"$work/slash/log" 2>&1; then
    bad race-track-slash "the race stage failed: $(tail -n 1 "$work/slash/log")"
  elif [[ -e $r/race_ ]] || ls "$r/figures" | grep -q '^race__'; then
    bad race-track-slash "outputs with an empty track name: $(ls "$r" "$r/figures" | grep 'race_$\|^race__' | tr '\n' ' ')"
  elif [[ ! -s $r/race_Oschersleben/report.json ]] || ! ls "$r/figures" | grep -q '^race_Oschersleben_'; then
    bad race-track-slash "no race_Oschersleben/report.json or figures/race_Oschersleben_*"
  else
    echo "ok [$class] race-track-slash: --race-track DIR/ wrote race_Oschersleben/ and figures/race_Oschersleben_*"
  fi
  ;;
# ---------------------------------------------------------------------------------------------
disk)
  d=$(case_dir disk)
  mkdir -p "$d/full"
  if ! unshare -rm sh -c "mount -t tmpfs -o size=64k gtos-probe '$d/full'" 2>"$d/unshare.log"; then
    echo "SKIP: no user and mount namespaces here ($(head -n 1 "$d/unshare.log"))"
    exit 77
  fi
  # $d/full as a 512 KiB file system with no byte left, for one command (the mount lives in its namespace).
  full=(unshare -rm sh -c 'mount -t tmpfs -o size=512k gtos-full "$0" && { cat /dev/zero >"$0/filler" 2>/dev/null; exec "$@"; }' "$d/full")
  nospace="no space left on device"
  expect disk-sim-render "gtos: error: $d/full/sim.png: $nospace" "$d" "${full[@]}" "$bin/gtos" sim --track "$T" --laps 1 --render "$d/full/sim.png"
  expect disk-raceline "gtos: error: $d/full/rl.csv: $nospace" "$d" "${full[@]}" "$bin/gtos" raceline --track "$T" --out "$d/full/rl.csv"
  expect disk-race-video "gtos: error: $d/full/v.avi: $nospace" "$d" "${full[@]}" \
    "$bin/gtos" race --track "$T" --ego "$AGENT" --opp "$AGENT" --duration 2 --video "$d/full/v.avi"
  expect disk-run-dir "gtos-coordinator: error: $d/full/run.*: [Nn]o space left on device" "$d" "${full[@]}" \
    "$bin/gtos-coordinator" run --config "$TINY_CONFIG" --run-dir "$d/full/run" --deploy-dir "$deploy" --quiet
  expect disk-trainer "gtos-trainer: error: $d/full/out/.*: $nospace" "$d" "${full[@]}" \
    "$bin/gtos-trainer" --dataset "$tiny" --out "$d/full/out" --epochs 1 --quiet
  ;;
*) echo "unknown class $class"; exit 2 ;;
esac

echo "[$class] $tried hostile inputs tried, $failed failed"
[[ $failed == 0 ]] || exit 1
