#include "tablegrasp/io/pcd.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>

#include "tablegrasp/core/errors.hpp"

namespace tablegrasp::io {
namespace {

struct Field {
  std::string name;
  int size = 4;
  char type = 'F';
  int count = 1;
  int offset = 0;  // byte offset within a point (binary) or first token index (ascii)
};

// Far beyond any real field (PCL's largest descriptors have a few hundred values): the sizes stay
// well inside int.
constexpr int kMaxFieldCount = 65536;
constexpr int kMaxPointBytes = 1 << 20;

struct Header {
  std::vector<Field> fields;
  int width = 0, height = 0;
  long long points = -1;
  std::string data;
  Pose viewpoint = Pose::Identity();
  int point_size = 0;  // bytes per point
  int tokens_per_point = 0;
};

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw IoError(path + ": " + what); }

Header parse_header(std::istream& in, const std::string& path) {
  Header header;
  std::string line;
  std::vector<std::string> sizes, types, counts;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key;
    words >> key;
    std::vector<std::string> values{std::istream_iterator<std::string>(words), {}};
    if (key == "VERSION") continue;
    if (key == "FIELDS") {
      for (const auto& name : values) header.fields.push_back({name});
    } else if (key == "SIZE") {
      sizes = values;
    } else if (key == "TYPE") {
      types = values;
    } else if (key == "COUNT") {
      counts = values;
    } else if (key == "WIDTH" && values.size() == 1) {
      header.width = std::atoi(values[0].c_str());
    } else if (key == "HEIGHT" && values.size() == 1) {
      header.height = std::atoi(values[0].c_str());
    } else if (key == "POINTS" && values.size() == 1) {
      header.points = std::atoll(values[0].c_str());
    } else if (key == "VIEWPOINT" && values.size() == 7) {
      double v[7];
      for (int i = 0; i < 7; ++i) v[i] = std::atof(values[i].c_str());
      header.viewpoint = Pose::Identity();
      header.viewpoint.translation() = Vec3d(v[0], v[1], v[2]);
      Quatd q(v[3], v[4], v[5], v[6]);
      if (q.norm() > 1e-9) header.viewpoint.linear() = q.normalized().toRotationMatrix();
    } else if (key == "DATA" && values.size() == 1) {
      header.data = values[0];
      break;
    } else {
      fail(path, "unexpected PCD header line '" + line + "'");
    }
  }
  if (header.data.empty()) fail(path, "not a PCD file (no DATA line)");
  if (header.data != "ascii" && header.data != "binary" && header.data != "binary_compressed")
    fail(path, "unknown PCD DATA type '" + header.data + "'");
  const std::size_t n = header.fields.size();
  if (n == 0 || sizes.size() != n || types.size() != n || (!counts.empty() && counts.size() != n))
    fail(path, "PCD header FIELDS, SIZE, TYPE and COUNT disagree in length");
  int offset = 0, token = 0;
  for (std::size_t i = 0; i < n; ++i) {
    Field& f = header.fields[i];
    f.size = std::atoi(sizes[i].c_str());
    f.type = types[i].empty() ? '?' : types[i][0];
    f.count = counts.empty() ? 1 : std::atoi(counts[i].c_str());
    if ((f.size != 1 && f.size != 2 && f.size != 4 && f.size != 8) || f.count < 1 ||
        (f.type != 'F' && f.type != 'I' && f.type != 'U'))
      fail(path, "unsupported PCD field '" + f.name + "' (size " + sizes[i] + ", type " + types[i] + ")");
    if (f.count > kMaxFieldCount) fail(path, "PCD field '" + f.name + "' has COUNT " + counts[i] + " (at most 65536)");
    f.offset = header.data == "ascii" ? token : offset;
    offset += f.size * f.count;
    token += f.count;
    if (offset > kMaxPointBytes) fail(path, "PCD points larger than 1 MiB each");
  }
  header.point_size = offset;
  header.tokens_per_point = token;
  if (header.width <= 0 || header.height <= 0) fail(path, "PCD WIDTH and HEIGHT must be positive");
  if (header.points >= 0 && header.points != (long long)header.width * header.height)
    fail(path, "PCD POINTS disagrees with WIDTH x HEIGHT");
  if ((long long)header.width * header.height > 100'000'000) fail(path, "PCD cloud too large");
  return header;
}

