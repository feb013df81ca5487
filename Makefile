# Entry point. `make` builds into build/ (binaries in build/bin/); every target installs missing
# dependencies first (tools/install-deps.sh).
BUILD ?= build
BUILD_TYPE ?= Release
CMAKE_FLAGS ?=
JOBS ?= 2

.PHONY: all deps configure check test test-sanitize demo bench soak vcan-rehearsal firmware-arm firmware-qemu fuzz clean

all: configure
	cmake --build $(BUILD) -j $(JOBS)

deps:
	@sh tools/install-deps.sh

configure: deps
	@test -f $(BUILD)/build.ninja || cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) $(CMAKE_FLAGS)

test: all
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

# The fast part of the suite (about 55 s on 2 cores): unit tests, the chapter-2 reproduction,
# bad input and the other short command-line tests. Left out by name: the QEMU guest (vcan.*),
# fault injection (fault.*), the fuzz build and runs (fuzz.*), every network-namespace run
# (*netns*), the long global and roadmap runs and the demo report (cli.global*,
# cli.traced_roadmap, cli.demo_report*), MISRA analysis and the Cortex-M4F cross build
# (firmware.misra, firmware_arm). `make test` runs all.
CHECK_EXCLUDE ?= ^(vcan|fault|fuzz)\.|netns|^cli\.(global|traced_roadmap|demo_report)|^firmware(\.misra|_arm)$$
check: all
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS) -E '$(CHECK_EXCLUDE)'

# The test suite with AddressSanitizer and UndefinedBehaviorSanitizer (gcc) in $(BUILD)/sanitize;
# tools/test_sanitize.sh lists the tests it leaves out and why.
test-sanitize: deps
	sh tools/test_sanitize.sh $(CURDIR) $(BUILD)/sanitize $(JOBS)

demo: all
	sh tools/demo.sh $(BUILD)

bench: all
	sh tools/bench.sh $(BUILD)

# SOAK_SECONDS (default 600) of a periodic crank plan played without end against the simulator
# over LCM (tools/soak.sh); figures and checks in $(BUILD)/soak/report.json. make test runs 60 s.
SOAK_SECONDS ?= 600
soak: all
	sh tools/soak.sh $(BUILD) $(SOAK_SECONDS) $(BUILD)/soak

# Jobs on a real vcan0 in a QEMU guest running Debian's kernel (docs/vcan.md), one boot each: by
# default the rehearsal (frames, candump/canplayer round trip, error frames, pcc-rt --check),
# can_demo (pcc-rt and pcc-sim over CAN, bus-off, replay) and can_faults (error frames, bus-off,
# damaged state frames and a silent plant during a run; docs/reliability.md). Each job's report is in
# $(BUILD)/vcan/NAME/report.json, the last job's also in $(BUILD)/vcan/report.json.
# VCAN_JOB="NAME ..." runs tools/vcan/jobs/NAME.sh instead.
VCAN_JOB ?= rehearsal can_demo can_faults
VCAN_FLAGS ?=
vcan-rehearsal: all
	set -e; for job in $(VCAN_JOB); do \
	  python3 tools/vcan/vcan.py --build $(BUILD) run --job $$job $(VCAN_FLAGS) \
	    --report $(BUILD)/vcan/report.json; done

# Cross build for a Cortex-M4F (arm-none-eabi-gcc, hard float) into $(BUILD)/arm/: model core,
# the freestanding runtime modules of firmware/rt/ and a test image; prints text/data/bss per object and of the image.
# The runtime on an emulated Cortex-M7 (QEMU mps2-an500): a crank turn (3R-VSA) and 2 s of the
# 5R-VSA task, every command against pcc-rt on the host; reports in $(BUILD)/qemu/*/report.json.
firmware-qemu: all
	sh tools/firmware_qemu.sh $(BUILD)

firmware-arm: deps
	@test -f $(BUILD)/arm/build.ninja || cmake -S firmware/arm -B $(BUILD)/arm -G Ninja \
	  -DCMAKE_TOOLCHAIN_FILE=$(CURDIR)/cmake/arm-none-eabi.cmake
	cmake --build $(BUILD)/arm -j $(JOBS)

# The libFuzzer targets with ASan and UBSan (docs/fuzzing.md), built with clang in $(BUILD)/fuzz,
# each run FUZZ_SECONDS from its corpus ($(BUILD)/fuzz/corpus/); crashes in $(BUILD)/fuzz/crashes/.
FUZZ_SECONDS ?= 60
fuzz: deps
	sh tests/fuzz/run_fuzz.sh all $(CURDIR) $(CURDIR)/$(BUILD)/fuzz $(FUZZ_SECONDS)

clean:
	rm -rf $(BUILD)
