#!/bin/sh
# cppcheck with its MISRA C 2012 addon on the firmware (core, rt with its host adapters, can),
# the deviations of firmware/MISRA.md suppressed (firmware/misra_suppressions.txt); the C++ arm
# file adapter (firmware/rt/host/pcc_rt_arm_file.cc) is not C. Fails on any other finding.
# cppcheck ships no rule texts: findings name the rule number only. Exit 77 without cppcheck.
#   misra.sh [SOURCE_DIR]
set -eu
cd "${1:-$(dirname "$0")/..}"
command -v cppcheck >/dev/null 2>&1 ||
  { echo "misra: cppcheck not installed (tools/install-deps.sh installs it): skipped"; exit 77; }
start=$(date +%s)
rc=0
cppcheck --addon=misra --enable=warning,style,performance,portability --std=c11 \
  --error-exitcode=1 --suppressions-list=firmware/misra_suppressions.txt \
  --inline-suppr -q -I firmware/core -I firmware/rt -I firmware/rt/host -I firmware/auth -I firmware/can -I lcm_types \
  -i firmware/core/test -i firmware/rt/test -i firmware/can/test -i firmware/rt/host/pcc_rt_arm_file.cc \
  --template='{file}:{line}: {severity} {id}: {message}' \
  firmware/core firmware/rt firmware/can || rc=$?
echo "misra: cppcheck $(cppcheck --version | sed 's/^Cppcheck //'), $(($(date +%s) - start)) s"
[ "$rc" = 0 ] || { echo "misra: findings outside firmware/MISRA.md's deviations" >&2; exit 1; }
echo "misra: no findings outside firmware/MISRA.md's deviations"
