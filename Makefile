# milepost: every target first installs what is missing (docker/install-deps.sh).
BUILD_DIR := build
PRESET    := default
DEPS      := docker/install-deps.sh

.PHONY: all deps configure build test demo bench clean help

all: build

help:
	@echo "make build   configure and build (preset '$(PRESET)', dir $(BUILD_DIR)/)"
	@echo "make test    build and run every test (ctest)"
	@echo "make demo    build and run the demo graph (launch_configs/demo.yaml)"
	@echo "make bench   build and run the benchmarks"
	@echo "make clean   remove $(BUILD_DIR)/"

deps:
	@bash $(DEPS)

configure: deps
	@cmake --preset $(PRESET) > $(BUILD_DIR).configure.log 2>&1 || { cat $(BUILD_DIR).configure.log; exit 1; }

build: configure
	cmake --build --preset $(PRESET)

test: build
	ctest --preset $(PRESET)

demo: build
	$(BUILD_DIR)/bin/milepost-launch launch_configs/demo.yaml

bench: build
	$(BUILD_DIR)/bin/milepost-bench-transport
	$(BUILD_DIR)/bin/milepost-bench-recorder

clean:
	rm -rf $(BUILD_DIR) $(BUILD_DIR).configure.log
