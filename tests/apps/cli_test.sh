#!/usr/bin/env bash
# The command-line contract: outputs, exit codes (0 ok, 2 bad input) and one-line error messages.
# Usage: cli_test.sh TABLEGRASP_BINARY DATA_DIR
set -uo pipefail
bin="$1"
data="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
passed=0
failed=0

# expect CODE PATTERN -- command...: the exit code must be CODE and stdout+stderr match PATTERN.
expect() {
  local code="$1" pattern="$2"
  shift 3
  local output actual
  output="$("$@" 2>&1)"
  actual=$?
  if [[ $actual -eq $code ]] && grep -qE -- "$pattern" <<<"$output"; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1))
    echo "FAIL: $* -> exit $actual (want $code), output:"
    echo "$output" | head -5
    echo "  (wanted /$pattern/)"
  fi
}

sample="$data/samples/tabletop_0000"
expect 0 "synth" -- "$bin" --help
expect 0 "--family" -- "$bin" synth --help
expect 0 "units|m\b|PNG" -- "$bin" info --help
expect 2 "error" -- "$bin" frobnicate
expect 2 "error" -- "$bin"

# synth writes the four files per scene, deterministically.
expect 0 "tabletop_0000: [0-9]+ objects" -- "$bin" synth --family tabletop --seed 3 --count 2 --out "$tmp/a" --size 160x120
expect 0 "" -- "$bin" synth --family tabletop --seed 3 --count 2 --out "$tmp/b" --size 160x120
for f in tabletop_0001_depth.png tabletop_0001_label.png tabletop_0001_camera.json tabletop_0001_truth.json; do
  if cmp -s "$tmp/a/$f" "$tmp/b/$f"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: $f differs between runs"; fi
done
expect 0 "shelf_0012" -- "$bin" synth --family shelf --first 12 --count 1 --out "$tmp/c" --pictures
[[ -s "$tmp/c/shelf_0012_truth.png" ]] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: no picture"; }
expect 2 "unknown scene family 'kitchen'" -- "$bin" synth --family kitchen --out "$tmp/d"
expect 2 "--count" -- "$bin" synth --count 0 --out "$tmp/d"
expect 2 "--size" -- "$bin" synth --size 640by480 --out "$tmp/d"
expect 2 "image_width_px" -- "$bin" synth --size 0x480 --out "$tmp/d"

# Parameters: dump, file, override, unknown keys.
expect 0 '"dropout_fraction": 0.005' -- "$bin" synth --out "$tmp/d" --dump-params
echo '{"synth": {"sensor": {"dropout_fraction": 0.5}}}' > "$tmp/p.json"
expect 0 '"dropout_fraction": 0.5' -- "$bin" info --params "$tmp/p.json" --dump-params
printf 'synth:\n  sensor:\n    noise_free: true\n' > "$tmp/p.yaml"
expect 0 '"noise_free": true' -- "$bin" info --params "$tmp/p.yaml" --dump-params
expect 0 '"max_objects": 3' -- "$bin" info --set synth.scene.max_objects=3 --dump-params
echo '{"synth": {"sensor": {"dropout": 0.5}}}' > "$tmp/typo.json"
expect 2 "unknown parameter 'synth.sensor.dropout'" -- "$bin" info --params "$tmp/typo.json" --dump-params
expect 2 "must be in \[0, 1\]" -- "$bin" info --set synth.sensor.dropout_fraction=3 --dump-params
expect 2 "cannot open" -- "$bin" info --params "$tmp/none.yaml" --dump-params

