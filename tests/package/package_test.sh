#!/usr/bin/env bash
# The installed package as a user sees it: `cmake --install` into a fresh prefix, then
#  - the exported targets: grasping links no pipeline target; no private header or dependency leaks;
#  - every installed header compiles alone as C++17 (the ROS node's standard);
#  - examples/consumer (only find_package(tablegrasp)) configures, builds and runs: segment, plan,
#    track; the README's C++ example builds unchanged against the package;
#  - the pkg-config file builds the README example too; the Python module and the ROS packages
#    (rospack, tablegrasp_node, tablegrasp_msgs) are found where the prefix puts them.
# Usage: package_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build="$(cd "$1" && pwd)" source="$(cd "$2" && pwd)"
work="$build/package-test"
prefix="$work/prefix"
rm -rf "$work"
mkdir -p "$work"
fail() { echo "package_test: FAIL: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$prefix" >/dev/null

targets="$prefix/lib/cmake/tablegrasp/tablegraspTargets.cmake"
[[ -f "$targets" ]] || fail "no $targets"
# The link interface of tablegrasp::grasping (the line after its set_target_properties).
grasping_links="$(awk '/set_target_properties\(tablegrasp::grasping /{f=1} f&&/INTERFACE_LINK_LIBRARIES/{print; exit}' "$targets")"
[[ -n "$grasping_links" ]] || fail "tablegrasp::grasping has no link interface in $targets"
[[ "$grasping_links" != *pipeline* ]] || fail "tablegrasp::grasping links the pipeline: $grasping_links"
[[ "$grasping_links" == *tablegrasp::perception* ]] || fail "tablegrasp::grasping should link perception: $grasping_links"
echo "package_test: tablegrasp::grasping links: $grasping_links"

[[ -z "$(find "$prefix/include" -path '*detail*')" ]] || fail "private detail/ headers installed"
if grep -rlE '#include <(nlohmann|nanoflann|yaml-cpp|png)' "$prefix/include"; then
  fail "installed headers include a private dependency"
fi

check_header() {  # twice: include guards
  printf '#include "%s"\n#include "%s"\n' "$1" "$1" |
    g++ -std=c++17 -Wall -Wextra -Werror -fsyntax-only -I"$prefix/include" -I/usr/include/eigen3 -x c++ - ||
    { echo "package_test: FAIL: $1 does not compile alone as C++17" >&2; return 1; }
}
export -f check_header
export prefix
headers=$(cd "$prefix/include" && find tablegrasp -name '*.hpp' | sort)
echo "$headers" | xargs -P "$(nproc)" -I{} bash -c 'check_header {}' || fail "headers"
echo "package_test: $(echo "$headers" | wc -l) installed headers compile alone as C++17"

cmake -S "$source/examples/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/consumer" -j 2 -- --no-print-directory -s
frame="$source/data/samples/tabletop_0000"
"$work/consumer/grasp_and_track" "${frame}_depth.png" "${frame}_camera.json"
"$work/consumer/segment_frame" "${frame}_depth.png" "${frame}_camera.json" | grep -q "object 1 at" ||
  fail "the README example built against the package printed no object"

# An older or newer minor version is not accepted (0.x: minor releases may break the API).
mkdir -p "$work/version"
printf 'cmake_minimum_required(VERSION 3.20)\nproject(v LANGUAGES CXX)\nfind_package(tablegrasp 0.3 QUIET)\nif(tablegrasp_FOUND)\n  message(FATAL_ERROR "0.3 accepted")\nendif()\n' > "$work/version/CMakeLists.txt"
cmake -S "$work/version" -B "$work/version/build" -DCMAKE_PREFIX_PATH="$prefix" >/dev/null || fail "version 0.3 was accepted"

export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
[[ "$(pkg-config --modversion tablegrasp)" == 0.2.* ]] || fail "pkg-config version $(pkg-config --modversion tablegrasp)"
# shellcheck disable=SC2046
g++ -std=c++17 -O1 "$source/examples/segment_frame.cpp" -o "$work/segment_frame_pc" $(pkg-config --cflags --libs tablegrasp)
"$work/segment_frame_pc" "${frame}_depth.png" "${frame}_camera.json" | grep -q "object 1 at" ||
  fail "the README example built with pkg-config printed no object"
# The Python module, when built: installed where the prefix's python3 imports from.
module_dir=$(find "$prefix" -name 'tablegrasp.cpython-*.so' -printf '%h\n' | head -1)
if [[ -n "$module_dir" ]]; then
  PYTHONPATH="$module_dir" /usr/bin/python3 -c 'import tablegrasp, sys; assert tablegrasp.Pipeline; print("package_test: python module", tablegrasp.__file__)' ||
    fail "the installed Python module does not import"
fi
# The ROS packages, when built: found by rospack and rospy after sourcing the installed setup.bash.
if [[ -f "$prefix/share/tablegrasp/setup.bash" ]]; then
  (
    set +u
    # shellcheck disable=SC1091
    source "$prefix/share/tablegrasp/setup.bash"
    [[ "$(rospack find tablegrasp)" == "$prefix/share/tablegrasp" ]] || fail "rospack does not find tablegrasp"
    [[ "$(rospack find tablegrasp_msgs)" == "$prefix/share/tablegrasp_msgs" ]] || fail "rospack: no tablegrasp_msgs"
    [[ -x "$(command -v tablegrasp_node)" ]] || fail "tablegrasp_node is not on PATH"
    [[ "$(tablegrasp_node --print-params)" == *$'\nrobot: cosero\n'* ]] || fail "tablegrasp_node --print-params"
    /usr/bin/python3 -c 'from tablegrasp_msgs.msg import TrackArray; from tablegrasp_msgs.srv import PlanGrasps' ||
      fail "the installed tablegrasp_msgs do not import"
  )
  echo "package_test: ROS packages tablegrasp and tablegrasp_msgs found after sourcing setup.bash"
fi
echo "package_test: passed"
