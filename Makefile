# milepost: every target first installs what is missing (docker/install-deps.sh).
BUILD_DIR := build
PRESET    := default
DEPS      := docker/install-deps.sh

.PHONY: all deps configure build test demo bench benchmark clean help

all: build

help:
	@echo "make build   configure and build (preset '$(PRESET)', dir $(BUILD_DIR)/)"
	@echo "make test    build and run every test (ctest)"
	@echo "make demo    build, simulate a short clip pair with its pictures, replay it through the demo graph"
	@echo "make bench   build and run the benchmarks"
	@echo "make benchmark  build and run the catalog benchmark's default set (every category, 1000 m, seeds 1-2)"
	@echo "make clean   remove $(BUILD_DIR)/"

deps:
	@bash $(DEPS)

configure: deps
	@cmake --preset $(PRESET) > $(BUILD_DIR).configure.log 2>&1 || { cat $(BUILD_DIR).configure.log; exit 1; }

build: configure
	cmake --build --preset $(PRESET)

test: build
	ctest --preset $(PRESET)

DEMO_SCENARIO := repavement_dots_to_paint_1
DEMO_LENGTH_M := 400

demo: build
	$(BUILD_DIR)/bin/milepost-sim generate --scenario $(DEMO_SCENARIO) --seed 1 --length-m $(DEMO_LENGTH_M) --out $(BUILD_DIR)/demo/clip
	$(BUILD_DIR)/bin/milepost-mcap info $(BUILD_DIR)/demo/clip/test.mcap
	$(BUILD_DIR)/bin/milepost-map build --drive $(BUILD_DIR)/demo/clip/mapping.mcap --out $(BUILD_DIR)/demo/map
	$(BUILD_DIR)/bin/milepost-map info $(BUILD_DIR)/demo/map --verify
	$(BUILD_DIR)/bin/milepost-map render $(BUILD_DIR)/demo/map --out $(BUILD_DIR)/demo/map.png --resolution 0.5
	rm -f $(BUILD_DIR)/demo/run.mcap
	$(BUILD_DIR)/bin/milepost-launch launch_configs/demo.yaml
	-$(BUILD_DIR)/bin/milepost-eval --truth $(BUILD_DIR)/demo/clip/test.mcap --estimate $(BUILD_DIR)/demo/run.mcap \
	  --from-first-ok --topic /localization/lidar_pose --name lidar_pose --plot $(BUILD_DIR)/demo/errors_lidar_pose.png
	-$(BUILD_DIR)/bin/milepost-eval --truth $(BUILD_DIR)/demo/clip/test.mcap --estimate $(BUILD_DIR)/demo/run.mcap \
	  --from-first-ok --topic /localization/output --name output --plot $(BUILD_DIR)/demo/errors_output.png
	@echo "demo clip: $(BUILD_DIR)/demo/clip (mapping.mcap, test.mcap, scenario.yaml, birdseye.png)"
	@echo "demo map:  $(BUILD_DIR)/demo/map (map.yaml, tiles), picture $(BUILD_DIR)/demo/map.png"
	@echo "demo run:  $(BUILD_DIR)/demo/run.mcap; error plots $(BUILD_DIR)/demo/errors_lidar_pose.png, $(BUILD_DIR)/demo/errors_output.png"

bench: build
	$(BUILD_DIR)/bin/milepost-bench-transport
	$(BUILD_DIR)/bin/milepost-bench-recorder
	$(BUILD_DIR)/bin/milepost-bench-sim
	$(BUILD_DIR)/bin/milepost-bench-map
	$(BUILD_DIR)/bin/milepost-bench-point-cloud
	$(BUILD_DIR)/bin/milepost-bench-eskf
	$(BUILD_DIR)/bin/milepost-bench-control-ekf
	$(BUILD_DIR)/bin/milepost-bench-localizer
	$(BUILD_DIR)/bin/milepost-bench-e2e

# The catalog benchmark's default set: one scenario per category, two seeds, 1000 m (about 15 min
# on 2 cores; clips and maps cached in $(BUILD_DIR)/benchmark/cache). The whole catalog:
#   $(BUILD_DIR)/bin/milepost-benchmark --scenarios '*' --seeds 1-2
BENCHMARK_SCENARIOS := highway_3,urban_2,repavement_shift_markings_1,terrain_mow_4,occlusion_3
BENCHMARK_SEEDS     := 1-2
BENCHMARK_JOBS      := 2

benchmark: build
	-$(BUILD_DIR)/bin/milepost-benchmark run --scenarios $(BENCHMARK_SCENARIOS) --seeds $(BENCHMARK_SEEDS) \
	  --length-m 1000 --jobs $(BENCHMARK_JOBS) --work $(BUILD_DIR)/benchmark/cache --out $(BUILD_DIR)/benchmark/report
	@echo "report: $(BUILD_DIR)/benchmark/report/report.md (JSON beside it, plots in plots/)"

clean:
	rm -rf $(BUILD_DIR) $(BUILD_DIR).configure.log
