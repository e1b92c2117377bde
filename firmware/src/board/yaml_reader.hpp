// The board loader's YAML reading layer (start-up code, not for the loop): a mapping and a
// value with their path and position in the file, so every check can fail with
// `FILE:LINE:COLUMN: FIELD.PATH: what`. Shared by the loader's section readers
// (board_loader.cpp, board_bus.cpp); not a public header.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace sonoservo::fw::board_yaml {

/// Thrown inside the loader only; load_board turns it into its error string.
struct LoadError {
  std::string message;
};

inline std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1);
  std::vector<std::size_t> cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0U : 1U);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

/// " (did you mean 'x'?)" when one of `options` is close to `word`, else "".
inline std::string suggestion(std::string_view word,
                              std::initializer_list<std::string_view> options) {
  std::string_view best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const std::string_view o : options) {
    const std::size_t d = edit_distance(word, o);
    if (d < best_d) {
      best_d = d;
      best = o;
    }
  }
  const std::size_t tolerance = std::max<std::size_t>(1, std::min<std::size_t>(3, word.size() / 3));
  if (best.empty() || best_d > tolerance) return {};
  return " (did you mean '" + std::string(best) + "'?)";
}

inline std::string join(std::initializer_list<std::string_view> options) {
  std::string s;
  for (const std::string_view o : options) {
    if (!s.empty()) s += ", ";
    s += o;
  }
  return s;
}

/// How a node looks, for "got ..." in messages.
inline std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsSequence()) return "a sequence";
  if (n.IsMap()) return "a mapping";
  return "'" + n.Scalar() + "'";
}

/// The text of a scalar for "(got -3)".
inline std::string raw(const YAML::Node& n) {
  return n.IsScalar() ? n.Scalar() : describe(n);
}

inline std::string fmt(double v) {
  std::string s = std::to_string(v);
  // to_string gives six decimals; trim trailing zeros for readable messages.
  if (s.find('.') != std::string::npos) {
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
  }
  return s;
}

class Ctx {
 public:
  explicit Ctx(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const YAML::Mark& m, const std::string& path,
                         const std::string& what) const {
    const int line = m.is_null() ? 1 : m.line + 1;
    const int column = m.is_null() ? 1 : m.column + 1;
    throw LoadError{file_ + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " +
                    path + ": " + what};
  }

 private:
  std::string file_;
};

inline std::string child_path(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

inline std::string index_path(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

/// A value node with its path, for reading scalars and checking them.
struct Value {
  const Ctx* ctx;
  YAML::Node node;
  std::string path;
  YAML::Mark where;  ///< used when the node has no position of its own (an empty value)

  [[noreturn]] void fail(const std::string& what) const {
    // An empty value's own mark is the next token's; point at its key instead.
    const YAML::Mark m = node.IsDefined() && !node.IsNull() ? node.Mark() : YAML::Mark::null_mark();
    ctx->fail(m.is_null() ? where : m, path, what);
  }

  [[nodiscard]] double number() const {
    double v = 0.0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, v)) {
      fail("expected a number (got " + describe(node) + ")");
    }
    if (!std::isfinite(v)) fail("must be a finite number (got " + raw(node) + ")");
    return v;
  }
  [[nodiscard]] std::int64_t integer(std::int64_t lo, std::int64_t hi) const {
    long long v = 0;
    if (!node.IsScalar() || !YAML::convert<long long>::decode(node, v)) {
      fail("expected an integer (got " + describe(node) + ")");
    }
    if (v < lo || v > hi) {
      fail("must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (got " + raw(node) +
           ")");
    }
    return v;
  }
  [[nodiscard]] std::string text() const {
    if (!node.IsScalar()) fail("expected a string (got " + describe(node) + ")");
    return node.Scalar();
  }
  /// One of `options` (returns its index).
  [[nodiscard]] std::size_t choice(std::initializer_list<std::string_view> options) const {
    const std::string t = text();
    std::size_t i = 0;
    for (const std::string_view o : options) {
      if (t == o) return i;
      ++i;
    }
    fail("must be one of " + join(options) + " (got '" + t + "')" + suggestion(t, options));
  }

  // Checks on a number already read from this node.
  double positive(double v) const {
    if (!(v > 0.0)) fail("must be > 0 (got " + raw(node) + ")");
    return v;
  }
  double non_negative(double v) const {
    if (v < 0.0) fail("must be >= 0 (got " + raw(node) + ")");
    return v;
  }
  double at_most(double v, double hi, const std::string& hint) const {
    if (v > hi) fail("must be <= " + fmt(hi) + hint + " (got " + raw(node) + ")");
    return v;
  }
  double in_range(double v, double lo, double hi, const std::string& hint = "") const {
    if (v < lo || v > hi) {
      fail("must be in [" + fmt(lo) + ", " + fmt(hi) + "]" + hint + " (got " + raw(node) + ")");
    }
    return v;
  }

  [[nodiscard]] std::size_t sequence(std::size_t min_n, std::size_t max_n) const {
    if (!node.IsSequence()) fail("expected a sequence (got " + describe(node) + ")");
    const std::size_t n = node.size();
    if (n < min_n || n > max_n) {
      const std::string want = min_n == max_n
                                   ? std::to_string(min_n)
                                   : std::to_string(min_n) + " to " + std::to_string(max_n);
      fail("expected " + want + " entries (got " + std::to_string(n) + ")");
    }
    return n;
  }
  /// Entry i of a sequence; its own position stands in for missing fields inside it.
  [[nodiscard]] Value item(std::size_t i) const {
    const YAML::Node n = node[i];
    const YAML::Mark m = n.IsDefined() && !n.IsNull() ? n.Mark() : YAML::Mark::null_mark();
    return {ctx, n, index_path(path, i), m.is_null() ? where : m};
  }

  [[nodiscard]] Eigen::Vector3d vec3(double bound_mm) const {
    if (!node.IsSequence() || node.size() != 3) {
      fail("expected a sequence of 3 numbers [x, y, z] (got " + describe(node) +
           (node.IsSequence() ? " of " + std::to_string(node.size()) : std::string()) + ")");
    }
    Eigen::Vector3d v;
    for (std::size_t i = 0; i < 3; ++i) {
      const Value e = item(i);
      v(static_cast<Eigen::Index>(i)) = e.in_range(e.number(), -bound_mm, bound_mm);
    }
    return v;
  }
};

