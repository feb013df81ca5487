#!/bin/sh
# The freestanding model core may need only libm (newlib provides the same on arm-none-eabi).
# Fails if it references allocation, stdio, or anything else from libc.
set -eu
obj=$1
allowed='^(sin|cos|exp|log|sqrt|hypot|floor|fabs|atan2|acos|asin|pow)$'
[ -s "$obj" ] || { echo "missing object: $obj" >&2; exit 1; }
syms=$(nm -u "$obj")
undef=$(printf '%s\n' "$syms" | awk '{print $2}' | sort -u)
bad=$(printf '%s\n' "$undef" | grep -Ev "$allowed" | grep -v '^$' || true)
if [ -n "$bad" ]; then
  echo "freestanding core references non-math symbols:" $bad >&2
  exit 1
fi
echo "freestanding core: external symbols:" $undef
