#!/usr/bin/env bash
# MuJoCo for the `mujoco` cargo feature, from the pinned PyPI wheel mujoco==3.17.0 (the version
# mujoco-rs 7.0.0 binds), which ships libmujoco.so and its headers. Nothing is downloaded at build
# time: this script fetches the wheel once with pip, checks its SHA-256, and unpacks the library
# into a local folder (default: .mujoco/ in the repository, or $DUALARM_MUJOCO_DIR).
#
#   scripts/mujoco.sh                 set up (if needed) and print the two variables to export
#   scripts/mujoco.sh COMMAND ARGS... set up (if needed), then run COMMAND with them set, e.g.
#   scripts/mujoco.sh cargo run --release --features mujoco -- reproduce --scenarios scenarios/mujoco --out out/mujoco
#
# MUJOCO_DYNAMIC_LINK_DIR tells mujoco-rs's build script where libmujoco.so is (build time);
# LD_LIBRARY_PATH lets the dynamic loader find it (run time).
set -euo pipefail

version=3.17.0
# The wheel is Python-version specific, the library inside is not: pin one wheel by name and hash.
wheel=mujoco-3.17.0-cp311-cp311-manylinux_2_27_x86_64.manylinux_2_28_x86_64.whl
sha256=d66928d86a2d1b601bbaa4dc11db50214d17d5301bb8afd84721313b67ff0874

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
dir=${DUALARM_MUJOCO_DIR:-$root/.mujoco}
lib=$dir/lib

if [[ ! -f $lib/libmujoco.so.$version || ! -e $lib/libmujoco.so ]]; then
  if [[ $(uname -sm) != "Linux x86_64" ]]; then
    echo "scripts/mujoco.sh: only Linux x86_64 is set up here (got $(uname -sm))" >&2
    exit 1
  fi
  if ! python3 -m pip --version >/dev/null 2>&1; then
    echo "== scripts/mujoco.sh: installing pip (python3-pip)" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq && apt-get install -y -qq python3-pip >/dev/null
  fi
  mkdir -p "$dir/wheel"
  if [[ ! -f $dir/wheel/$wheel ]]; then
    echo "== scripts/mujoco.sh: fetching the mujoco==$version wheel from PyPI" >&2
    # `pip download` installs nothing, so it works beside any system Python; the platform flags
    # pick the same wheel whatever the local Python version is.
    python3 -m pip download --quiet --no-deps --only-binary=:all: \
      --platform manylinux_2_28_x86_64 --python-version 311 --implementation cp --abi cp311 \
      --dest "$dir/wheel" "mujoco==$version"
  fi
  echo "$sha256  $dir/wheel/$wheel" | sha256sum --check --quiet
  rm -rf "$dir/unpacked" && mkdir -p "$dir/unpacked" "$lib"
  python3 -m zipfile -e "$dir/wheel/$wheel" "$dir/unpacked"
  cp "$dir/unpacked/mujoco/libmujoco.so.$version" "$lib/"
  rm -rf "$dir/include" && cp -r "$dir/unpacked/mujoco/include" "$dir/include"
  ln -sf "libmujoco.so.$version" "$lib/libmujoco.so"
  rm -rf "$dir/unpacked"
fi

export MUJOCO_DYNAMIC_LINK_DIR=$lib
export LD_LIBRARY_PATH=$lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
if [[ $# -eq 0 ]]; then
  echo "export MUJOCO_DYNAMIC_LINK_DIR=$lib"
  echo "export LD_LIBRARY_PATH=$LD_LIBRARY_PATH"
else
  exec "$@"
fi
