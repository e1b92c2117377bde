#include "calib/frame_graph.hpp"
#include "calib/text.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <system_error>

namespace sonoservo::host::calib {

namespace {

std::string edge_name(const Transform& t) {
  return t.from + "->" + t.to;
}

std::string brace_list(const std::vector<std::string>& names) {
  std::string s = "{";
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) s += ", ";
    s += names[i];
  }
  return s + "}";
}

// Neighbours of each frame: (neighbour, index into transforms), sorted by neighbour name so the
// breadth-first search is deterministic.
using Adjacency =
    std::map<std::string, std::vector<std::pair<std::string, std::size_t>>, std::less<>>;

Adjacency adjacency(const std::vector<Transform>& transforms, bool valid_only) {
  Adjacency adj;
  for (std::size_t i = 0; i < transforms.size(); ++i) {
    const Transform& t = transforms[i];
    if (valid_only && !t.valid) continue;
    adj[t.from].emplace_back(t.to, i);
    adj[t.to].emplace_back(t.from, i);
  }
  for (auto& [name, list] : adj) std::sort(list.begin(), list.end());
  return adj;
}

// Breadth-first search (fewest edges) from `from` to `to`; returns the edge indices in path order
// and the frames visited, or false when `to` cannot be reached.
bool shortest_path(const Adjacency& adj, const std::string& from, const std::string& to,
                   std::vector<std::size_t>& edges, std::vector<std::string>& path) {
  std::map<std::string, std::pair<std::string, std::size_t>, std::less<>> parent;
  std::deque<std::string> queue{from};
  parent.emplace(from, std::make_pair(std::string(), std::size_t{0}));
  bool found = from == to;
  while (!queue.empty() && !found) {
    const std::string u = queue.front();
    queue.pop_front();
    const auto it = adj.find(u);
    if (it == adj.end()) continue;
    for (const auto& [v, edge] : it->second) {
      if (parent.count(v) != 0) continue;
      parent.emplace(v, std::make_pair(u, edge));
      if (v == to) {
        found = true;
        break;
      }
      queue.push_back(v);
    }
  }
  if (!found) return false;
  edges.clear();
  path.clear();
  for (std::string v = to; v != from;) {
    const auto& [u, edge] = parent.at(v);
    path.push_back(v);
    edges.push_back(edge);
    v = u;
  }
  path.push_back(from);
  std::reverse(path.begin(), path.end());
  std::reverse(edges.begin(), edges.end());
  return true;
}

// The frames reachable from `start` (excluding it), sorted.
std::vector<std::string> component(const Adjacency& adj, const std::string& start) {
  std::set<std::string, std::less<>> seen{start};
  std::deque<std::string> queue{start};
  while (!queue.empty()) {
    const std::string u = queue.front();
    queue.pop_front();
    const auto it = adj.find(u);
    if (it == adj.end()) continue;
    for (const auto& [v, edge] : it->second) {
      if (seen.insert(v).second) queue.push_back(v);
    }
  }
  seen.erase(start);
  return {seen.begin(), seen.end()};
}

std::string name_problem(std::string_view role, std::string_view name) {
  if (name.empty()) return "the '" + std::string(role) + "' frame name is empty";
  return "frame name '" + std::string(name) +
         "' is not a PLUS-style identifier (a letter, then letters, digits or '_')";
}

}  // namespace

bool is_frame_name(std::string_view name) {
  if (name.empty()) return false;
  const auto alpha = [](char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); };
  if (!alpha(name.front())) return false;
  return std::all_of(name.begin(), name.end(),
                     [&](char c) { return alpha(c) || (c >= '0' && c <= '9') || c == '_'; });
}

bool check_rigid(const Eigen::Matrix4d& m, std::string& why, double tolerance) {
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      if (!std::isfinite(m(r, c))) {
        why = "the matrix has a non-finite entry at row " + std::to_string(r + 1) + ", column " +
              std::to_string(c + 1);
        return false;
      }
    }
  }
  const Eigen::RowVector4d last = m.row(3);
  if ((last - Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)).cwiseAbs().maxCoeff() > tolerance) {
    why = "the last row is (" + sig_digits(6, last(0)) + " " + sig_digits(6, last(1)) + " " +
          sig_digits(6, last(2)) + " " + sig_digits(6, last(3)) + "), expected (0 0 0 1)";
    return false;
  }
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  const double dev = (r.transpose() * r - Eigen::Matrix3d::Identity()).norm();
  if (dev > tolerance) {
    why = "the rotation part is not orthonormal (|R^T R - I| = " + sig_digits(2, dev) + ")";
    return false;
  }
  const double det = r.determinant();
  if (det < 0.0) {
    why = "the rotation part is a reflection (det = " + sig_digits(3, det) + ")";
    return false;
  }
  return true;
}

std::string format_exact(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return {buf, res.ptr};
}

bool parse_number(std::string_view text, double& out) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  const auto res = std::from_chars(text.data(), end, out, std::chars_format::general);
  return res.ec == std::errc() && res.ptr == end;
}