# info on good and bad inputs.
expect 0 "valid pixels: +[0-9]+ of 307200" -- "$bin" info --depth "${sample}_depth.png" --camera "${sample}_camera.json"
expect 2 "missing.png: cannot open" -- "$bin" info --depth "$tmp/missing.png" --camera "${sample}_camera.json"
head -c 3000 "${sample}_depth.png" > "$tmp/cut.png"
expect 2 "cut.png: corrupt or truncated PNG" -- "$bin" info --depth "$tmp/cut.png" --camera "${sample}_camera.json"
echo "hello" > "$tmp/text.png"
expect 2 "not a PNG" -- "$bin" info --depth "$tmp/text.png" --camera "${sample}_camera.json"
expect 2 "640x480 but the camera file says 160x120" -- "$bin" info --depth "${sample}_depth.png" --camera "$data/samples/tabletop160_0000_camera.json"
expect 2 "either --depth and --camera, or --pcd" -- "$bin" info
expect 2 "--depth needs --camera" -- "$bin" info --depth "${sample}_depth.png"
expect 2 "unit quaternion" -- "$bin" info --depth "${sample}_depth.png" --camera "${sample}_camera.json" --pose 0 0 1 2 0 0 0
echo '{"width": 640, "height": 480, "fx": 525, "fy": 525, "cx": 319.5}' > "$tmp/nocy.json"
expect 2 'missing "cy"' -- "$bin" info --depth "${sample}_depth.png" --camera "$tmp/nocy.json"
expect 2 "PCD header line .hello." -- "$bin" info --pcd "$tmp/text.png"

# segment: outputs, scoring, pose estimation, bad input.
expect 0 "objects: [1-9]" -- "$bin" segment --depth "${sample}_depth.png" --camera "${sample}_camera.json" \
  --json "$tmp/r.json" --labels "$tmp/l.png" --picture "$tmp/p.png"
for key in '"plane"' '"found": true' '"objects"' '"extent_m"' '"timing_ms"' '"hull"' '"hull_edge_open"'; do
  if grep -q -- "$key" "$tmp/r.json"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: $key not in JSON"; fi
done
expect 0 "valid pixels: +[0-9]+ of 307200" -- "$bin" info --depth "$tmp/l.png" --camera "${sample}_camera.json"
[[ -s "$tmp/p.png" ]] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: no segment picture"; }
printf '{"width":640,"height":480,"fx":525,"fy":525,"cx":319.5,"cy":239.5,"depth_scale_m":0.001}' > "$tmp/nopose.json"
expect 0 "camera pose: estimated" -- "$bin" segment --depth "${sample}_depth.png" --camera "$tmp/nopose.json"
expect 0 "camera pose: estimated" -- "$bin" segment --depth "${sample}_depth.png" --camera "${sample}_camera.json" \
  --estimate-pose
expect 2 "either --pose or --estimate-pose" -- "$bin" segment --depth "${sample}_depth.png" \
  --camera "${sample}_camera.json" --estimate-pose --pose 0 0 1 1 0 0 0
printf '{"width":640,"height":480,"fx":525,"fy":525,"cx":319.5,"cy":239.5,"depth_scale_m":1.0}' > "$tmp/metres.json"
expect 2 "implausible.*depth_scale_m" -- "$bin" segment --depth "${sample}_depth.png" --camera "$tmp/metres.json"
expect 2 "support_plane.inlier_distance_m = -0.01 must be > 0" -- "$bin" segment --depth "${sample}_depth.png" \
  --camera "${sample}_camera.json" --set support_plane.inlier_distance_m=-0.01
expect 0 "all +2 +recall" -- "$bin" segment --dir "$tmp/a"
# A side table: a second surface and its objects with support_plane.max_surfaces 2.
"$bin" synth --family side_table --seed 2026 --out "$tmp/side" >/dev/null
for line in "^surface 1: height [0-9.]+ m" "^  [0-9]+: .* on surface 1$"; do
  expect 0 "$line" -- "$bin" segment --depth "$tmp/side/side_table_0000_depth.png" \
    --camera "$tmp/side/side_table_0000_camera.json" --set support_plane.max_surfaces=2
done
expect 2 "support_plane.max_surfaces = 9 must be in \[1, 8\]" -- "$bin" segment --depth "${sample}_depth.png" \
  --camera "${sample}_camera.json" --set support_plane.max_surfaces=9
expect 0 "all +2 +recall.*plane height err median +[0-9.]+ mm" -- "$bin" segment --dir "$tmp/a" --estimate-pose
expect 2 "not a directory" -- "$bin" segment --dir "$tmp/nothing"
expect 0 "^total_ms_median [0-9.]+$" -- "$bin" bench --depth "${sample}_depth.png" --camera "${sample}_camera.json" --repeat 3
expect 0 "stage_ms_median normals" -- "$bin" bench --depth "${sample}_depth.png" --camera "${sample}_camera.json" --repeat 3
expect 2 "--repeat" -- "$bin" bench --depth "${sample}_depth.png" --camera "${sample}_camera.json" --repeat 0
expect 0 "support_plane.max_tilt_deg. \| deg \| 20" -- "$bin" params

