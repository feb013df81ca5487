#!/bin/sh
# Installs everything pcc needs on Debian (apt) and the pinned Python packages (pip). The
# arm-none-eabi packages are for `make firmware-arm` and its test only; `make` does not use them;
# qemu-system-arm runs the Cortex-M7 image (`make firmware-qemu` and its test, docs/runtime.md);
# qemu-system-x86 and busybox-static are for the vcan guest (`make vcan-rehearsal`, docs/vcan.md),
# which also fetches Debian's kernel package with apt-get download when it first runs; clang and
# libclang-rt-dev (libFuzzer, ASan, UBSan) build the fuzz targets (docs/fuzzing.md); cppcheck
# runs the MISRA C 2012 check of the firmware (tools/misra.sh, firmware/MISRA.md); rt-tests'
# cyclictest measures the machine's wake-up latency beside the soak (tools/soak.sh); libsodium
# (HMAC-SHA256, SHA-256, Ed25519) authenticates messages and signs plans (firmware/auth/).
# Idempotent and quick when nothing is missing; make, make test and make demo call it.
set -eu
cd "$(dirname "$0")/.."

DEBS="build-essential cmake ninja-build pkg-config libeigen3-dev libnlopt-cxx-dev libcgal-dev
liblcm-dev liblcm-bin libglib2.0-dev libyaml-cpp-dev nlohmann-json3-dev libgtest-dev can-utils libsodium-dev
valgrind gcc-arm-none-eabi binutils-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm qemu-system-x86
busybox-static clang libclang-rt-dev cppcheck rt-tests"

missing=""
for p in $DEBS; do
  dpkg-query -W -f='${Status}\n' "$p" 2>/dev/null | grep -q '^install ok installed$' || missing="$missing $p"
done
command -v python3 >/dev/null 2>&1 || missing="$missing python3 python3-pip"
if [ -n "$missing" ]; then
  echo "install-deps: installing Debian packages:$missing" >&2
  SUDO=""
  [ "$(id -u)" = 0 ] || SUDO=sudo
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends $missing
fi

# Python: install the pinned set when any pinned version is absent.
if ! python3 - <<'PY' 2>/dev/null
import importlib.metadata as md, re, sys
for line in open("requirements.txt"):
    line = line.split("#")[0].strip()
    if not line:
        continue
    name, version = re.split(r"==", line)
    if md.version(name) != version:
        sys.exit(1)
PY
then
  echo "install-deps: installing Python packages from requirements.txt" >&2
  python3 -m pip install -q -r requirements.txt 2>/dev/null ||
    python3 -m pip install -q --break-system-packages -r requirements.txt
fi

# The lcm wheel (its Python module reads and writes the logs of tools/ and tests/) also installs
# wrappers named lcm-logger, lcm-logplayer, ... that run its own copies as child processes. Ahead
# of Debian's tools in PATH they would hide those tools' PIDs and signals from the tests
# (tests/netns.sh waits for a PID's socket, stops a logger with SIGINT): removed. lcm-gen, run
# once per build, may stay.
python3 - <<'PY'
import importlib.metadata as md, os, sysconfig
for ep in md.distribution("lcm").entry_points:
    path = os.path.join(sysconfig.get_path("scripts"), ep.name)
    if ep.group == "console_scripts" and ep.name != "lcm-gen" and os.path.isfile(path):
        os.remove(path)
PY
if command -v pyenv >/dev/null 2>&1; then pyenv rehash; fi
