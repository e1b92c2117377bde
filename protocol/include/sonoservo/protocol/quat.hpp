// "Smallest three" packing of a unit quaternion into three int16 and a 2-bit index, as GOAL
// carries its optional orientation (6 bytes instead of 16; angular resolution about 4e-5 rad).
#pragma once

#include <array>
#include <cstdint>

#include "sonoservo/protocol/types.hpp"

namespace sonoservo::protocol {

/// Unit quaternion, order w x y z.
using QuatWxyz = std::array<float, 4>;

struct PackedQuat {
  std::array<std::int16_t, 3> small{};  ///< the three smallest components, scaled
  std::uint8_t dropped_index = 0;       ///< 0..3: index (w=0) of the largest, dropped component
};

/// Packs q (normalised first). Returns kNotFinite for NaN/Inf, kOutOfRange for a zero-norm or
/// far-from-unit quaternion (|‖q‖ − 1| > 1e-3), kNone on success.
Reason pack_quat(const QuatWxyz& q, PackedQuat& out);

/// Unpacks; kOutOfRange when the three components cannot belong to a unit quaternion.
/// The result has a non-negative dropped component (q and −q are the same rotation).
Reason unpack_quat(const PackedQuat& p, QuatWxyz& out);

}  // namespace sonoservo::protocol
