#!/usr/bin/env bash
# `sonoservo track file`: a synthetic 12-frame sequence (sim volume, with its truth table) is
# tracked; most frames must be detected and every valid filtered pose must match the truth.
# Also a single volume, volumes that are not 3-D u8 (a row with the bad-volume status, no
# crash), unreadable files (exit 1, the file named) and refused options (exit 2, named).
# awk only (CI installs no python3: scripts/setup.sh).
# Usage: track_file_test.sh SONOSERVO
set -u
sonoservo=$1
dir=$(mktemp -d /tmp/sonoservo-trkfile-XXXXXX)
trap 'rm -rf "$dir"' EXIT
# shellcheck source=test_lib.sh
. "$(dirname "$0")/test_lib.sh"
cd "$dir" || exit 1
# Prints the values of the named CSV column, one per line (the header is skipped).
csv_column() {  # file, column name
  awk -F, -v name="$2" 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == name) c = i; next }
    { print (c ? $c : "NO_COLUMN") }' "$1"
}

scene=(--depth-axis 2 --dims 160,160,176 --tip 48,50,85 --pitch-deg 25 --yaw-deg 180
  --theta-deg 40)
if timeout 30 "$sonoservo" sim volume "${scene[@]}" --rotate-deg 1.5 --frames 12 --seed 3 \
  --truth truth.csv -o seq.igs.mha --quiet; then
  ok "sim volume writes the sequence"
else
  bad "sim volume"
fi

# The sequence.
expect_exit_with "track file on the sequence" 0 "12 volume(s)" \
  "$sonoservo" track file seq.igs.mha --depth-axis 2 -o out.csv
rows=$(($(wc -l <out.csv) - 1))
[ "$rows" = 12 ] && ok "one row per frame" || bad "$rows rows, expected 12"
head -1 out.csv | grep -q "^frame,timestamp_s,status,raw_ok,.*,T_i_m_23,.*total_us$" &&
  ok "CSV header" || bad "CSV header: $(head -1 out.csv)"
raw_ok=$(csv_column out.csv raw_ok | grep -c '^1$')
[ "$raw_ok" -ge 9 ] && ok "$raw_ok of 12 raw detections ok" || bad "only $raw_ok of 12 raw ok"
valid=$(csv_column out.csv filt_valid | grep -c '^1$')
[ "$valid" -ge 8 ] && ok "$valid of 12 filtered poses valid" || bad "only $valid filtered valid"
# Every valid filtered pose against the truth (joined on the frame): tip ≤ 1.5 mm, θ ≤ 10°.
check=$(awk -F, '
  FNR == 1 { for (i = 1; i <= NF; ++i) col[FILENAME, $i] = i; next }
  FILENAME == "truth.csv" {
    f = $col["truth.csv", "frame"]
    tx[f] = $col["truth.csv", "tip_x_mm"]; ty[f] = $col["truth.csv", "tip_y_mm"]
    tz[f] = $col["truth.csv", "tip_z_mm"]; th[f] = $col["truth.csv", "theta_rad"] * 57.29577951
    next
  }
  $col["out.csv", "filt_valid"] == 1 {
    f = $col["out.csv", "frame"]
    if (!(f in tx)) { print "frame " f ": no truth"; bad = 1; next }
    dx = $col["out.csv", "filt_tip_x_mm"] - tx[f]; dy = $col["out.csv", "filt_tip_y_mm"] - ty[f]
    dz = $col["out.csv", "filt_tip_z_mm"] - tz[f]
    tip = sqrt(dx * dx + dy * dy + dz * dz)
    d = ($col["out.csv", "filt_theta_deg"] - th[f]) % 360; if (d < 0) d += 360
    if (d > 180) d = 360 - d
    if (tip > 1.5 || d > 10) { printf "frame %s: tip error %.2f mm, theta error %.1f deg\n", f, tip, d; bad = 1 }
    ++n
  }
  END { if (n == 0) print "no valid row"; else if (!bad) printf "ok %d\n", n }' truth.csv out.csv)
case "$check" in
  ok*) ok "filtered poses within 1.5 mm and 10° of the truth (${check#ok } rows)" ;;
  *) bad "filtered poses vs truth: $check" ;;
