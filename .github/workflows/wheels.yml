# The extension on every platform it ships for.
#
# build   `make addon-all` on Linux, as on a developer's machine: the linux wheel
#         (maturin + zig, manylinux2014) and the windows-x64, macos-arm64 and macos-x64
#         wheels cross-compiled with zig, one validated zip per platform (dist/).
# test    each zip on its own operating system, under every Blender version that runs
#         there: the Python API tests (tests/py) on the wheel the zip carries, then the
#         Blender tests (tests/blender) with the zip installed the way a user installs it.
#         bpy 5.0 has no Intel macOS build, so macos-x64 runs 4.5 and 4.2 only.
# native  the wheel built natively with maturin's own action on Windows (MSVC) and macOS,
#         with tests/py: when a cross-built wheel fails and the native one passes, the
#         cross toolchain is at fault.
name: wheels

on:
  push:
    branches: [main]
  pull_request:
  workflow_dispatch:

jobs:
  build:
    runs-on: ubuntu-24.04
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: make addon-all
        run: make addon-all
      - uses: actions/upload-artifact@v4
        with:
          name: extension-zips
          path: dist/*.zip
          if-no-files-found: error

  test:
    needs: build
    strategy:
      fail-fast: false
      matrix:
        os: [ubuntu-24.04, windows-2022, macos-14, macos-15-intel]
        blender: ["5.0", "4.5", "4.2"]
        include:
          - os: ubuntu-24.04
            platform: linux_x64
          - os: windows-2022
            platform: windows_x64
          - os: macos-14
            platform: macos_arm64
          - os: macos-15-intel
            platform: macos_x64
          - blender: "5.0"
            requirements: requirements-dev.txt
          - blender: "4.5"
            requirements: requirements-bpy45.txt
          - blender: "4.2"
            requirements: requirements-bpy42.txt
        exclude:
          - os: macos-15-intel
            blender: "5.0"
    runs-on: ${{ matrix.os }}
    name: test ${{ matrix.platform }}, Blender ${{ matrix.blender }}
    defaults:
      run:
        shell: bash
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - uses: actions/download-artifact@v4
        with:
          name: extension-zips
          path: dist
      - name: system libraries bpy loads (Linux)
        if: runner.os == 'Linux'
        run: |
          sudo apt-get update
          sudo apt-get install -y libvulkan1 libx11-6 libxrender1 libxfixes3 libxi6 libxkbcommon0 libegl1 libgl1
      - name: bpy ${{ matrix.blender }}
        run: python -m pip install -r ${{ matrix.requirements }}
      - name: tests/py on the zip's wheel
        run: |
          zip=$(ls dist/junctura-*-${{ matrix.platform }}.zip)
          python -c "import sys, zipfile; z = zipfile.ZipFile(sys.argv[1]); [z.extract(n, 'wheelhouse') for n in z.namelist() if n.startswith('wheels/')]" "$zip"
          python -m pip install --no-deps wheelhouse/wheels/*.whl
          python -m pytest -q tests/py
      - name: tests/blender with the zip installed
        run: |
          JUNCTURA_ADDON_ZIP=$(ls dist/junctura-*-${{ matrix.platform }}.zip) python -m pytest -q tests/blender

  native:
    strategy:
      fail-fast: false
      matrix:
        include:
          - os: windows-2022
            target: x86_64-pc-windows-msvc
          - os: macos-14
            target: aarch64-apple-darwin
    runs-on: ${{ matrix.os }}
    name: native wheel ${{ matrix.target }}
    defaults:
      run:
        shell: bash
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - uses: PyO3/maturin-action@v1
        with:
          maturin-version: v1.16.0
          target: ${{ matrix.target }}
          args: --release --out target/wheels-native
      - name: tests/py on the native wheel
        run: |
          python -m pip install numpy==1.26.4 pytest==9.2.0
          python -m pip install --no-deps target/wheels-native/*.whl
          python -m pytest -q tests/py
