#include "cli/calib_io.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <utility>

#include "sonoservo/protocol_io/errno_text.hpp"
#include "volume/sequence.hpp"
#include "volume/volume_io.hpp"

namespace sonoservo::host::calib_io {
namespace {

std::string where(const std::string& path, std::size_t line) {
  return path + ":" + std::to_string(line);
}

bool is_separator(char c) {
  return c == ',' || c == ';' || c == '\t' || c == ' ' || c == '\r';
}

// Splits a line into numbers; false (with the offending field) if one is not a number.
bool parse_numbers(std::string_view s, std::vector<double>& out, std::string& bad) {
  out.clear();
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_separator(s[i])) ++i;
    if (i >= s.size()) break;
    std::size_t j = i;
    while (j < s.size() && !is_separator(s[j])) ++j;
    const std::string_view field = s.substr(i, j - i);
    double v = 0.0;
    // std::from_chars: locale-independent, and it reports where a field stops being a number.
    const char* first = field.data();
    if (!field.empty() && field.front() == '+') ++first;
    const auto [end, ec] = std::from_chars(first, field.data() + field.size(), v);
    if (ec != std::errc() || end != field.data() + field.size()) {
      bad = std::string(field);
      return false;
    }
    out.push_back(v);
    i = j;
  }
  return true;
}

std::string allowed_text(const std::vector<std::size_t>& allowed) {
  std::string s;
  for (std::size_t k = 0; k < allowed.size(); ++k) {
    if (k > 0) s += k + 1 == allowed.size() ? " or " : ", ";
    s += std::to_string(allowed[k]);
  }
  return s;
}

std::int64_t mono_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

bool read_csv(const std::string& path, const std::vector<std::size_t>& allowed,
              std::vector<CsvRow>& rows, std::string& error) {
  rows.clear();
  std::ifstream in(path);
  if (!in) {
    error = path + ": cannot open: " + protocol_io::errno_text(errno);
    return false;
  }
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::size_t>(std::max<std::streamoff>(in.tellg(), 0));
  in.seekg(0, std::ios::beg);
  Progress progress("reading " + path, size, 4U << 20U);  // bytes; files of 4 MiB and more
  std::string text;
  std::size_t line_no = 0;
  std::size_t width = 0;
  std::size_t bytes = 0;
  std::vector<double> values;
  bool seen_content = false;
  while (std::getline(in, text)) {
    ++line_no;
    bytes += text.size() + 1;
    if ((line_no & 4095U) == 0) progress.update(bytes);
    if (const std::size_t hash = text.find('#'); hash != std::string::npos) text.resize(hash);
    if (std::all_of(text.begin(), text.end(), [](char c) { return is_separator(c); })) continue;
    std::string bad;
    if (!parse_numbers(text, values, bad)) {
      if (!seen_content) {  // a header line
        seen_content = true;
        continue;
      }
      error = where(path, line_no) + ": '" + bad + "' is not a number";
      return false;
    }
    seen_content = true;
    for (const double v : values) {
      if (!std::isfinite(v)) {
        error = where(path, line_no) + ": not a finite number";
        return false;
      }
    }
    const bool ok_width =
        allowed.empty() ? (width == 0 || values.size() == width)
                        : std::find(allowed.begin(), allowed.end(), values.size()) != allowed.end();
    if (!ok_width) {
      error = where(path, line_no) + ": expected " +
              (allowed.empty() ? std::to_string(width) : allowed_text(allowed)) + " numbers, got " +
              std::to_string(values.size());
      return false;
    }
    if (width == 0) width = values.size();
    rows.push_back(CsvRow{line_no, values});
  }
  if (in.bad()) {
    error = path + ": read error: " + protocol_io::errno_text(errno);
    return false;
  }
  if (rows.empty()) {
    error = path + ": no data rows";
    return false;
  }
  return true;
}