esac
[ "$(csv_column out.csv T_source | grep -c '^filtered$')" = "$valid" ] &&
  ok "T_i_m from the filtered pose on valid rows" || bad "T_source"

# --no-filter: raw detections only; stdout by default; --quiet: nothing on stderr.
"$sonoservo" track file seq.igs.mha --depth-axis 2 --no-filter --quiet >raw.csv 2>raw.err
[ "$(csv_column raw.csv filt_valid | grep -c .)" = 0 ] && [ "$(wc -l <raw.csv)" = 13 ] &&
  ok "--no-filter to stdout: 12 rows, filtered columns empty" || bad "--no-filter"
[ ! -s raw.err ] && ok "--quiet prints nothing" || bad "--quiet printed: $(cat raw.err)"
cmp -s <(csv_column out.csv raw_ok) <(csv_column raw.csv raw_ok) && ok "same raw detections" ||
  bad "raw detections differ with --no-filter"

# A single volume.
timeout 30 "$sonoservo" sim volume "${scene[@]}" --seed 3 -o one.mha --quiet
expect_exit_with "track file on one volume" 0 "1 volume(s)" \
  "$sonoservo" track file one.mha --depth-axis 2 --tip-hint 0,0,1 -o one.csv
[ "$(wc -l <one.csv)" = 2 ] && [ "$(csv_column one.csv raw_ok)" = 1 ] &&
  ok "one volume: one row, detected" || bad "one volume: $(cat one.csv)"

# Not 3-D u8: a row saying so, no crash.
{ printf 'ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = MET_USHORT\n'
  printf 'ElementDataFile = LOCAL\n'; head -c 128 /dev/zero; } >u16.mha
expect_exit_with "a u16 volume is tracked" 0 "0 ok" "$sonoservo" track file u16.mha -o u16.csv
csv_column u16.csv status | grep -q "not a 3-D u8" && ok "u16: bad-volume status" || bad "u16 row"
{ printf 'ObjectType = Image\nNDims = 2\nDimSize = 8 8\nElementType = MET_UCHAR\n'
  printf 'ElementDataFile = LOCAL\n'; head -c 64 /dev/zero; } >flat.mha
expect_exit_with "a 2-D volume is tracked" 0 "0 ok" "$sonoservo" track file flat.mha -o flat.csv
csv_column flat.csv status | grep -q "not a 3-D u8" && ok "2-D: bad-volume status" || bad "2-D row"

# Unreadable input: exit 1, the reader's message names the file.
printf 'ObjectType = Image\nNDims = 3\nDimSize = 10 10\nElementType = MET_UCHAR\n' >bad.mha
printf 'ElementDataFile = LOCAL\n' >>bad.mha
expect_exit_with "malformed file refused" 1 "bad.mha" "$sonoservo" track file bad.mha
expect_exit_with "missing file refused" 1 "none.mha" "$sonoservo" track file none.mha -o none.csv
[ ! -e none.csv ] && ok "no output for a missing input" || bad "output created for a missing input"

# Refused options: exit 2, named.
tf="$sonoservo track file seq.igs.mha"
expect_exit_with "--method x refused" 2 "--method" $tf --method x
expect_exit_with "--depth-axis 3 refused" 2 "--depth-axis" $tf --depth-axis 3
expect_exit_with "--tip-hint with 2 values refused" 2 "--tip-hint" $tf --tip-hint 1,2
expect_exit_with "--tip-hint 0,0,0 refused" 2 "--tip-hint" $tf --tip-hint 0,0,0
expect_exit_with "--output in a missing folder refused" 2 "--output" $tf -o "$dir/none/a.csv"
if "$sonoservo" track file --help >/dev/null 2>&1; then ok "track file --help"; else bad "--help"; fi

echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