const Field* find_field(const Header& header, const char* name) {
  for (const auto& f : header.fields)
    if (f.name == name) return &f;
  return nullptr;
}

// Reads one value of a field from raw bytes as double.
double read_value(const unsigned char* bytes, const Field& f) {
  switch (f.type) {
    case 'F': {
      if (f.size == 4) {
        float v;
        std::memcpy(&v, bytes, 4);
        return v;
      }
      if (f.size == 8) {
        double v;
        std::memcpy(&v, bytes, 8);
        return v;
      }
      break;
    }
    case 'U': {
      if (f.size == 1) return bytes[0];
      if (f.size == 2) {
        std::uint16_t v;
        std::memcpy(&v, bytes, 2);
        return v;
      }
      if (f.size == 4) {
        std::uint32_t v;
        std::memcpy(&v, bytes, 4);
        return v;
      }
      if (f.size == 8) {
        std::uint64_t v;
        std::memcpy(&v, bytes, 8);
        return double(v);
      }
      break;
    }
    case 'I': {
      if (f.size == 1) return static_cast<signed char>(bytes[0]);
      if (f.size == 2) {
        std::int16_t v;
        std::memcpy(&v, bytes, 2);
        return v;
      }
      if (f.size == 4) {
        std::int32_t v;
        std::memcpy(&v, bytes, 4);
        return v;
      }
      if (f.size == 8) {
        std::int64_t v;
        std::memcpy(&v, bytes, 8);
        return double(v);
      }
      break;
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

std::uint32_t read_bits32(const unsigned char* bytes) {
  std::uint32_t v;
  std::memcpy(&v, bytes, 4);
  return v;
}

// LZF decompression (the format PCL's binary_compressed uses): a literal run when the control
// byte is < 32, otherwise a back reference of length (ctrl >> 5) + 2 (+ next byte when 7).
bool lzf_decompress(const unsigned char* in, std::size_t in_size, unsigned char* out, std::size_t out_size) {
  std::size_t ip = 0, op = 0;
  while (ip < in_size) {
    unsigned ctrl = in[ip++];
    if (ctrl < 32) {
      const std::size_t run = ctrl + 1;
      if (ip + run > in_size || op + run > out_size) return false;
      std::memcpy(out + op, in + ip, run);
      ip += run;
      op += run;
    } else {
      std::size_t length = ctrl >> 5;
      if (length == 7) {
        if (ip >= in_size) return false;
        length += in[ip++];
      }
      length += 2;
      if (ip >= in_size) return false;
      const std::size_t back = ((ctrl & 0x1f) << 8) + in[ip++] + 1;
      if (back > op || op + length > out_size) return false;
      for (std::size_t k = 0; k < length; ++k, ++op) out[op] = out[op - back];  // may overlap
    }
  }
  return op == out_size;
}

}  // namespace

PcdCloud read_pcd(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, std::string("cannot open (") + std::strerror(errno) + ")");
  const Header header = parse_header(in, path);
  const Field* fx = find_field(header, "x");
  const Field* fy = find_field(header, "y");
  const Field* fz = find_field(header, "z");
  if (!fx || !fy || !fz) fail(path, "PCD has no x y z fields");
  const Field* frgb = find_field(header, "rgb");
  if (!frgb) frgb = find_field(header, "rgba");
  const Field* flabel = find_field(header, "label");
  if (frgb && frgb->size != 4) fail(path, "PCD rgb field must be 4 bytes");

  // The header's point count is a claim: checked against the bytes the file holds before any buffer
  // is sized by it (ascii needs at least two characters per value; LZF expands at most about
  // 100 times).
  const std::size_t n = std::size_t(header.width) * header.height;
  const std::streamoff data_start = in.tellg();
  in.seekg(0, std::ios::end);
  const std::size_t left = std::size_t(std::max<std::streamoff>(0, in.tellg() - data_start));
  in.seekg(data_start);
  const std::size_t least = header.data == "ascii"    ? n * std::size_t(header.tokens_per_point) * 2
                            : header.data == "binary" ? n * header.point_size
                                                      : n * header.point_size / 128;
  if (least > left)
    fail(path, "PCD header claims " + std::to_string(n) + " points, but the file holds only " + std::to_string(left) +
                   " bytes of data");

  PcdCloud cloud;
  cloud.width = header.width;
  cloud.height = header.height;
  cloud.sensor_pose = header.viewpoint;
  cloud.points.resize(n);
  if (frgb) cloud.rgba.resize(n);
  if (flabel) cloud.labels.resize(n);

  if (header.data == "ascii") {
    std::vector<double> tokens(header.tokens_per_point);
    std::string word;
    for (std::size_t i = 0; i < n; ++i) {
      for (int t = 0; t < header.tokens_per_point; ++t) {
        if (!(in >> word))
          fail(path, "PCD ascii data ends after " + std::to_string(i) + " of " + std::to_string(n) + " points");
        tokens[t] = (word == "nan" || word == "NaN") ? std::numeric_limits<double>::quiet_NaN()
                                                     : std::strtod(word.c_str(), nullptr);
      }
      cloud.points[i] = Vec3f(float(tokens[fx->offset]), float(tokens[fy->offset]), float(tokens[fz->offset]));
      if (frgb) {
        // PCL writes rgb in ascii as the float whose bits are the packed colour, rgba as an integer.
        const double value = tokens[frgb->offset];
        if (frgb->type == 'F') {
          const float f = float(value);
          std::memcpy(&cloud.rgba[i], &f, 4);
        } else {
          cloud.rgba[i] = std::uint32_t(value);
        }
      }
      if (flabel) cloud.labels[i] = std::uint32_t(tokens[flabel->offset]);
    }
    return cloud;
  }

  // Binary: one buffer of n points. binary_compressed stores each field's values contiguously.
  const std::size_t total = n * header.point_size;
  std::vector<unsigned char> raw(total);
  bool field_major = false;
  if (header.data == "binary") {
    in.read(reinterpret_cast<char*>(raw.data()), std::streamsize(total));
    if (std::size_t(in.gcount()) != total)
      fail(path,
           "PCD binary data truncated (" + std::to_string(in.gcount()) + " of " + std::to_string(total) + " bytes)");
  } else {
    std::uint32_t sizes[2] = {0, 0};
    in.read(reinterpret_cast<char*>(sizes), 8);
    if (in.gcount() != 8) fail(path, "PCD compressed data truncated (no size header)");
    if (sizes[1] != total)
      fail(path, "PCD compressed data holds " + std::to_string(sizes[1]) + " bytes, expected " + std::to_string(total));
    if (left < 8 || sizes[0] > left - 8)
      fail(path, "PCD compressed data truncated (" + std::to_string(sizes[0]) + " bytes claimed)");
    std::vector<unsigned char> compressed(sizes[0]);
    in.read(reinterpret_cast<char*>(compressed.data()), sizes[0]);
    if (std::size_t(in.gcount()) != sizes[0]) fail(path, "PCD compressed data truncated");
    if (!lzf_decompress(compressed.data(), compressed.size(), raw.data(), total))
      fail(path, "PCD compressed data is corrupt (LZF decompression failed)");
    field_major = true;
  }
  // Byte address of value `k` of field `f` of point `i`.
  auto at = [&](const Field& f, std::size_t i) -> const unsigned char* {
    if (field_major) return raw.data() + n * f.offset + i * f.size * f.count;
    return raw.data() + i * header.point_size + f.offset;
  };
  for (std::size_t i = 0; i < n; ++i) {
    cloud.points[i] = Vec3f(float(read_value(at(*fx, i), *fx)), float(read_value(at(*fy, i), *fy)),
                            float(read_value(at(*fz, i), *fz)));
    if (frgb) cloud.rgba[i] = read_bits32(at(*frgb, i));
    if (flabel) cloud.labels[i] = std::uint32_t(read_value(at(*flabel, i), *flabel));
  }
  return cloud;
}

void write_pcd(const std::string& path, const PcdCloud& cloud) {
  const std::size_t n = std::size_t(cloud.width) * cloud.height;
  if (cloud.width <= 0 || cloud.height <= 0 || cloud.points.size() != n ||
      (!cloud.rgba.empty() && cloud.rgba.size() != n) || (!cloud.labels.empty() && cloud.labels.size() != n))
    throw InvalidArgument(path + ": cloud buffers disagree with width x height");
  std::ofstream out(path, std::ios::binary);
  if (!out) fail(path, std::string("cannot open for writing (") + std::strerror(errno) + ")");
  const bool rgb = !cloud.rgba.empty(), label = !cloud.labels.empty();
  const Quatd q(cloud.sensor_pose.linear());
  const Vec3d t = cloud.sensor_pose.translation();
  out << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z" << (rgb ? " rgb" : "")
      << (label ? " label" : "") << "\nSIZE 4 4 4" << (rgb ? " 4" : "") << (label ? " 4" : "") << "\nTYPE F F F"
      << (rgb ? " F" : "") << (label ? " U" : "") << "\nCOUNT 1 1 1" << (rgb ? " 1" : "") << (label ? " 1" : "")
      << "\nWIDTH " << cloud.width << "\nHEIGHT " << cloud.height << "\nVIEWPOINT " << t.x() << ' ' << t.y() << ' '
      << t.z() << ' ' << q.w() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << "\nPOINTS " << n << "\nDATA binary\n";
  std::vector<unsigned char> buffer;
  const std::size_t point_size = 12 + (rgb ? 4 : 0) + (label ? 4 : 0);
  buffer.resize(n * point_size);
  for (std::size_t i = 0; i < n; ++i) {
    unsigned char* p = buffer.data() + i * point_size;
    std::memcpy(p, cloud.points[i].data(), 12);
    if (rgb) std::memcpy(p + 12, &cloud.rgba[i], 4);
    if (label) std::memcpy(p + 12 + (rgb ? 4 : 0), &cloud.labels[i], 4);
  }
  out.write(reinterpret_cast<const char*>(buffer.data()), std::streamsize(buffer.size()));
  if (!out) fail(path, "write failed");
}

OrganizedCloud to_organized_cloud(const PcdCloud& pcd) {
  if (pcd.height <= 1)
    throw InvalidArgument("the PCD cloud is not organized (height " + std::to_string(pcd.height) + ")");
  OrganizedCloud cloud;
  cloud.width = pcd.width;
  cloud.height = pcd.height;
  cloud.points.resize(pcd.points.size());
  cloud.depth_m.resize(pcd.points.size());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < pcd.points.size(); ++i) {
    const Vec3f& p = pcd.points[i];
    const bool ok = p.allFinite() && p.z() > 0.0f;
    cloud.points[i] = ok ? p : Vec3f::Constant(nan);
    cloud.depth_m[i] = ok ? p.z() : nan;
    cloud.num_valid += ok;
  }
  return cloud;
}

