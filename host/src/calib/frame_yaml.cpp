#include "calib/frame_yaml.hpp"
#include "calib/text.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <optional>
#include <system_error>
#include <utility>

namespace sonoservo::host::calib {

namespace {

constexpr double kQuaternionNormTolerance = 1e-3;

// Parse state: the file name for messages and the first error.
struct Reader {
  std::string file;
  std::string error;

  std::string where(const YAML::Node& at) const {
    const YAML::Mark m = at.Mark();
    if (m.is_null()) return file + ": ";
    return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1) + ": ";
  }
  bool fail(const YAML::Node& at, const std::string& message) {
    error = where(at) + message;
    return false;
  }
};

const char* kind(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Null:
      return "nothing";
    default:
      return "a scalar";
  }
}

bool read_name(Reader& rd, const YAML::Node& n, const std::string& key, std::string& out) {
  if (!n.IsScalar()) return rd.fail(n, key + ": expected a frame name, got " + kind(n));
  out = n.Scalar();
  if (!is_frame_name(out)) {
    return rd.fail(n, key + ": '" + out +
                          "' is not a PLUS-style frame name (a letter, then letters, digits "
                          "or '_')");
  }
  return true;
}

bool read_number(Reader& rd, const YAML::Node& n, const std::string& key, double& out) {
  if (!n.IsScalar() || !parse_number(n.Scalar(), out)) {
    return rd.fail(n, key + ": expected a number, got " +
                          (n.IsScalar() ? "'" + n.Scalar() + "'" : std::string(kind(n))));
  }
  return true;
}

template <std::size_t N>
bool read_numbers(Reader& rd, const YAML::Node& n, const std::string& key,
                  std::array<double, N>& out) {
  if (!n.IsSequence()) {
    return rd.fail(n,
                   key + ": expected a list of " + std::to_string(N) + " numbers, got " + kind(n));
  }
  if (n.size() != N) {
    return rd.fail(
        n, key + ": expected " + std::to_string(N) + " numbers, got " + std::to_string(n.size()));
  }
  for (std::size_t i = 0; i < N; ++i) {
    if (!read_number(rd, n[i], key + "[" + std::to_string(i) + "]", out[i])) return false;
  }
  return true;
}

bool read_transform(Reader& rd, const YAML::Node& item, Transform& t) {
  if (!item.IsMap())
    return rd.fail(item, "transforms: each entry must be a map, got " + std::string(kind(item)));
  // Copy construction binds to the document's node (assignment would write into it).
  std::optional<YAML::Node> from;
  std::optional<YAML::Node> to;
  std::optional<YAML::Node> matrix;
  std::optional<YAML::Node> rotation;
  std::optional<YAML::Node> translation;
  for (const auto& kv : item) {
    const std::string key = kv.first.Scalar();
    const YAML::Node& v = kv.second;
    if (key == "from") {
      from.emplace(v);
    } else if (key == "to") {
      to.emplace(v);
    } else if (key == "matrix") {
      matrix.emplace(v);
    } else if (key == "rotation") {
      rotation.emplace(v);
    } else if (key == "translation_mm") {
      translation.emplace(v);
    } else if (key == "error_mm") {
      if (!v.IsNull() && !read_number(rd, v, key, t.error_mm)) return false;
      if (!std::isnan(t.error_mm) && !(t.error_mm >= 0.0 && std::isfinite(t.error_mm))) {
        return rd.fail(v, "error_mm: must be >= 0 mm (leave it out if unknown), got " + v.Scalar());
      }
    } else if (key == "date") {
      if (!v.IsScalar()) return rd.fail(v, "date: expected text, got " + std::string(kind(v)));
      t.date = v.Scalar();
    } else if (key == "timestamp_ns") {
      const std::string& s = v.Scalar();
      const auto res = std::from_chars(s.data(), s.data() + s.size(), t.timestamp_ns);
      if (!v.IsScalar() || s.empty() || res.ec != std::errc() || res.ptr != s.data() + s.size()) {
        return rd.fail(v, "timestamp_ns: expected a whole number of nanoseconds, got " +
                              (v.IsScalar() ? "'" + s + "'" : std::string(kind(v))));
      }
    } else if (key == "valid") {
      bool b = true;
      if (!v.IsScalar() || !YAML::convert<bool>::decode(v, b)) {
        return rd.fail(v, "valid: expected true or false");
      }
      t.valid = b;
    } else {
      return rd.fail(kv.first, "unknown key '" + key +
                                   "' in a transform (expected from, to, matrix, rotation, "
                                   "translation_mm, error_mm, date, timestamp_ns, valid)");
    }
  }
  if (!from) return rd.fail(item, "transform: missing 'from'");
  if (!to) return rd.fail(item, "transform: missing 'to'");
  if (!read_name(rd, *from, "from", t.from) || !read_name(rd, *to, "to", t.to)) return false;
  const std::string name = t.from + "->" + t.to;
  if (t.from == t.to) return rd.fail(*to, "transform " + name + ": from and to are the same frame");

  if (matrix && (rotation || translation)) {
    return rd.fail(
        *matrix,
        "transform " + name + ": give either 'matrix' or 'rotation' + 'translation_mm', not both");
  }
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  const YAML::Node* at = matrix ? &*matrix : nullptr;
  if (matrix) {
    std::array<double, 16> v{};
    if (!read_numbers(rd, *matrix, "matrix", v)) return false;
    m = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(v.data());
  } else {
    if (!rotation || !translation) {
      return rd.fail(item, "transform " + name +
                               ": needs 'matrix' (16 numbers) or 'rotation' [w, x, y, z] and "
                               "'translation_mm' [x, y, z]");
    }
    std::array<double, 4> q{};
    std::array<double, 3> p{};
    if (!read_numbers(rd, *rotation, "rotation", q)) return false;
    if (!read_numbers(rd, *translation, "translation_mm", p)) return false;
    const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
    const double norm = quat.norm();
    if (!(std::abs(norm - 1.0) <= kQuaternionNormTolerance)) {
      return rd.fail(*rotation, "rotation: |q| = " + sig_digits(6, norm) +
                                    ", expected a unit quaternion [w, x, y, z]");
    }
    m.topLeftCorner<3, 3>() = quat.normalized().toRotationMatrix();
    m.topRightCorner<3, 1>() = Eigen::Vector3d(p[0], p[1], p[2]);
    at = &*translation;
  }
  std::string why;
  if (!check_rigid(m, why)) return rd.fail(*at, (matrix ? "matrix: " : "translation_mm: ") + why);
  t.to_from.matrix() = m;
  return true;
}

