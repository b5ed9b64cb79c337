# The Blender extension, included by the top-level Makefile, which provides PY (the
# venv's python, with bpy==5.0.1) and the `wheel` target (the abi3 manylinux2014 wheel in
# target/wheels/).
#
#   make addon          build dist/junctura-<version>-linux_x64.zip with Blender's own
#                       extension tool (bundling the wheel) and validate it
#   make test-blender   install that zip into a throw-away Blender user folder and run
#                       tests/blender, once per Blender version: 5.0 (in $(VENV)), then
#                       4.5 LTS and 4.2 LTS (each in a venv of its own, BPY_VENVS)
#   make test-blender-5.0 / test-blender-4.5 / test-blender-4.2   one version only
#   make wheels-cross   the abi3 wheels of the other platforms, cross-compiled (maturin
#                       --zig; rustup fetches the Rust targets): target/wheels-cross/
#   make addon-all      one zip per platform of the manifest (linux_x64, windows_x64,
#                       macos_arm64, macos_x64) in dist/, each validated with the tool
#   make demo-blender   analyse a built-in figure; save demo/junctura_demo.blend, render demo/junctura_demo.png
#   make bench-blender  read + analyse + write and re-extract timings on ~100k- and
#                       ~1M-vertex meshes (printed)
#
# The zip (and its wheel) is built once and installed unchanged into every version.

ADDON_VERSION := $(shell sed -n 's/^version = "\(.*\)"/\1/p' addon/blender_manifest.toml)
ADDON_ZIP := dist/junctura-$(ADDON_VERSION)-linux_x64.zip
ADDON_WHEELS := $(or $(WHEEL_DIR),target/wheels)

# The older Blender versions: bpy from requirements-bpy<NN>.txt in .venv-bpy<NN>.
BPY_VENVS := .venv-bpy45 .venv-bpy42

# The platforms other than linux-x64: Rust targets cross-compiled with zig.
CROSS_WHEEL_DIR := target/wheels-cross
CROSS_TARGETS := x86_64-pc-windows-gnu aarch64-apple-darwin x86_64-apple-darwin

.PHONY: cli addon addon-all wheels-cross test-blender test-blender-5.0 test-blender-4.5 test-blender-4.2 demo-blender bench-blender clean-bpy-venvs

addon: wheel
	$(PY) scripts/build_addon.py --wheels $(ADDON_WHEELS) --output-dir dist

$(CROSS_WHEEL_DIR)/.built-%: $(STAMP) $(RUST_SOURCES)
	rustup target list --installed | grep -qx $* || rustup target add $*
	maturin build --quiet --release --zig --target $* -o $(CROSS_WHEEL_DIR)
	touch $@

wheels-cross: $(addprefix $(CROSS_WHEEL_DIR)/.built-,$(CROSS_TARGETS))

addon-all: wheel wheels-cross
	$(PY) scripts/build_addon.py --wheels $(ADDON_WHEELS) --wheels $(CROSS_WHEEL_DIR) --platforms all --output-dir dist

.venv-bpy%/.installed: requirements-bpy%.txt
	test -x $(@D)/bin/python || $(PYTHON) -m venv $(@D)
	$(@D)/bin/pip install --quiet --upgrade pip
	$(@D)/bin/pip install --quiet -r $<
	touch $@

BLENDER_TESTS = JUNCTURA_ADDON_ZIP=$(ADDON_ZIP) $(1)/bin/python -m pytest -q tests/blender

# The command-line tool the Blender-mode batch tests run, built from the current sources.
cli:
	cargo build --release --bin junctura

test-blender: test-blender-5.0 test-blender-4.5 test-blender-4.2

test-blender-5.0: addon cli
	$(call BLENDER_TESTS,$(VENV))

test-blender-4.5: addon cli .venv-bpy45/.installed
	$(call BLENDER_TESTS,.venv-bpy45)

test-blender-4.2: addon cli .venv-bpy42/.installed
	$(call BLENDER_TESTS,.venv-bpy42)

demo-blender: addon
	$(PY) scripts/blender_demo.py --zip $(ADDON_ZIP) --out demo

bench-blender: addon
	$(PY) scripts/bench_blender.py --zip $(ADDON_ZIP)
	$(PY) scripts/bench_blender.py --zip $(ADDON_ZIP) --articulated 708 1414 --repeat 2

clean-bpy-venvs:
	rm -rf $(BPY_VENVS)

clean: clean-bpy-venvs