# synth --sequence and track: layout, per-frame JSON, CLEAR-MOT, bad input.
expect 0 "sequence_000: 12 frames" -- "$bin" synth --sequence --count 1 --out "$tmp/seq" --size 160x120 \
  --set synth.sequence.frames=12
expect 0 "MOTA [0-9.]+" -- "$bin" track --dir "$tmp/seq/sequence_000" --out "$tmp/tracks"
for key in '"frame": 11' '"tracks"' '"status": "confirmed"' '"velocity"' '"object"'; do
  if grep -q -- "$key" "$tmp/tracks/frame_011.json"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: $key not in track JSON"; fi
done
mkdir -p "$tmp/tum"
cp "$tmp/seq/sequence_000/frame_000_depth.png" "$tmp/seq/sequence_000/frame_001_depth.png" "$tmp/tum/"
cp "$tmp/seq/sequence_000/frame_000_camera.json" "$tmp/tum/camera.json"
printf '# depth maps\n1.0 frame_000_depth.png\n1.1 frame_001_depth.png\n' > "$tmp/tum/depth.txt"
expect 0 "2 frames" -- "$bin" track --dir "$tmp/tum"
printf '1.1 frame_000_depth.png\n1.0 frame_001_depth.png\n' > "$tmp/tum/depth.txt"
expect 2 "time went backwards" -- "$bin" track --dir "$tmp/tum"
expect 2 "no sequence.json and no depth.txt" -- "$bin" track --dir "$tmp/d"
echo '{"frames": [{"depth": "x.png"}]}' > "$tmp/tum/sequence.json"
expect 2 "needs \"depth\" and \"camera\"" -- "$bin" track --dir "$tmp/tum"

# to-bag (when built with ROS): the sequence as a bag, bad input named.
if [[ "$("$bin" to-bag --dir "$tmp/d" --out "$tmp/x.bag" 2>&1)" != *"built without ROS"* ]]; then
  expect 0 "12 frames over 1.1 s on /camera/depth/image_raw and /camera/depth/camera_info; tf: odom -> base_link" -- \
    "$bin" to-bag --dir "$tmp/seq/sequence_000" --out "$tmp/seq.bag"
  expect 0 "12 frames .* on /camera/depth/points" -- "$bin" to-bag --dir "$tmp/seq/sequence_000" --out "$tmp/c.bag" --cloud
  expect 2 "no sequence.json and no depth.txt" -- "$bin" to-bag --dir "$tmp/d" --out "$tmp/x.bag"
  expect 2 "cannot write the bag" -- "$bin" to-bag --dir "$tmp/seq/sequence_000" --out "$tmp/no/such/dir/x.bag"
  expect 2 "frame rate must be >= 0" -- "$bin" to-bag --dir "$tmp/seq/sequence_000" --out "$tmp/x.bag" --frame-rate -3
fi

# plan: grasps in the result JSON, the picture, one object, presets, bad input.
expect 0 "article_0036: 1 objects cup" -- "$bin" synth --family article --first 36 --count 1 --out "$tmp/g"
expect 0 "object 1: (side|top) grasp, (right|left) arm, at" -- "$bin" plan --depth "$tmp/g/article_0036_depth.png" \
  --camera "$tmp/g/article_0036_camera.json" --json "$tmp/g/plan.json" --picture "$tmp/g/plan.png"
for key in '"grasps"' '"type": "side"' '"arm": "right"' '"pre_grasp_position"' '"orientation"' '"width"' '"score"' \
           '"waypoints"' '"name": "pre_grasp"' '"grasp_planning"' '"rejected"' '"gripper_collision"' '"plane"'; do
  if grep -q -- "$key" "$tmp/g/plan.json"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: $key not in plan JSON"; fi
done
[[ -s "$tmp/g/plan.png" ]] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: no plan picture"; }
expect 0 "object 1:" -- "$bin" plan --depth "$tmp/g/article_0036_depth.png" --camera "$tmp/g/article_0036_camera.json" \
  --object 1 --robot single_arm
