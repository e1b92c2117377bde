#include "calib/text.hpp"

#include <cstdarg>
#include <cstdio>

namespace sonoservo::host::calib {

std::string sentence(const char* format, ...) {
  char buf[320];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  return buf;
}

std::string sig_digits(int digits, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

}  // namespace sonoservo::host::calib