bool read_pose_csv(const std::string& path, std::vector<Pose>& poses, std::string& error) {
  std::vector<CsvRow> rows;
  if (!read_csv(path, {13, 8}, rows, error)) return false;
  poses.clear();
  poses.reserve(rows.size());
  for (const CsvRow& r : rows) {
    Pose p;
    p.t_s = r.values[0];
    p.line = r.line;
    if (r.values.size() == 13) {
      Eigen::Matrix3d m;
      for (std::size_t i = 0; i < 3; ++i) {
        const auto ei = static_cast<Eigen::Index>(i);
        for (std::size_t j = 0; j < 3; ++j)
          m(ei, static_cast<Eigen::Index>(j)) = r.values[1 + 4 * i + j];
        p.pose.translation()[ei] = r.values[4 + 4 * i];
      }
      const double dev = (m.transpose() * m - Eigen::Matrix3d::Identity()).norm();
      if (dev > 1e-3 || m.determinant() < 0.0) {
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      ": the rotation part is not a rotation (|R^T R - I| = %.3g, det %.3g)", dev,
                      m.determinant());
        error = where(path, r.line) + buf;
        return false;
      }
      const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
      p.pose.linear() = svd.matrixU() * svd.matrixV().transpose();
    } else {
      Eigen::Quaterniond q(r.values[4], r.values[5], r.values[6], r.values[7]);
      if (q.norm() < 0.5 || q.norm() > 1.5) {
        error = where(path, r.line) + ": the quaternion's norm is " + std::to_string(q.norm()) +
                ", not 1 (columns: t_s, x, y, z, qw, qx, qy, qz)";
        return false;
      }
      q.normalize();
      p.pose.linear() = q.toRotationMatrix();
      p.pose.translation() = Eigen::Vector3d(r.values[1], r.values[2], r.values[3]);
    }
    poses.push_back(p);
  }
  return true;
}

bool read_pose_sequence(const std::string& path, const std::string& from, const std::string& to,
                        std::vector<Pose>& poses, std::size_t& skipped, std::string& error) {
  volume::Sequence seq;
  if (const volume::IoResult r = volume::read_sequence(path, seq); !r) {
    error = r.message;
    return false;
  }
  poses.clear();
  skipped = 0;
  for (std::size_t f = 0; f < seq.frames.size(); ++f) {
    const volume::FrameInfo& fi = seq.frames[f];
    std::optional<Eigen::Matrix4d> m = fi.transform(from, to);
    if (!m) {
      // Through a common frame: T_to_from = T_to_x · T_x_from.
      for (const volume::NamedTransform& t : fi.transforms) {
        const auto a = fi.transform(from, t.to);
        const auto b = fi.transform(t.to, to);
        if (t.to != from && t.to != to && a && b) {
          m = *b * *a;
          break;
        }
      }
    }
    if (!m) {
      ++skipped;
      continue;
    }
    Pose p;
    p.t_s = fi.timestamp_s.value_or(std::numeric_limits<double>::quiet_NaN());
    p.line = f + 1;
    p.pose.matrix() = *m;
    poses.push_back(p);
  }
  if (poses.empty()) {
    error = path + ": no frame has a usable " + from + "To" + to + " transform (" +
            std::to_string(seq.frames.size()) + " frames; the transform is missing, not OK, " +
            "or not reachable through one common frame)";
    return false;
  }
  return true;
}

bool read_poses(const std::string& spec, std::vector<Pose>& poses, std::string& error) {
  const std::size_t colon = spec.rfind(':');
  if (colon != std::string::npos && colon > 0) {
    const std::string file = spec.substr(0, colon);
    const std::string name = spec.substr(colon + 1);
    if (ends_with(file, ".mha") || ends_with(file, ".mhd") || ends_with(file, ".nrrd") ||
        ends_with(file, ".nhdr")) {
      std::string from;
      std::string to;
      const std::string bare =
          ends_with(name, "Transform") ? name.substr(0, name.size() - 9) : name;
      if (!volume::split_transform_name(bare, from, to)) {
        error = spec + ": '" + name + "' is not a transform name like StylusToReference";
        return false;
      }
      std::size_t skipped = 0;
      if (!read_pose_sequence(file, from, to, poses, skipped, error)) return false;
      if (skipped > 0) {
        std::fprintf(stderr, "%s: %zu frames without a usable %s skipped\n", file.c_str(), skipped,
                     bare.c_str());
      }
      return true;
    }
  }
  return read_pose_csv(spec, poses, error);
}

