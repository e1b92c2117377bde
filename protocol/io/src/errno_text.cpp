#include "sonoservo/protocol_io/errno_text.hpp"

#include <array>
#include <cstring>

namespace sonoservo::protocol_io {

std::string errno_text(int err) {
  std::array<char, 256> buf{};
  // GNU strerror_r: returns a pointer to the message (in buf or a static string).
  return ::strerror_r(err, buf.data(), buf.size());
}

}  // namespace sonoservo::protocol_io