bool FrameGraph::add_frame(std::string_view name, std::string& error) {
  if (!is_frame_name(name)) {
    error = name_problem("frame", name);
    return false;
  }
  frames_.emplace(name);
  return true;
}

bool FrameGraph::set(Transform t, std::string& error) {
  if (!is_frame_name(t.from)) {
    error = name_problem("from", t.from);
    return false;
  }
  if (!is_frame_name(t.to)) {
    error = name_problem("to", t.to);
    return false;
  }
  if (t.from == t.to) {
    error = "a transform from '" + t.from + "' to itself is not allowed";
    return false;
  }
  std::string why;
  if (!check_rigid(t.to_from.matrix(), why)) {
    error = "transform " + edge_name(t) + ": " + why;
    return false;
  }
  if (!std::isnan(t.error_mm) && !(t.error_mm >= 0.0 && std::isfinite(t.error_mm))) {
    error = "transform " + edge_name(t) + ": error_mm must be >= 0 mm or unknown (got " +
            sig_digits(6, t.error_mm) + ")";
    return false;
  }
  frames_.insert(t.from);
  frames_.insert(t.to);
  for (Transform& old : transforms_) {
    if ((old.from == t.from && old.to == t.to) || (old.from == t.to && old.to == t.from)) {
      old = std::move(t);
      return true;
    }
  }
  transforms_.push_back(std::move(t));
  return true;
}

bool FrameGraph::remove(std::string_view a, std::string_view b) {
  const auto it = std::find_if(transforms_.begin(), transforms_.end(), [&](const Transform& t) {
    return (t.from == a && t.to == b) || (t.from == b && t.to == a);
  });
  if (it == transforms_.end()) return false;
  transforms_.erase(it);
  return true;
}

const Transform* FrameGraph::find(std::string_view a, std::string_view b) const {
  for (const Transform& t : transforms_) {
    if ((t.from == a && t.to == b) || (t.from == b && t.to == a)) return &t;
  }
  return nullptr;
}

bool FrameGraph::has_frame(std::string_view name) const {
  return frames_.count(name) != 0;
}

FrameLookup FrameGraph::lookup(std::string_view to, std::string_view from) const {
  FrameLookup res;
  const bool know_from = has_frame(from);
  const bool know_to = has_frame(to);
  if (!know_from || !know_to) {
    if (!know_from && !know_to && from != to) {
      res.error = "unknown frames '" + std::string(from) + "' and '" + std::string(to) + "'";
    } else {
      res.error = "unknown frame '" + std::string(know_from ? to : from) + "'";
    }
    res.error += frames_.empty() ? " (the frame graph is empty)"
                                 : " (known frames: " + brace_list(frames()) + ")";
    return res;
  }
  const std::string f(from);
  const std::string t(to);
  std::vector<std::size_t> edges;
  const Adjacency valid_adj = adjacency(transforms_, true);
  if (!shortest_path(valid_adj, f, t, edges, res.path)) {
    const Adjacency all_adj = adjacency(transforms_, false);
    std::vector<std::string> path;
    if (shortest_path(all_adj, f, t, edges, path)) {
      std::vector<std::string> invalid;
      for (const std::size_t e : edges) {
        if (!transforms_[e].valid) invalid.push_back(edge_name(transforms_[e]));
      }
      res.error = "no valid path from " + f + " to " + t + ": the transform" +
                  (invalid.size() > 1 ? "s " : " ");
      for (std::size_t i = 0; i < invalid.size(); ++i) {
        res.error += (i > 0 ? ", " : "") + invalid[i];
      }
      res.error += invalid.size() > 1 ? " are marked invalid" : " is marked invalid";
    } else {
      const std::vector<std::string> cf = component(all_adj, f);
      const std::vector<std::string> ct = component(all_adj, t);
      res.error = "no path from " + f + " to " + t + ": " + f +
                  (cf.empty() ? " has no transforms" : " is connected to " + brace_list(cf)) +
                  "; " + t;
      if (ct.empty()) {
        res.error += " has no transforms";
      } else {
        res.error += (cf.empty() ? " is connected to " : " to ") + brace_list(ct);
      }
    }
    res.path.clear();
    return res;
  }
  Iso3 acc = Iso3::Identity();
  double sum_sq = 0.0;
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const Transform& e = transforms_[edges[k]];
    const bool forward = e.from == res.path[k];
    acc = (forward ? e.to_from : e.to_from.inverse()) * acc;
    sum_sq += e.error_mm * e.error_mm;  // NaN propagates: unknown anywhere -> unknown
  }
  res.to_from = acc;
  res.error_mm = std::sqrt(sum_sq);
  res.ok = true;
  return res;
}

std::vector<std::string> FrameGraph::frames() const {
  return {frames_.begin(), frames_.end()};
}

void FrameGraph::clear() {
  frames_.clear();
  transforms_.clear();
}

}  // namespace sonoservo::host::calib