bool pair_by_time(const std::vector<Pose>& a, const std::string& a_name, const std::vector<Pose>& b,
                  const std::string& b_name, double max_dt_s, std::vector<Eigen::Isometry3d>& out_a,
                  std::vector<Eigen::Isometry3d>& out_b, std::string& error) {
  out_a.clear();
  out_b.clear();
  const auto timed = [](const std::vector<Pose>& v) {
    return std::all_of(v.begin(), v.end(), [](const Pose& p) { return std::isfinite(p.t_s); });
  };
  if (!timed(a) || !timed(b)) {
    if (a.size() != b.size()) {
      error = a_name + " has " + std::to_string(a.size()) + " poses and " + b_name + " " +
              std::to_string(b.size()) + ": without timestamps they pair by order and must match";
      return false;
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
      out_a.push_back(a[i].pose);
      out_b.push_back(b[i].pose);
    }
    return true;
  }
  for (const Pose& pa : a) {
    const Pose* best = nullptr;
    for (const Pose& pb : b) {
      if (best == nullptr || std::abs(pb.t_s - pa.t_s) < std::abs(best->t_s - pa.t_s)) best = &pb;
    }
    if (best == nullptr || std::abs(best->t_s - pa.t_s) > max_dt_s) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    ":%zu: mismatched timestamps: no pose of %s within %.3g s of t = %.6f s "
                    "(nearest %.6f s)",
                    pa.line, b_name.c_str(), max_dt_s, pa.t_s, best ? best->t_s : 0.0);
      error = a_name + buf;
      return false;
    }
    out_a.push_back(pa.pose);
    out_b.push_back(best->pose);
  }
  return true;
}

bool write_atomic(const std::string& path, const std::string& text, std::string& error) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    error = tmp + ": cannot create: " + protocol_io::errno_text(errno);
    return false;
  }
  std::size_t off = 0;
  while (off < text.size()) {
    const ssize_t n = ::write(fd, text.data() + off, text.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error = tmp + ": write failed: " + protocol_io::errno_text(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      return false;
    }
    off += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    error = tmp + ": fsync failed: " + protocol_io::errno_text(errno);
    ::close(fd);
    ::unlink(tmp.c_str());
    return false;
  }
  ::close(fd);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    error = path + ": rename failed: " + protocol_io::errno_text(errno);
    ::unlink(tmp.c_str());
    return false;
  }
  const std::size_t slash = path.rfind('/');
  const std::string dir =
      slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    (void)::fsync(dfd);
    ::close(dfd);
  }
  return true;
}

Progress::Progress(std::string label, std::size_t total, std::size_t min_total)
    : label_(std::move(label)),
      total_(total),
      active_(total >= min_total && ::isatty(STDERR_FILENO) == 1) {}

Progress::~Progress() {
  if (active_ && last_ns_ != 0) std::fprintf(stderr, "\r%s: done%30s\n", label_.c_str(), "");
}

void Progress::update(std::size_t done) {
  if (!active_) return;
  const std::int64_t now = mono_ns();
  if (last_ns_ != 0 && now - last_ns_ < 500'000'000) return;
  last_ns_ = now;
  std::fprintf(stderr, "\r%s: %3zu %% (%zu of %zu)", label_.c_str(),
               total_ == 0 ? 100 : done * 100 / total_, done, total_);
}

}  // namespace sonoservo::host::calib_io
