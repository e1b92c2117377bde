#include "cli/track_follow_summary.hpp"

#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <fstream>
#include <type_traits>

namespace sonoservo::host {
namespace {

using ull = unsigned long long;

void emit_vec(YAML::Emitter& e, const char* key, const Eigen::Vector3d& v) {
  e << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq << v.x() << v.y() << v.z()
    << YAML::EndSeq;
}

// Reads one key of a map, naming it when it is missing or of the wrong type.
class Reader {
 public:
  Reader(const std::string& file, std::string& error) : file_(file), error_(error) {}

  template <typename T>
  bool get(const YAML::Node& map, const std::string& where, const char* key, T& out) {
    const YAML::Node n = map[key];
    if (!n) return fail(where + key + ": missing");
    try {
      out = n.as<T>();
    } catch (const YAML::Exception&) {
      return fail(where + key + ": not a " + kind<T>() + " (line " +
                  std::to_string(n.Mark().line + 1) + ")");
    }
    return true;
  }
  bool vec(const YAML::Node& map, const std::string& where, const char* key, Eigen::Vector3d& v) {
    const YAML::Node n = map[key];
    if (!n) return fail(where + key + ": missing");
    if (!n.IsSequence() || n.size() != 3) {
      return fail(where + key + ": expected [x, y, z] (line " + std::to_string(n.Mark().line + 1) +
                  ")");
    }
    try {
      for (std::size_t i = 0; i < 3; ++i) v[static_cast<Eigen::Index>(i)] = n[i].as<double>();
    } catch (const YAML::Exception&) {
      return fail(where + key + ": not three numbers");
    }
    return true;
  }
  bool fail(const std::string& what) {
    error_ = file_ + ": " + what;
    return false;
  }

