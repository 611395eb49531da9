#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/io/camera_file.hpp"
#include "tablegrasp/io/params_file.hpp"
#include "tablegrasp/io/pcd.hpp"
#include "tablegrasp/io/png.hpp"
#include "tablegrasp/sim/sequence.hpp"

namespace tablegrasp::io {
namespace {

namespace fs = std::filesystem;

class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tablegrasp_io_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  void write(const std::string& name, const std::string& bytes) const {
    std::ofstream(path(name), std::ios::binary) << bytes;
  }
  std::string read(const std::string& name) const {
    std::ifstream in(path(name), std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  fs::path dir_;
};

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST_F(IoTest, Png16RoundTrip) {
  Image16 image(7, 5, 1);
  for (std::size_t i = 0; i < image.data.size(); ++i) image.data[i] = std::uint16_t(i * 1777);
  write_png(path("a.png"), image);
  const Image16 back = read_png_gray16(path("a.png"));
  EXPECT_EQ(back.width, 7);
  EXPECT_EQ(back.height, 5);
  EXPECT_EQ(back.data, image.data);
  EXPECT_EQ(read_png_labels(path("a.png")).data, image.data);
}

TEST_F(IoTest, Png8RoundTripAndWidening) {
  Image8 gray(4, 3, 1);
  for (std::size_t i = 0; i < gray.data.size(); ++i) gray.data[i] = std::uint8_t(i * 20);
  write_png(path("g.png"), gray);
  const Image16 labels = read_png_labels(path("g.png"));
  for (std::size_t i = 0; i < gray.data.size(); ++i) EXPECT_EQ(labels.data[i], gray.data[i]);
  Image8 rgb(3, 2, 3);
  for (std::size_t i = 0; i < rgb.data.size(); ++i) rgb.data[i] = std::uint8_t(i * 13);
  write_png(path("c.png"), rgb);
  EXPECT_EQ(read_png_rgb8(path("c.png")).data, rgb.data);
}

TEST_F(IoTest, PngErrorsNameTheFileAndTheProblem) {
  EXPECT_NE(error_of([&] { read_png_gray16(path("missing.png")); }).find("missing.png"), std::string::npos);
  write("text.png", "this is not a png at all");
  EXPECT_NE(error_of([&] { read_png_gray16(path("text.png")); }).find("not a PNG"), std::string::npos);
  Image8 gray(40, 30, 1, 7);
  write_png(path("g8.png"), gray);
  EXPECT_NE(error_of([&] { read_png_gray16(path("g8.png")); }).find("16 bits"), std::string::npos);
  Image8 rgb(4, 4, 3, 9);
  write_png(path("rgb.png"), rgb);
  EXPECT_NE(error_of([&] { read_png_gray16(path("rgb.png")); }).find("single-channel"), std::string::npos);
  EXPECT_NE(error_of([&] { read_png_labels(path("rgb.png")); }).find("single-channel"), std::string::npos);
  // Truncated: the first half of a valid file.
  Image16 big(64, 64, 1);
  for (std::size_t i = 0; i < big.data.size(); ++i) big.data[i] = std::uint16_t(i * 7919);
  write_png(path("big.png"), big);
  const std::string bytes = read("big.png");
  write("cut.png", bytes.substr(0, bytes.size() / 2));
  const std::string message = error_of([&] { read_png_gray16(path("cut.png")); });
  EXPECT_NE(message.find("cut.png"), std::string::npos);
  EXPECT_NE(message.find("truncated"), std::string::npos);
  EXPECT_THROW(write_png(path("bad.png"), Image16(3, 3, 2)), InvalidArgument);
}

PcdCloud sample_cloud(bool colour, bool label) {
  PcdCloud c;
  c.width = 4;
  c.height = 3;
  for (int i = 0; i < 12; ++i) c.points.emplace_back(0.1f * i, -0.2f * i, 1.0f + 0.01f * i);
  c.points[5] = Vec3f::Constant(std::nanf(""));
  if (colour)
    for (int i = 0; i < 12; ++i) c.rgba.push_back(0xff000000u | std::uint32_t(i * 0x010203));
  if (label)
    for (int i = 0; i < 12; ++i) c.labels.push_back(std::uint32_t(i % 3));
  return c;
}

TEST_F(IoTest, PcdBinaryRoundTrip) {
  const PcdCloud c = sample_cloud(true, true);
  write_pcd(path("c.pcd"), c);
  const PcdCloud back = read_pcd(path("c.pcd"));
  ASSERT_EQ(back.width, 4);
  ASSERT_EQ(back.height, 3);
  for (int i = 0; i < 12; ++i) {
    if (i == 5) {
      EXPECT_TRUE(std::isnan(back.points[i].x()));
      continue;
    }
    EXPECT_EQ(back.points[i], c.points[i]);
  }
  EXPECT_EQ(back.rgba, c.rgba);
  EXPECT_EQ(back.labels, c.labels);
  const OrganizedCloud organized = to_organized_cloud(back);
  EXPECT_EQ(organized.num_valid, 11);
  EXPECT_FALSE(organized.valid(5));
  EXPECT_FLOAT_EQ(organized.depth_m[2], c.points[2].z());
}

TEST_F(IoTest, PcdAscii) {
  write("a.pcd",
        "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 2\n"
        "HEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n0 0 1 1\n0.5 0 1 2\nnan nan nan 0\n1 1 2 3\n");
  const PcdCloud c = read_pcd(path("a.pcd"));
  EXPECT_EQ(c.width, 2);
  EXPECT_EQ(c.height, 2);
  EXPECT_FLOAT_EQ(c.points[1].x(), 0.5f);
  EXPECT_TRUE(std::isnan(c.points[2].x()));
  EXPECT_EQ(c.labels, (std::vector<std::uint32_t>{1, 2, 0, 3}));
  write("short.pcd",
        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 2\nPOINTS 4\nDATA ascii\n0 0 "
        "1\n");
  // Too few bytes for the points the header claims: refused before reading; enough bytes but too
  // few values: refused where they end.
  EXPECT_NE(error_of([&] { read_pcd(path("short.pcd")); }).find("claims 4 points, but the file holds only"),
            std::string::npos);
  write("short_values.pcd",
        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 2\nPOINTS 4\nDATA ascii\n"
        "0.000 0.000 1.000 0.000 0.000 1.000 0.000 0.000 1.000 0.000 0.000\n");
  EXPECT_NE(error_of([&] { read_pcd(path("short_values.pcd")); }).find("ends after 3 of 4"), std::string::npos);
}

// LZF stream with literal runs and one back reference, as PCL's binary_compressed holds it.
std::string lzf_encode_for_test(const std::string& raw) {
  std::string out;
  std::size_t i = 0;
  // Encode a repeated 8-byte block as a back reference when it matches the previous 8 bytes.
  while (i < raw.size()) {
    if (i >= 8 && i + 8 <= raw.size() && raw.compare(i, 8, raw, i - 8, 8) == 0) {
      const std::size_t length = 8, back = 8 - 1;
      out.push_back(char(((length - 2) << 5) | (back >> 8)));
      out.push_back(char(back & 0xff));
      i += length;
      continue;
    }
    const std::size_t run = std::min<std::size_t>(8, raw.size() - i);
    out.push_back(char(run - 1));
    out.append(raw, i, run);
    i += run;
  }
  return out;
}

TEST_F(IoTest, PcdBinaryCompressed) {
  // Field-major layout: all x, then all y, then all z; z is constant so it compresses.
  const int n = 6;
  std::string raw;
  std::vector<float> xs{0, 1, 2, 3, 4, 5}, ys{0, 0, 0, 0, 0, 0}, zs{2, 2, 2, 2, 2, 2};
  for (const auto* field : {&xs, &ys, &zs}) raw.append(reinterpret_cast<const char*>(field->data()), n * 4);
  const std::string packed = lzf_encode_for_test(raw);
  std::string file =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 2\nPOINTS 6\nDATA "
      "binary_compressed\n";
  const std::uint32_t sizes[2] = {std::uint32_t(packed.size()), std::uint32_t(raw.size())};
  file.append(reinterpret_cast<const char*>(sizes), 8);
  write("z.pcd", file + packed);
  const PcdCloud c = read_pcd(path("z.pcd"));
  for (int i = 0; i < n; ++i) EXPECT_EQ(c.points[i], Vec3f(xs[i], ys[i], zs[i]));
  write("zcut.pcd", file + packed.substr(0, packed.size() - 3));
  EXPECT_THROW(read_pcd(path("zcut.pcd")), IoError);
}

TEST(RealData, PclMugCloudIsOrganized) {
  const std::string mug = std::string(TABLEGRASP_SHARED_DIR) + "/data/real/table_scene_mug_stereo_textured.pcd";
  if (!fs::exists(mug)) GTEST_SKIP() << "shared data not present";
  const PcdCloud c = read_pcd(mug);
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_EQ(c.rgba.size(), 640u * 480u);
  const OrganizedCloud organized = to_organized_cloud(c);
  EXPECT_GT(organized.num_valid, 150000);
  const CameraIntrinsics k = estimate_intrinsics(c);
  EXPECT_NEAR(k.cx, 320, 10);
}

TEST_F(IoTest, CameraJsonRoundTripAndErrors) {
  Camera camera;
  camera.intrinsics = {640, 480, 525, 525, 319.5, 239.5};
  camera.depth_scale_m = 0.0002;
  camera.T_base_camera = make_pose(Vec3d(0.1, 0, 1.4), Eigen::Vector4d(0.5, -0.5, 0.5, -0.5), "pose");
  write_camera_json(path("c.json"), camera);
  const Camera back = read_camera_json(path("c.json"));
  EXPECT_EQ(back.intrinsics.width, 640);
  EXPECT_DOUBLE_EQ(back.intrinsics.cx, 319.5);
  EXPECT_DOUBLE_EQ(back.depth_scale_m, 0.0002);
  ASSERT_TRUE(back.T_base_camera.has_value());
  EXPECT_TRUE(back.T_base_camera->isApprox(*camera.T_base_camera, 1e-12));

  write("nopose.json", R"({"width":160,"height":120,"fx":131.25,"fy":131.25,"cx":79.5,"cy":59.5})");
  const Camera unknown = read_camera_json(path("nopose.json"));
  EXPECT_FALSE(unknown.T_base_camera.has_value());
  EXPECT_DOUBLE_EQ(unknown.depth_scale_m, 0.001);

  write("nofx.json", R"({"width":160,"height":120,"fy":131.25,"cx":79.5,"cy":59.5})");
  EXPECT_NE(error_of([&] { read_camera_json(path("nofx.json")); }).find("\"fx\""), std::string::npos);
  write("negfx.json", R"({"width":160,"height":120,"fx":-1,"fy":131.25,"cx":79.5,"cy":59.5})");
  EXPECT_NE(error_of([&] { read_camera_json(path("negfx.json")); }).find("fx"), std::string::npos);
  write("quat.json", R"({"width":160,"height":120,"fx":1,"fy":1,"cx":79.5,"cy":59.5,
      "T_base_camera":{"position":[0,0,1],"orientation_wxyz":[1,1,0,0]}})");
  EXPECT_NE(error_of([&] { read_camera_json(path("quat.json")); }).find("unit quaternion"), std::string::npos);
  write("broken.json", R"({"width":160,)");
  EXPECT_NE(error_of([&] { read_camera_json(path("broken.json")); }).find("invalid JSON"), std::string::npos);
  write("zero.json", R"({"width":0,"height":120,"fx":1,"fy":1,"cx":79.5,"cy":59.5})");
  EXPECT_THROW(read_camera_json(path("zero.json")), Error);
}

TEST_F(IoTest, CameraInfoYaml) {
  write("info.yaml",
        "image_width: 640\nimage_height: 480\ncamera_name: depth\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
        "  data: [570.3, 0, 314.5, 0, 570.3, 235.5, 0, 0, 1]\ndistortion_model: plumb_bob\n");
  const Camera c = read_camera_file(path("info.yaml"));
  EXPECT_DOUBLE_EQ(c.intrinsics.fx, 570.3);
  EXPECT_DOUBLE_EQ(c.intrinsics.cy, 235.5);
  EXPECT_FALSE(c.T_base_camera.has_value());
  write("bad.yaml", "image_width: 640\nimage_height: 480\ncamera_matrix:\n  data: [1, 2]\n");
  EXPECT_NE(error_of([&] { read_camera_file(path("bad.yaml")); }).find("camera_matrix"), std::string::npos);
}

TEST_F(IoTest, DepthPngMustMatchTheCamera) {
  Camera camera;
  camera.intrinsics = {160, 120, 131.25, 131.25, 79.5, 59.5};
  Image16 png(80, 60, 1, 1000);
  write_png(path("d.png"), png);
  EXPECT_NE(error_of([&] { read_depth_png(path("d.png"), camera); }).find("80x60"), std::string::npos);
}

TEST_F(IoTest, ParamsRoundTripUnknownKeysAndTypes) {
  sim::SynthParams params;
  const auto visit = [&params](ParamVisitor& v) { params.visit(v); };
  params.sensor.dropout_fraction = 0.25;
  params.scene.max_objects = 4;
  write("p.json", params_to_json(visit));
  sim::SynthParams loaded;
  load_params_file(path("p.json"), [&loaded](ParamVisitor& v) { loaded.visit(v); });
  EXPECT_DOUBLE_EQ(loaded.sensor.dropout_fraction, 0.25);
  EXPECT_EQ(loaded.scene.max_objects, 4);

  write("p.yaml", "sensor:\n  noise_free: true\n  min_range_m: 0.4\nscene:\n  max_objects: 3\n");
  load_params_file(path("p.yaml"), [&loaded](ParamVisitor& v) { loaded.visit(v); });
  EXPECT_TRUE(loaded.sensor.noise_free);
  EXPECT_DOUBLE_EQ(loaded.sensor.min_range_m, 0.4);
  EXPECT_EQ(loaded.scene.max_objects, 3);
  EXPECT_DOUBLE_EQ(loaded.sensor.dropout_fraction, 0.25);  // untouched keys keep their value

  write("typo.yaml", "sensor:\n  dropout_fractoin: 0.1\n");
  EXPECT_NE(error_of([&] { load_params_file(path("typo.yaml"), visit); }).find("sensor.dropout_fractoin"),
            std::string::npos);
  write("type.json", R"({"scene": {"max_objects": 2.5}})");
  EXPECT_NE(error_of([&] { load_params_file(path("type.json"), visit); }).find("scene.max_objects"), std::string::npos);
  write("top.json", R"({"bogus": 1})");
  EXPECT_NE(error_of([&] { load_params_file(path("top.json"), visit); }).find("'bogus'"), std::string::npos);
  EXPECT_NE(params_to_markdown(visit).find("| `sensor.min_range_m` | m |"), std::string::npos);
}

}  // namespace
}  // namespace tablegrasp::io
