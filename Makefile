# sins-imu: the entry points (shared INTERFACES.md sections 6 and 8).
#   make demo      simulate / replay / report (the main job): the tools only,
#                  an optimised build without sanitizers (preset demo,
#                  build/demo-build/bin), then scripts/demo.sh
#   make check     the fast tier of the tests (unit, codec, calibration,
#                  golden; no VM, no bare root, no board emulation): ctest
#                  label `check` of the host build (ASan+UBSan)
#   make test      every test: host build with ASan+UBSan, cross build, ctest
#   make bench     benchmarks (print figures, assert nothing about time)
#   make firmware  the MCU image
#   make regen-golden  rewrite tests/golden from the host build (on purpose:
#                  review the diff; scripts/regen-golden.sh)
# scripts/ holds what these targets run; the tests' own scripts are under
# tests/.
# Each target first installs the Debian packages it needs.

.PHONY: demo check test bench firmware host cross release clean tools regen-golden

# Every tool of build/*/bin (the README lists each; tests/tools checks that).
TOOLS := sins-replay sins-sim sins-calib sins-import sins-linux sins-cal2store sins-coning

host:
	cmake --preset host >/dev/null
	cmake --build --preset host

cross:
	cmake --preset cross >/dev/null
	cmake --build --preset cross

release:
	cmake --preset release >/dev/null
	cmake --build --preset release

tools:
	cmake --preset demo >/dev/null
	cmake --build --preset demo --target $(TOOLS)

test:
	scripts/install-deps.sh test
	$(MAKE) --no-print-directory host
	$(MAKE) --no-print-directory cross
	ctest --preset host; rc=$$?; scripts/xfail-summary.sh build/host; exit $$rc

check:
	scripts/install-deps.sh check
	cmake --preset host >/dev/null
	cmake --build --preset host --target sins-check-deps
	ctest --preset check; rc=$$?; scripts/xfail-summary.sh build/host; exit $$rc

demo:
	scripts/install-deps.sh demo
	$(MAKE) --no-print-directory tools
	scripts/demo.sh

bench:
	scripts/install-deps.sh bench
	$(MAKE) --no-print-directory release
	scripts/bench.sh

firmware:
	scripts/install-deps.sh firmware
	$(MAKE) --no-print-directory cross
	arm-none-eabi-size build/cross/bin/sins-fw.elf
	@ls -l build/cross/bin/sins-fw.elf build/cross/bin/sins-fw.bin

regen-golden: host
	scripts/regen-golden.sh

clean:
	rm -rf build
