// Thread-safe text for an errno value (strerror is not thread safe).
#pragma once

#include <string>

namespace sonoservo::protocol_io {

/// "No such file or directory" etc. for `err`.
std::string errno_text(int err);

}  // namespace sonoservo::protocol_io