expect 2 "object 7: no such object in this frame \(objects: 1\)" -- "$bin" plan --depth "$tmp/g/article_0036_depth.png" \
  --camera "$tmp/g/article_0036_camera.json" --object 7
expect 2 "unknown robot preset 'pr2' \(choices: cosero, single_arm\)" -- "$bin" plan --depth "$tmp/g/article_0036_depth.png" \
  --camera "$tmp/g/article_0036_camera.json" --robot pr2
expect 2 "robot.gripper.max_opening_m = -1 must be in" -- "$bin" plan --depth "$tmp/g/article_0036_depth.png" \
  --camera "$tmp/g/article_0036_camera.json" --set robot.gripper.max_opening_m=-1
expect 2 "robot.arm.max_reach_m" -- "$bin" plan --depth "$tmp/g/article_0036_depth.png" \
  --camera "$tmp/g/article_0036_camera.json" --set robot.arm.max_reach_m=5
expect 0 '"max_opening_m": 0.1,' -- "$bin" plan --robot single_arm --dump-params
expect 0 "object 1: no grasp: no feasible grasp; most candidates failed: width" -- "$bin" plan \
  --depth "$tmp/g/article_0036_depth.png" --camera "$tmp/g/article_0036_camera.json" --set robot.gripper.max_opening_m=0.04 \
  --set robot.gripper.preferred_width_m=0.03
"$bin" synth --family empty_table --count 1 --out "$tmp/e" >/dev/null
expect 0 "objects: 0" -- "$bin" plan --depth "$tmp/e/empty_table_0000_depth.png" --camera "$tmp/e/empty_table_0000_camera.json" \
  --json "$tmp/e/plan.json"
grep -q '"grasps": \[\]' "$tmp/e/plan.json" && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: empty scene grasps"; }
expect 2 "error" -- "$bin" plan --depth "$tmp/missing.png" --camera "$tmp/g/article_0036_camera.json"
expect 0 "cup +2 +2 +2 +0 +0 +2 +1.000" -- "$bin" grasp-eval --family article --first 40 --count 2
expect 2 "unknown scene family" -- "$bin" grasp-eval --family kitchen
# sim-grasp: grasps executed in MuJoCo; the per-object table, the last lines, pictures, a replay.
expect 0 "sim-grasp: success 2 of 2 \(rate 1.000\)" -- "$bin" sim-grasp --family article --first 0 --count 2 \
  --json "$tmp/sim.json" --pictures "$tmp/sim"
grep -q '"outcome": "success"' "$tmp/sim.json" && ls "$tmp"/sim/article_0000_*.png >/dev/null \
  && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: sim-grasp json or pictures"; }
expect 0 "baseline: success [0-9]+ of 1" -- "$bin" sim-grasp --family article --scene 37
expect 2 "unknown scene family" -- "$bin" sim-grasp --family kitchen
expect 2 "physics.timestep_s" -- "$bin" sim-grasp --set physics.timestep_s=0

# Determinism: every sample frame, segmented and planned twice in separate runs, gives the same
# JSON byte for byte (all but timing_ms, which is measured).
without_timing() { /usr/bin/python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); r.pop("timing_ms"); print(json.dumps(r, sort_keys=True))' "$1"; }
for camera in "$data"/samples/*_camera.json; do
  frame="${camera%_camera.json}"
  for command in segment plan; do
    for run in 1 2; do
      "$bin" "$command" --depth "${frame}_depth.png" --camera "$camera" --json "$tmp/det$run.json" >/dev/null 2>&1
      without_timing "$tmp/det$run.json" >"$tmp/det$run.txt" 2>/dev/null || echo "no result" >"$tmp/det$run.txt"
    done
    if cmp -s "$tmp/det1.txt" "$tmp/det2.txt" && ! grep -q "no result" "$tmp/det1.txt"; then
      passed=$((passed + 1))
    else
      failed=$((failed + 1))
      echo "FAIL: $command $(basename "$frame"): the JSON differs between two runs"
    fi
  done
done

echo "$passed passed, $failed failed"
[[ $failed -eq 0 ]]