CameraIntrinsics estimate_intrinsics(const PcdCloud& pcd) {
  // Independent line fits u = fx * (x / z) + cx and v = fy * (y / z) + cy.
  Eigen::Matrix2d A_u = Eigen::Matrix2d::Zero(), A_v = Eigen::Matrix2d::Zero();
  Vec2d b_u = Vec2d::Zero(), b_v = Vec2d::Zero();
  int used = 0;
  for (int v = 0; v < pcd.height; ++v)
    for (int u = 0; u < pcd.width; ++u) {
      const Vec3f& p = pcd.points[std::size_t(v) * pcd.width + u];
      if (!p.allFinite() || p.z() <= 0.0f) continue;
      const Vec2d a_u(p.x() / p.z(), 1.0), a_v(p.y() / p.z(), 1.0);
      A_u += a_u * a_u.transpose();
      b_u += a_u * u;
      A_v += a_v * a_v.transpose();
      b_v += a_v * v;
      ++used;
    }
  if (used < 100)
    throw InvalidArgument("cannot estimate camera intrinsics: only " + std::to_string(used) + " valid points");
  const Vec2d fu = A_u.ldlt().solve(b_u), fv = A_v.ldlt().solve(b_v);
  CameraIntrinsics k;
  k.width = pcd.width;
  k.height = pcd.height;
  k.fx = fu[0];
  k.cx = fu[1];
  k.fy = fv[0];
  k.cy = fv[1];
  k.validate();
  return k;
}

}  // namespace tablegrasp::io
