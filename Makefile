# sins-imu: the four entry points (shared INTERFACES.md section 6).
#   make demo      simulate / replay / report (the main job)
#   make test      every test: host build with ASan+UBSan, cross build, ctest
#   make bench     benchmarks (print figures, assert nothing about time)
#   make firmware  the MCU image
# Each target first installs the Debian packages it needs.

.PHONY: demo test bench firmware host cross release clean

host:
	cmake --preset host >/dev/null
	cmake --build --preset host

cross:
	cmake --preset cross >/dev/null
	cmake --build --preset cross

release:
	cmake --preset release >/dev/null
	cmake --build --preset release

test:
	scripts/install-deps.sh test
	$(MAKE) --no-print-directory host
	$(MAKE) --no-print-directory cross
	ctest --preset host; rc=$$?; scripts/xfail-summary.sh build/host; exit $$rc

demo:
	scripts/install-deps.sh demo
	$(MAKE) --no-print-directory host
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

clean:
	rm -rf build
