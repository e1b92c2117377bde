#include "sonoservo/protocol/quat.hpp"

#include <cmath>
#include <cstddef>

namespace sonoservo::protocol {
namespace {
// Components other than the largest lie in [-1/sqrt2, 1/sqrt2]; map that range onto int16.
constexpr float kScale = 32767.0F * 1.41421356237F;
}  // namespace

Reason pack_quat(const QuatWxyz& q, PackedQuat& out) {
  double norm2 = 0.0;
  for (float c : q) {
    if (!std::isfinite(c)) return Reason::kNotFinite;
    norm2 += static_cast<double>(c) * c;
  }
  const double norm = std::sqrt(norm2);
  if (std::abs(norm - 1.0) > 1e-3) return Reason::kOutOfRange;
  std::size_t big = 0;
  for (std::size_t i = 1; i < 4; ++i) {
    if (std::abs(q[i]) > std::abs(q[big])) big = i;
  }
  const double sign = q[big] < 0.0F ? -1.0 : 1.0;
  std::size_t k = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    if (i == big) continue;
    double v = sign * q[i] / norm * kScale;
    v = std::fmax(-32767.0, std::fmin(32767.0, std::round(v)));
    out.small[k++] = static_cast<std::int16_t>(v);
  }
  out.dropped_index = static_cast<std::uint8_t>(big);
  return Reason::kNone;
}

Reason unpack_quat(const PackedQuat& p, QuatWxyz& out) {
  if (p.dropped_index > 3) return Reason::kOutOfRange;
  double sum = 0.0;
  std::array<double, 3> s{};
  for (std::size_t i = 0; i < 3; ++i) {
    s[i] = p.small[i] / static_cast<double>(kScale);
    sum += s[i] * s[i];
  }
  // Rounding can push a valid encoding slightly over 1; anything beyond is not a unit quaternion.
  if (sum > 1.0 + 1e-4) return Reason::kOutOfRange;
  const double big = std::sqrt(std::fmax(0.0, 1.0 - sum));
  std::size_t k = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    out[i] = static_cast<float>(i == p.dropped_index ? big : s[k++]);
  }
  return Reason::kNone;
}

}  // namespace sonoservo::protocol
