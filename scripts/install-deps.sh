#!/usr/bin/env bash
# Installs what pathregen needs on Debian 12 and builds the static shaderc archive that
# build.rs links (see README "Prerequisites").
#
# Debian's libshaderc_combined.a leaves glslang and SPIRV-Tools out, so it does not link
# on its own; we merge it with glslang-dev's and spirv-tools' static libraries into one
# archive under .shaderc/, which .cargo/config.toml points SHADERC_LIB_DIR at. This links
# in seconds, where shaderc's build-from-source takes 7-12 minutes on 2 cores.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
sudo=""
if [ "$(id -u)" != 0 ]; then sudo=sudo; fi

# `view`: winit's X11 backend loads libX11/libxcb, Xcursor, Xi, Xrandr and
# xkbcommon-x11 at run time; tests/view.rs runs it under Xvfb and types keys with xdotool.
packages=(mesa-vulkan-drivers vulkan-validationlayers libvulkan1 libshaderc-dev glslang-dev spirv-tools
          xvfb xdotool libx11-6 libx11-xcb1 libxcursor1 libxi6 libxrandr2 libxkbcommon-x11-0)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}"
fi

lib=/usr/lib/$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null || echo x86_64-linux-gnu)
out="$root/.shaderc"
mkdir -p "$out"
tmp="$out/libshaderc_combined.a.tmp"
rm -f "$tmp"
{
  echo "CREATE $tmp"
  for a in libshaderc_combined.a libglslang.a libMachineIndependent.a libGenericCodeGen.a \
           libOSDependent.a libOGLCompiler.a libSPIRV.a libglslang-default-resource-limits.a \
           libSPIRV-Tools-opt.a libSPIRV-Tools.a; do
    if [ -f "$lib/$a" ]; then echo "ADDLIB $lib/$a"; fi
  done
  echo "SAVE"
  echo "END"
} | ar -M
mv "$tmp" "$out/libshaderc_combined.a"
echo "install-deps: Vulkan (lavapipe), validation layers, Xvfb (for tests/view.rs) and $out/libshaderc_combined.a ready"