bool read_graph(Reader& rd, const YAML::Node& root, FrameGraph& g) {
  if (root.IsNull()) return true;  // an empty document is an empty graph
  if (!root.IsMap()) {
    return rd.fail(root,
                   "expected a map with 'frames' and 'transforms', got " + std::string(kind(root)));
  }
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    const YAML::Node& v = kv.second;
    if (key == "frames") {
      if (v.IsNull()) continue;
      if (!v.IsSequence()) return rd.fail(v, "frames: expected a list of frame names");
      for (const auto& f : v) {
        std::string name;
        std::string err;
        if (!read_name(rd, f, "frames", name)) return false;
        if (!g.add_frame(name, err)) return rd.fail(f, "frames: " + err);
      }
    } else if (key == "transforms") {
      if (v.IsNull()) continue;
      if (!v.IsSequence()) return rd.fail(v, "transforms: expected a list of transforms");
      std::map<std::pair<std::string, std::string>, int> seen;  // frame pair -> line
      for (const auto& item : v) {
        Transform t;
        if (!read_transform(rd, item, t)) return false;
        const auto key_pair = std::minmax(t.from, t.to);
        const int line = item.Mark().line + 1;
        const auto [it, fresh] = seen.emplace(key_pair, line);
        if (!fresh) {
          return rd.fail(item, "transform " + t.from + "->" + t.to +
                                   ": a transform between these frames is already given at line " +
                                   std::to_string(it->second));
        }
        std::string err;
        if (!g.set(std::move(t), err)) return rd.fail(item, err);
      }
    } else if (key != "report") {  // the accuracy report `sonoservo calib` writes alongside
      return rd.fail(kv.first,
                     "unknown key '" + key + "' (expected 'frames', 'transforms' or 'report')");
    }
  }
  return true;
}

bool is_yaml_keyword(const std::string& s) {
  std::string lower(s);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](char c) {
    return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
  });
  for (const char* w : {"null", "true", "false", "yes", "no", "on", "off", "y", "n"}) {
    if (lower == w) return true;
  }
  return false;
}

// A frame name as a YAML scalar: plain unless YAML would read it as a bool or null.
std::string yaml_name(const std::string& s) {
  return is_yaml_keyword(s) ? "\"" + s + "\"" : s;
}

// A double-quoted YAML string.
std::string yaml_quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", static_cast<unsigned>(u));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace

std::string to_yaml(const FrameGraph& graph) {
  std::string out =
      "# sonoservo frame graph: T_to_from maps points in `from` into `to`; lengths in mm.\n";
  out += "frames: [";
  const std::vector<std::string> frames = graph.frames();
  for (std::size_t i = 0; i < frames.size(); ++i) out += (i > 0 ? ", " : "") + yaml_name(frames[i]);
  out += "]\n";
  if (graph.transforms().empty()) return out + "transforms: []\n";
  out += "transforms:\n";
  for (const Transform& t : graph.transforms()) {
    out += "  - from: " + yaml_name(t.from) + "\n";
    out += "    to: " + yaml_name(t.to) + "\n";
    const Eigen::Matrix4d& m = t.to_from.matrix();
    out += "    matrix: [";
    for (int r = 0; r < 4; ++r) {
      if (r > 0) out += ",\n             ";
      for (int c = 0; c < 4; ++c) out += (c > 0 ? ", " : "") + format_exact(m(r, c));
    }
    out += "]\n";
    if (!std::isnan(t.error_mm)) out += "    error_mm: " + format_exact(t.error_mm) + "\n";
    if (!t.date.empty()) out += "    date: " + yaml_quoted(t.date) + "\n";
    if (t.timestamp_ns != 0) out += "    timestamp_ns: " + std::to_string(t.timestamp_ns) + "\n";
    if (!t.valid) out += "    valid: false\n";
  }
  return out;
}

bool from_yaml(std::string_view text, std::string_view file_name, FrameGraph& out,
               std::string& error) {
  Reader rd;
  rd.file = file_name.empty() ? std::string("(yaml)") : std::string(file_name);
  try {
    const YAML::Node root = YAML::Load(std::string(text));
    FrameGraph g = out;
    if (!read_graph(rd, root, g)) {
      error = rd.error;
      return false;
    }
    out = std::move(g);
    return true;
  } catch (const YAML::Exception& e) {
    error = rd.file;
    if (!e.mark.is_null()) {
      error += ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1);
    }
    error += ": not valid YAML (" + e.msg + ")";
  } catch (const std::exception& e) {
    error = rd.file + ": " + e.what();
  }
  return false;
}

}  // namespace sonoservo::host::calib