 private:
  template <typename T>
  static std::string kind() {
    if constexpr (std::is_same_v<T, bool>) return "boolean";
    if constexpr (std::is_same_v<T, std::string>) return "string";
    if constexpr (std::is_floating_point_v<T>) return "number";
    return "whole number";
  }
  const std::string& file_;
  std::string& error_;
};

}  // namespace

void print_follow_summary(const FollowSummary& s) {
  std::printf(
      "track follow: %llu goals from marker frames (%llu outside the workspace, held), %llu "
      "target-invalid (marker lost %llu times), %llu frames dropped before use, %llu from other "
      "devices; OpenIGTLink: %llu "
      "unknown, %llu malformed or unsupported, %llu disconnects\n",
      static_cast<ull>(s.goals), static_cast<ull>(s.outside_workspace),
      static_cast<ull>(s.target_invalid), static_cast<ull>(s.marker_lost),
      static_cast<ull>(s.frames_dropped), static_cast<ull>(s.other_devices),
      static_cast<ull>(s.igtl_unknown), static_cast<ull>(s.igtl_bad),
      static_cast<ull>(s.igtl_disconnects));
  std::printf("latency tracker frame → GOAL sent: median %.1f ms, p95 %.1f ms\n",
              s.latency_median_ms, s.latency_p95_ms);
  std::printf(
      "controller: %llu refusals%s%s, %zu faults raised; loop period p50 %.1f us, p99 %.1f us, "
      "max %.1f us, %u overruns in %llu cycles\n",
      static_cast<ull>(s.refusals),
      s.last_refusal.empty() ? "" : ", the last: ", s.last_refusal.c_str(), s.faults_raised,
      s.loop_p50_us, s.loop_p99_us, s.loop_max_us, s.overruns, static_cast<ull>(s.cycles));
  if (s.ept) {
    std::printf(
        "EPT: %s; %zu scan(s) started, %zu abandoned; %llu readings used, %llu dropped before "
        "use",
        s.ept_phase.c_str(), s.ept_scans, s.ept_abandoned, static_cast<ull>(s.ept_readings),
        static_cast<ull>(s.ept_dropped));
    if (s.ept_done()) {
      std::printf("; correction (%.2f, %.2f, %.2f) mm", s.ept_correction_mm.x(),
                  s.ept_correction_mm.y(), s.ept_correction_mm.z());
    }
    std::printf("\n");
  }
  if (s.bmode) {
    std::printf(
        "B-mode: %llu image pairs received (%llu IMAGEs, dots extracted), %zu used (%.1f dots "
        "matched per pair), %llu dropped before use; correction (%.2f, %.2f, %.2f) mm in the goal "
        "frame\n",
        static_cast<ull>(s.bmode_pairs), static_cast<ull>(s.bmode_images), s.bmode_used,
        s.bmode_dots_per_pair, static_cast<ull>(s.bmode_dropped), s.bmode_correction_mm.x(),
        s.bmode_correction_mm.y(), s.bmode_correction_mm.z());
  }
}

bool write_follow_summary(const std::string& path, const FollowSummary& s, std::string& error) {
  YAML::Emitter e;
  e.SetDoublePrecision(12);
  e << YAML::BeginMap;
  e << YAML::Key << "goals" << YAML::Value << s.goals;
  e << YAML::Key << "target_invalid" << YAML::Value << s.target_invalid;
  e << YAML::Key << "marker_lost" << YAML::Value << s.marker_lost;
  e << YAML::Key << "outside_workspace" << YAML::Value << s.outside_workspace;
  e << YAML::Key << "frames_dropped" << YAML::Value << s.frames_dropped;
  e << YAML::Key << "other_devices" << YAML::Value << s.other_devices;
  e << YAML::Key << "openigtlink" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "unknown" << YAML::Value << s.igtl_unknown;
  e << YAML::Key << "malformed_or_unsupported" << YAML::Value << s.igtl_bad;
  e << YAML::Key << "disconnects" << YAML::Value << s.igtl_disconnects << YAML::EndMap;
  e << YAML::Key << "latency_ms" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "median" << YAML::Value << s.latency_median_ms;
  e << YAML::Key << "p95" << YAML::Value << s.latency_p95_ms << YAML::EndMap;
  e << YAML::Key << "controller" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "refusals" << YAML::Value << s.refusals;
  e << YAML::Key << "last_refusal" << YAML::Value << s.last_refusal;
  e << YAML::Key << "faults_raised" << YAML::Value << s.faults_raised;
  e << YAML::Key << "loop_p50_us" << YAML::Value << s.loop_p50_us;
  e << YAML::Key << "loop_p99_us" << YAML::Value << s.loop_p99_us;
  e << YAML::Key << "loop_max_us" << YAML::Value << s.loop_max_us;
  e << YAML::Key << "overruns" << YAML::Value << s.overruns;
  e << YAML::Key << "cycles" << YAML::Value << s.cycles << YAML::EndMap;
  if (s.ept) {
    e << YAML::Key << "ept" << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "phase" << YAML::Value << s.ept_phase;
    e << YAML::Key << "scans" << YAML::Value << s.ept_scans;
    e << YAML::Key << "abandoned" << YAML::Value << s.ept_abandoned;
    e << YAML::Key << "readings" << YAML::Value << s.ept_readings;
    e << YAML::Key << "dropped" << YAML::Value << s.ept_dropped;
    emit_vec(e, "correction_mm", s.ept_correction_mm);
    e << YAML::EndMap;
  }
  if (s.bmode) {
    e << YAML::Key << "bmode" << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "pairs" << YAML::Value << s.bmode_pairs;
    e << YAML::Key << "images" << YAML::Value << s.bmode_images;
    e << YAML::Key << "used" << YAML::Value << s.bmode_used;
    e << YAML::Key << "dots_per_pair" << YAML::Value << s.bmode_dots_per_pair;
    e << YAML::Key << "dropped" << YAML::Value << s.bmode_dropped;
    emit_vec(e, "correction_mm", s.bmode_correction_mm);
    e << YAML::EndMap;
  }
  e << YAML::EndMap;
  // Through a temporary file and a rename: a reader never sees half a summary.
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    f << e.c_str() << "\n";
    if (!f) {
      error = path + ": cannot write the summary";
      return false;
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    error = path + ": cannot write the summary (rename failed)";
    return false;
  }
  return true;
}

bool read_follow_summary(const std::string& path, FollowSummary& s, std::string& error) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    error = path + ": cannot open";
    return false;
  } catch (const YAML::Exception& ex) {
    error = path + ":" + std::to_string(ex.mark.line + 1) + ":" +
            std::to_string(ex.mark.column + 1) + ": " + ex.msg;
    return false;
  }
  Reader r(path, error);
  if (!root.IsMap()) return r.fail("not a track follow summary (expected a map)");
  FollowSummary out;
  const YAML::Node igtl = root["openigtlink"];
  const YAML::Node lat = root["latency_ms"];
  const YAML::Node ctl = root["controller"];
  if (!igtl || !lat || !ctl) return r.fail("openigtlink, latency_ms or controller: missing");
  bool ok = r.get(root, "", "goals", out.goals) &&
            r.get(root, "", "target_invalid", out.target_invalid) &&
            r.get(root, "", "marker_lost", out.marker_lost) &&
            r.get(root, "", "outside_workspace", out.outside_workspace) &&
            r.get(root, "", "frames_dropped", out.frames_dropped) &&
            r.get(root, "", "other_devices", out.other_devices) &&
            r.get(igtl, "openigtlink.", "unknown", out.igtl_unknown) &&
            r.get(igtl, "openigtlink.", "malformed_or_unsupported", out.igtl_bad) &&
            r.get(igtl, "openigtlink.", "disconnects", out.igtl_disconnects) &&
            r.get(lat, "latency_ms.", "median", out.latency_median_ms) &&
            r.get(lat, "latency_ms.", "p95", out.latency_p95_ms) &&
            r.get(ctl, "controller.", "refusals", out.refusals) &&
            r.get(ctl, "controller.", "last_refusal", out.last_refusal) &&
            r.get(ctl, "controller.", "faults_raised", out.faults_raised) &&
            r.get(ctl, "controller.", "loop_p50_us", out.loop_p50_us) &&
            r.get(ctl, "controller.", "loop_p99_us", out.loop_p99_us) &&
            r.get(ctl, "controller.", "loop_max_us", out.loop_max_us) &&
            r.get(ctl, "controller.", "overruns", out.overruns) &&
            r.get(ctl, "controller.", "cycles", out.cycles);
  if (ok) {
    if (const YAML::Node ept = root["ept"]) {
      out.ept = true;
      ok = r.get(ept, "ept.", "phase", out.ept_phase) &&
           r.get(ept, "ept.", "scans", out.ept_scans) &&
           r.get(ept, "ept.", "abandoned", out.ept_abandoned) &&
           r.get(ept, "ept.", "readings", out.ept_readings) &&
           r.get(ept, "ept.", "dropped", out.ept_dropped) &&
           r.vec(ept, "ept.", "correction_mm", out.ept_correction_mm);
    }
  }
  if (ok) {
    if (const YAML::Node b = root["bmode"]) {
      out.bmode = true;
      ok = r.get(b, "bmode.", "pairs", out.bmode_pairs) &&
           r.get(b, "bmode.", "images", out.bmode_images) &&
           r.get(b, "bmode.", "used", out.bmode_used) &&
           r.get(b, "bmode.", "dots_per_pair", out.bmode_dots_per_pair) &&
           r.get(b, "bmode.", "dropped", out.bmode_dropped) &&
           r.vec(b, "bmode.", "correction_mm", out.bmode_correction_mm);
    }
  }
  if (!ok) return false;
  s = out;
  return true;
}

}  // namespace sonoservo::host