/// A mapping: checks its keys (scalars, no duplicates, all known) and gives its fields.
class Map {
 public:
  /// `where`: the mark of the key that introduced the mapping (for "missing" messages).
  Map(const Ctx& ctx, const YAML::Node& node, std::string path, YAML::Mark where)
      : ctx_(&ctx), path_(std::move(path)), where_(where) {
    if (!node.IsMap()) {
      ctx.fail(node.IsDefined() && !node.Mark().is_null() ? node.Mark() : where, display_path(),
               "expected a mapping (got " + describe(node) + ")");
    }
    for (auto it = node.begin(); it != node.end(); ++it) {
      const YAML::Node key = it->first;
      if (!key.IsScalar()) ctx.fail(key.Mark(), display_path(), "keys must be plain names");
      const std::string& name = key.Scalar();
      for (const Entry& e : entries_) {
        if (e.key == name) {
          ctx.fail(key.Mark(), child_path(path_, name),
                   "duplicate key (first at line " + std::to_string(e.key_mark.line + 1) + ")");
        }
      }
      entries_.push_back({name, key.Mark(), it->second});
    }
  }
  explicit Map(const Value& v) : Map(*v.ctx, v.node, v.path, v.where) {}

  /// Refuses keys not in `known`, suggesting the nearest. `context`: who does not know the key.
  void allow(std::initializer_list<std::string_view> known, const std::string& context = "") const {
    for (const Entry& e : entries_) {
      if (std::find(known.begin(), known.end(), e.key) != known.end()) continue;
      const std::string s = suggestion(e.key, known);
      ctx_->fail(e.key_mark, child_path(path_, e.key),
                 (context.empty() ? "unknown key" : "not a field of " + context) +
                     (s.empty() ? " (known: " + join(known) + ")" : s));
    }
  }

  [[nodiscard]] bool has(std::string_view key) const { return find(key) != nullptr; }

  [[nodiscard]] Value get(std::string_view key) const {
    const Entry* e = find(key);
    if (e == nullptr) ctx_->fail(where_, child_path(path_, key), "required field missing");
    return {ctx_, e->value, child_path(path_, key), e->key_mark};
  }
  [[nodiscard]] std::optional<Value> opt(std::string_view key) const {
    const Entry* e = find(key);
    if (e == nullptr) return std::nullopt;
    return Value{ctx_, e->value, child_path(path_, key), e->key_mark};
  }
  /// A nested mapping.
  [[nodiscard]] Map map(std::string_view key) const {
    const Entry* e = find(key);
    if (e == nullptr) ctx_->fail(where_, child_path(path_, key), "required field missing");
    return {*ctx_, e->value, child_path(path_, key), e->key_mark};
  }
  [[nodiscard]] YAML::Mark key_mark(std::string_view key) const {
    const Entry* e = find(key);
    return e == nullptr ? where_ : e->key_mark;
  }

  [[nodiscard]] double number(std::string_view key) const { return get(key).number(); }
  [[nodiscard]] double positive(std::string_view key) const {
    const Value v = get(key);
    return v.positive(v.number());
  }
  [[nodiscard]] double non_negative_or(std::string_view key, double fallback) const {
    const auto v = opt(key);
    return v ? v->non_negative(v->number()) : fallback;
  }
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const Ctx& ctx() const { return *ctx_; }

 private:
  struct Entry {
    std::string key;
    YAML::Mark key_mark;
    YAML::Node value;
  };
  [[nodiscard]] const Entry* find(std::string_view key) const {
    for (const Entry& e : entries_) {
      if (e.key == key) return &e;
    }
    return nullptr;
  }
  [[nodiscard]] std::string display_path() const { return path_.empty() ? "(top level)" : path_; }

  const Ctx* ctx_;
  std::string path_;
  YAML::Mark where_;
  std::vector<Entry> entries_;
};

}  // namespace sonoservo::fw::board_yaml
