// errno as text for the transports' error messages ("No such file or directory").
#pragma once

#include <cstring>
#include <string>

namespace sonoservo::can {

/// strerror_r text of `err` (thread-safe; for open-time messages, allocates).
inline std::string errno_text(int err) {
  char buf[128] = {};
  return std::string(::strerror_r(err, buf, sizeof buf));  // GNU variant returns the text
}

}  // namespace sonoservo::can
