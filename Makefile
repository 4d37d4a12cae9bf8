# The README's two commands. `make demo`: install what is missing, build, run the main job on the example
# scene. `make test`: the same set-up, then the whole test suite. SANITIZE=1 builds and tests under
# AddressSanitizer + UndefinedBehaviorSanitizer in a separate build folder; WERROR=1 makes warnings in
# kiln's own code errors (CI).
BUILD_DIR ?= build
ifeq ($(SANITIZE),1)
  BUILD_DIR := build-sanitize
  CMAKE_FLAGS += -DKILN_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo
  # LeakSanitizer's exit-time check crashes now and then in its own tracer thread ("Tracer caught signal
  # 11", the same pc each time, in a different test each time, about one run in six): address and
  # undefined-behaviour checks stay on, the leak check is off until that is understood.
  export ASAN_OPTIONS := detect_leaks=0
endif
ifeq ($(WERROR),1)
  CMAKE_FLAGS += -DKILN_WERROR=ON
endif
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
DEMO_SCENE := examples/cornell-box/cornell-box.gltf

.PHONY: all deps configure build demo test format clean

all: build

deps:
	@bash scripts/install-deps.sh

$(BUILD_DIR)/build.ninja: | deps
	cmake -S . -B $(BUILD_DIR) -G Ninja $(CMAKE_FLAGS)

configure: deps $(BUILD_DIR)/build.ninja

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

DEMO_OUT := $(BUILD_DIR)/demo

demo: build
	$(BUILD_DIR)/cli/kiln info $(DEMO_SCENE)
	$(BUILD_DIR)/cli/kiln atlas $(DEMO_SCENE) -o $(DEMO_OUT)/cornell-box.glb --resolution 256 \
	  --report $(DEMO_OUT)/atlas.json --debug-image $(DEMO_OUT)/atlas.png
	$(BUILD_DIR)/cli/kiln bake $(DEMO_SCENE) -o $(DEMO_OUT)/baked --texel-density 64 --samples 256 --bounces 3 \
	  --probes 2,2,2 --preview
	$(BUILD_DIR)/cli/kiln view $(DEMO_OUT)/baked --headless --size 960x540 -o $(DEMO_OUT)/view.png
	@echo "demo: wrote $(DEMO_OUT)/cornell-box.glb (lightmap UVs), atlas.json and atlas.png;"
	@echo "demo: baked $(DEMO_OUT)/baked/: scene.glb, lightmap-0.exr, probes/, bake.json and preview-0.png (the lightmap);"
	@echo "demo: rendered $(DEMO_OUT)/view.png with the deferred preview (kiln view, headless OpenGL)"

test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

# Formats every C++ file git tracks with .clang-format (Debian's clang-format-14).
format:
	git ls-files '*.cpp' '*.h' | xargs clang-format-14 -i

clean:
	rm -rf build build-sanitize
