#!/usr/bin/env bash
# The fixed-point image (arm-m3) must link no floating-point helper and no 64-bit divide:
# the soft-float ABI names (__aeabi_d*, __aeabi_f*, __aeabi_cd*/cf* compares, the int->float
# conversions __aeabi_[u]i2d/f and [u]l2d/f), libgcc's generic names behind them (__adddf3,
# __floatsidf, __fixdfsi, __extendsfdf2, ...) and __aeabi_[u]ldivmod. Exit 77 (skip) if there
# is no image.
set -u
image=$1
if [ ! -f "$image" ] || ! command -v arm-none-eabi-nm >/dev/null; then
  echo "skip: no image at $image (build the arm-m3 preset first) or no arm-none-eabi-nm"
  exit 77
fi
symbols=$(arm-none-eabi-nm "$image") || { echo "nm failed on $image"; exit 1; }
pattern='__aeabi_(d|f|cd|cf)[a-z0-9]*$|__aeabi_u?[il]2[df]$|__aeabi_u?ldivmod$|__[a-z]+[sdt]f[23]$|__float(un)?[sdt]i[sdt]f$|__fix(uns)?[sdt]f[sdt]i$|__extendsfdf2$|__truncdfsf2$'
found=$(printf '%s\n' "$symbols" | awk '{print $NF}' | grep -E "$pattern" | sort -u)
count=$(printf '%s\n' "$symbols" | wc -l)
if [ -n "$found" ]; then
  echo "$image links floating-point or 64-bit divide helpers:"
  echo "$found"
  exit 1
fi
echo "ok: none of the $count symbols of $image is a float helper or a 64-bit divide"
