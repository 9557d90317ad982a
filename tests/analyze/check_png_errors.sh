#!/bin/sh
# A corrupt PNG gives pdsanalyze's one line on stderr, not libpng's own line before it
# ("libpng error: IHDR: CRC error"): a mask made by pdsgen, damaged in its header's checksum, its
# image data and the image data's checksum. Usage: check_png_errors.sh PDSGEN PDSANALYZE
set -u
pdsgen=$1
pdsanalyze=$2
dir=$(mktemp -d /tmp/pdsgen-png-XXXXXX)
trap 'rm -rf "$dir"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

"$pdsgen" --tile 64 --mask threshold -o "$dir/m.png" || { echo "FAIL: pdsgen"; exit 1; }
# The IDAT chunk: its type's offset, and its length (the 4 bytes before it, big-endian).
idat=$(grep -obUa IDAT "$dir/m.png" | head -n 1 | cut -d: -f1)
length=$(od -An -tu1 -j $((idat - 4)) -N4 "$dir/m.png" | awk '{print (($1*256+$2)*256+$3)*256+$4}')

# damage NAME OFFSET: a copy of the mask with 4 bytes at OFFSET zeroed.
damage() {
  cp "$dir/m.png" "$dir/$1.png"
  printf '\000\000\000\000' | dd of="$dir/$1.png" bs=1 seek="$2" conv=notrunc 2>/dev/null
}
damage header_crc 29
damage image_data $((idat + 4 + length / 2))
damage image_crc $((idat + 4 + length))

for name in header_crc image_data image_crc; do
  "$pdsanalyze" "$dir/$name.png" --mask >"$dir/out" 2>"$dir/err"
  got=$?
  [ "$got" -eq 1 ] || fail "$name: exit $got, expected 1"
  [ "$(wc -l <"$dir/err")" -eq 1 ] || fail "$name: stderr is not one line: $(cat "$dir/err")"
  grep -q "^pdsanalyze: $dir/$name.png: " "$dir/err" || fail "$name: $(cat "$dir/err")"
  [ -s "$dir/out" ] && fail "$name: wrote to stdout"
done
[ "$failures" -eq 0 ] || exit 1
echo "ok"
